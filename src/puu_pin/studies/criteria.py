"""The sweep criteria: one function ``Case -> float`` each, on a :class:`Case` that builds once.

Every criterion is SI; the defaults of :class:`~puu_pin.studies.options.Options` keep one design
well under a second (``docs/sweep.md`` has the measured costs):

==================== ============= =====================================================================
name                 unit          definition
==================== ============= =====================================================================
workspace_volume     rad^2 m | m^3 reachable volume in the independent coordinates (alpha, beta, z) for 2R1T,
                                   (x, y, z) for 3T: reachable samples of ``workspace_grid`` times the cell
tip_volume_m3        m^3           convex hull of the drill-tip positions of the reachable poses
gci                  1             global conditioning index: mean 1/kappa over the reachable poses
singularity_margin   1             smallest 1/kappa over every pose the IK reaches within the limits
max_tilt_x_rad       rad           largest |alpha| at beta = 0 over all heights
                                   (:func:`puu_pin.kinematics.max_tilt`)
max_tilt_y_rad       rad           largest |beta| at alpha = 0 over all heights
drilling_coverage    1             fraction of ``holes`` (default :data:`puu_pin.analysis.COVERAGE_HOLES`)
                                   that :func:`~puu_pin.analysis.plan_drilling` finds feasible
peak_force_N         N             largest |f_i| of the three actuators along the default drilling feed
                                   under the default load (the process model's, human cortical bone)
overdrill_mm         mm            plunge past the far surface of the default hole
                                   (:func:`puu_pin.drilling.default_hole`, human cortical bone, 2 mm/s,
                                   1000 rpm, the threshold detector; :func:`puu_pin.drilling.simulate`)
peak_bone_temperature_c degC       highest hole-wall temperature of that run (all the cutting power
                                   into the bone: an upper bound)
==================== ============= =====================================================================

The two drilling-process criteria are a closed-loop run each (a second or more a design): they
are in :data:`CRITERIA` but not in :data:`DEFAULT_CRITERIA`, the sweeps' default set.

A criterion that cannot give a value raises a :class:`~puu_pin.PuuPinError` (the sweep records it
as a failed row); :data:`CRITERIA` lists them in table order.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from puu_pin.analysis import WorkspaceResult, plan_drilling, workspace
from puu_pin.collision import (
    PAIRS,
    Bone,
    BoneError,
    Scene,
    bone_geometry,
    build_scene,
    dimensions,
    load_bone,
    place_bone,
)
from puu_pin.design import Design
from puu_pin.drilling import HeatOptions, default_hole, simulate
from puu_pin.dynamics import feed_dynamics
from puu_pin.exceptions import CriterionError, SweepError
from puu_pin.kinematics import max_tilt
from puu_pin.robot import Robot
from puu_pin.stop_signals import unwrapped_interrupts
from puu_pin.studies.options import BONE_LIFT_CLEARANCE, Options


@functools.lru_cache(maxsize=4)
def _bone(pose: tuple[float, ...] | None = None) -> Bone:
    """The procedural bone at ``pose`` (None: the default), once per process and pose.

    Its distance grid (about half a second to build) lives in the bone's cache, so every design
    of a worker shares it; :func:`puu_pin.collision.default_scene` would rebuild it per design.
    """
    return load_bone(pose=None if pose is None else list(pose))


def prepare_bone(options: Options) -> None:
    """Build the procedural bone of ``options`` with its BVH and distance grid, in this process.

    The grid goes to the disk cache (:mod:`puu_pin.collision.grid_cache`), so the workers of a
    local cluster read it instead of each building its own; the sweep's client calls this while
    the cluster starts. Errors are left to the designs: each worker meets them again and records
    them in its rows (a bone pose the mesh cannot take, ...).
    """
    try:
        with unwrapped_interrupts():
            bone_geometry(_bone(options.bone_pose))
    except Exception:  # only a warm-up: the workers report what goes wrong
        return


def needs_bone(criteria: Iterable[str], options: Options) -> bool:
    """Whether any of ``criteria`` builds the scene with the bone (coverage, or collisions on)."""
    names = set(criteria)
    return "drilling_coverage" in names or (options.collisions and bool(names & set(WORKSPACE_CRITERIA)))


class Case:
    """One design under evaluation: the robot, scene, workspace and tilts, each built once.

    Criteria share these (the four workspace criteria read one workspace run).

    Args:
        design: The design.
        options: The criteria settings.
    """

    def __init__(self, design: Design, options: Options | None = None) -> None:
        self.design = design
        self.options = options or Options()
        self.bone_lift = 0.0
        """How far the scene lifted the bone above ``options.bone_pose`` [m]."""

    @functools.cached_property
    def robot(self) -> Robot:
        """The :class:`~puu_pin.Robot`."""
        return Robot(self.design)

    @functools.cached_property
    def scene(self) -> Scene:
        """The collision scene with the procedural bone at ``options.bone_pose`` (lifted, see there).

        Raises:
            BoneError: When the bone cuts through this design's base (rails, or beams without
                ``bone_lift``).
        """
        bone = _bone(self.options.bone_pose)
        try:
            return build_scene(self.design, bone)
        except BoneError:
            if not self.options.bone_lift:
                raise
        dims = dimensions(self.design)
        top = dims.beam_centres[0, 2] + dims.beam_half_extents[2]
        self.bone_lift = top + BONE_LIFT_CLEARANCE - float(bone.world_mesh().vertices[:, 2].min())
        # place_bone moves a scene's bone sharing its geometry (no new distance grid) and checks
        # the new placement against the base; the scene it starts from is never used unchecked.
        unchecked = Scene(design=self.design, dims=dims, bone=bone_geometry(bone), pairs=PAIRS)
        return place_bone(unchecked, bone.rotation, bone.translation + np.array([0.0, 0.0, self.bone_lift]))

    @functools.cached_property
    def workspace(self) -> WorkspaceResult:
        """The :class:`~puu_pin.analysis.WorkspaceResult` on the options' grid."""
        o = self.options
        return workspace(
            self.robot,
            grid=o.workspace_grid,
            ranges=None if o.workspace_ranges is None else np.array(o.workspace_ranges),
            scene=self.scene if o.collisions else None,
            collisions=o.collisions,
            min_inverse_condition=o.min_inverse_condition,
            progress=False,
            force=o.force,
        )

    @functools.cached_property
    def drilling(self):
        """The :class:`~puu_pin.drilling.DrillingRun` of the default hole (heat with 5 s of cooling)."""
        entry, target = default_hole(self.design)
        return simulate(
            self.robot, entry, target, max_overtravel=2e-3, rate_hz=500.0, heat=HeatOptions(cool_time=5.0)
        )

    @functools.cached_property
    def tilt(self) -> dict[str, float]:
        """:func:`puu_pin.kinematics.max_tilt` of the design (degrees, as that returns)."""
        return max_tilt(self.design, self.options.u_joints)


def workspace_volume(case: Case) -> float:
    """Reachable volume in the independent coordinates [rad^2 m for 2R1T, m^3 for 3T].

    :meth:`~puu_pin.analysis.WorkspaceResult.volume` of the ``workspace_grid`` (the one
    definition: reachable samples times the grid cell, range / (N - 1) per axis, a half cell on
    the box's faces); reachable means within reach, stroke and U-joint limits, 1/kappa above the
    margin and, with ``collisions``, clear. At the default grid this is within about 3 % of a
    61 x 61 x 31 grid for the paper's design, L = 90 mm and the 3T layout.
    """
    return case.workspace.volume()


def tip_volume_m3(case: Case) -> float:
    """Convex-hull volume of the drill-tip positions of the reachable samples [m^3].

    Comparable across layouts (both in m^3); an upper bound for a non-convex cloud.
    """
    return case.workspace.tip_volume()["hull_m3"]


def gci(case: Case) -> float:
    """Global conditioning index: mean of 1/kappa over the reachable samples (dimensionless).

    Raises:
        CriterionError: When no sample is reachable.
    """
    value = case.workspace.gci()
    if not math.isfinite(value):
        raise CriterionError(f"no reachable pose on the {_grid_text(case)} workspace grid")
    return value


def singularity_margin(case: Case) -> float:
    """Smallest 1/kappa over every sample the IK reaches within the limits (dimensionless).

    kappa is the condition number of J with its angle columns divided by r
    (:func:`~puu_pin.analysis.condition_number`); 0 means a singular pose inside the
    limits. The samples refused by the singularity margin count (they are what this measures);
    collisions do not matter here.

    Raises:
        CriterionError: When the IK reaches no sample.
    """
    values = case.workspace.inverse_condition
    values = values[np.isfinite(values)]
    if values.size == 0:
        raise CriterionError(f"the IK reaches no pose of the {_grid_text(case)} workspace grid")
    return float(values.min())


def _grid_text(case: Case) -> str:
    return " x ".join(map(str, case.options.workspace_grid))


def _tilt(case: Case, key: str) -> float:
    if case.design.mobility != "2R1T":
        return 0.0  # the translational layout keeps alpha = beta = 0: its tilt range is {0}
    value = case.tilt[key]
    if not math.isfinite(value):
        raise CriterionError("the level home orientation is not feasible at any height")
    return math.radians(value)


def max_tilt_x_rad(case: Case) -> float:
    """Largest tilt about x, max |alpha| at beta = 0 over all heights [rad] (0 for 3T).

    :func:`puu_pin.kinematics.max_tilt`: a 0.5 deg scan refined by bisection, 61 heights then
    41 around the best; with the design's U-joint limits when ``options.u_joints``.
    """
    return _tilt(case, "x_deg")


def max_tilt_y_rad(case: Case) -> float:
    """Largest tilt about y, max |beta| at alpha = 0 over all heights [rad] (0 for 3T).

    See :func:`max_tilt_x_rad`.
    """
    return _tilt(case, "y_deg")


def drilling_coverage(case: Case) -> float:
    """Fraction of the planned holes ``options.holes`` with a feasible drilling plan (0 .. 1).

    Each hole is planned by :func:`~puu_pin.analysis.plan_drilling` with the base free to move
    (``plan_yaws`` x ``plan_heights`` placements, feed every ``plan_step``), in the scene with the
    procedural bone. A hole at least as deep as the design's bit counts as not covered.

    Raises:
        DrillingError: For a malformed hole (an entry off the bone surface, too oblique, ...).
    """
    o = case.options
    covered = 0
    for entry, target in o.holes:
        if math.dist(entry, target) >= case.design.bit_length:
            continue  # the drill body would enter the bone: this design cannot drill it
        plan = plan_drilling(
            case.robot,
            entry,
            target,
            scene=case.scene,
            yaws=o.plan_yaws,
            heights=o.plan_heights,
            step=o.plan_step,
            margins=False,  # feasibility only: no placement ranked, no clearance computed
        )
        covered += bool(plan.feasible)
    return covered / len(o.holes)


def peak_force_N(case: Case) -> float:  # noqa: N802 - the unit is part of the name
    """Largest actuator force |f_i| [N] along the default drilling feed, loaded.

    The default feed (10 mm approach, 3 mm at 3 mm/s, retract; sampled at ``force_rate_hz``)
    under the default drilling load (:meth:`puu_pin.dynamics.DrillingLoad.default`: the process
    model in human cortical bone at 3 mm/s, 1000 rpm and the design's bit, so a design with
    another bit radius is loaded by its own drill), by :func:`puu_pin.dynamics.feed_dynamics`: the
    largest entry of its ``envelope.max_abs_force``, as ``puu-pin dynamics`` prints it.

    Raises:
        UnreachablePoseError: When the feed leaves the design's reach or limits.
    """
    feed = feed_dynamics(case.robot.mechanism, rate_hz=case.options.force_rate_hz)
    return float(np.max(feed.envelope.max_abs_force))


def overdrill_mm(case: Case) -> float:
    """Overdrill [mm] past the far surface of the default hole (threshold detector, 20 ms latency).

    Raises:
        UnreachablePoseError: When the default hole is outside the design's reach or stroke.
    """
    return case.drilling.overdrill * 1e3


def peak_bone_temperature_c(case: Case) -> float:
    """Highest hole-wall temperature [degC] drilling the default hole (upper bound: all the power in)."""
    return float(case.drilling.temperature_max_c)


@dataclass(frozen=True)
class Criterion:
    """A criterion: its function, unit and the direction that is better.

    Attributes:
        name: Name (the column of the table).
        function: ``Case -> float``.
        unit: SI unit of the value.
        sense: ``"max"`` or ``"min"``: which is better (the optimizer's default).
    """

    name: str
    function: Callable[[Case], float]
    unit: str
    sense: str

    @property
    def doc(self) -> str:
        """The first line of the function's docstring."""
        return (self.function.__doc__ or "").strip().splitlines()[0]


CRITERIA: dict[str, Criterion] = {
    c.name: c
    for c in (
        Criterion("workspace_volume", workspace_volume, "rad^2 m (2R1T) or m^3 (3T)", "max"),
        Criterion("tip_volume_m3", tip_volume_m3, "m^3", "max"),
        Criterion("gci", gci, "1", "max"),
        Criterion("singularity_margin", singularity_margin, "1", "max"),
        Criterion("max_tilt_x_rad", max_tilt_x_rad, "rad", "max"),
        Criterion("max_tilt_y_rad", max_tilt_y_rad, "rad", "max"),
        Criterion("drilling_coverage", drilling_coverage, "1", "max"),
        Criterion("peak_force_N", peak_force_N, "N", "min"),
        Criterion("overdrill_mm", overdrill_mm, "mm", "min"),
        Criterion("peak_bone_temperature_c", peak_bone_temperature_c, "degC", "min"),
    )
}
"""Every criterion by name, in table order."""

PROCESS_CRITERIA = ("overdrill_mm", "peak_bone_temperature_c")
"""The drilling-process criteria: a closed-loop run each, computed only when asked for."""

DEFAULT_CRITERIA = tuple(name for name in CRITERIA if name not in PROCESS_CRITERIA)
"""The criteria of a sweep that names none."""


WORKSPACE_CRITERIA = ("workspace_volume", "tip_volume_m3", "gci", "singularity_margin")
"""The workspace criteria: what ``puu-pin workspace --sweep`` reports of each design."""


def check_criteria(criteria: Iterable[str] | str) -> tuple[str, ...]:
    """Validated criterion names (a comma-separated string is accepted).

    Raises:
        SweepError: For an unknown or repeated name, or none at all.
    """
    names = [c.strip() for c in criteria.split(",")] if isinstance(criteria, str) else list(criteria)
    if not names or any(not n for n in names):
        raise SweepError(f"criteria {criteria!r}: give one or more of {', '.join(CRITERIA)}")
    for name in names:
        if name not in CRITERIA:
            raise SweepError(f"unknown criterion {name!r}; valid: {', '.join(CRITERIA)}")
    if len(set(names)) != len(names):
        raise SweepError(f"criteria {names}: each criterion once")
    return tuple(names)
