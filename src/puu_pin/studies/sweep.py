"""Design sweeps: evaluate many designs on the same criteria, serially or on a Dask cluster.

Layer: analysis, above workspace, drilling, dynamics and the paper's claims; nothing here
imports the CLI or the report.

A sweep is a list of designs (parameter dictionaries over a fixed base design, from
:func:`grid`, :func:`latin_hypercube`, :func:`random_designs` or written by hand), a tuple of
criteria (names of :data:`CRITERIA`) and :class:`Options` (the resolutions of the criteria).
:func:`evaluate` scores one design; :func:`run_sweep` scores them all, in chunks of
``chunk_size`` designs, one Dask task per chunk:

- ``scheduler=None``: a ``LocalCluster`` sized to the machine (one single-threaded worker
  process per core, every service bound to 127.0.0.1, no dashboard);
  ``scheduler="tcp://host:port"``: an existing scheduler (``dask scheduler`` and ``dask worker``;
  the workers need puu_pin installed); ``scheduler="serial"`` or ``workers=0``: in this process.
  Every path evaluates the same function on the same inputs, so the results are identical.
- With ``out=DIR`` the client writes each finished chunk to ``DIR/chunks/`` (one ``.npz`` a
  chunk, written to a temporary name and renamed, so a file is complete or absent) beside a
  manifest that fixes the sweep (a hash of the designs, base, criteria, options and chunk size).
  A rerun of the same sweep into the same ``DIR`` computes only the chunks that are missing; a
  different sweep into it is refused. ``DIR/results.csv`` and ``DIR/results.npz`` hold the
  final table, one row per design in design order.
- A design that cannot be built (:class:`~puu_pin.DesignError`) or a criterion that fails with
  a :class:`~puu_pin.PuuPinError` (an unreachable drilling feed, a bone through the base, ...)
  gives a ``failed`` row with the error text; its other criteria keep their values and the sweep
  goes on. Other exceptions are bugs: they stop the sweep (the finished chunks stay on disk).
- A worker that dies is restarted by its nanny and the scheduler reruns its tasks; the client
  keeps one result per chunk (the first), so no design is lost or counted twice.

Criteria (SI; the defaults of :class:`Options` keep one design well under a second, see
``docs/sweep.md`` for the measured costs):

==================== ============= =====================================================================
name                 unit          definition
==================== ============= =====================================================================
workspace_volume     rad^2 m | m^3 reachable volume in the independent coordinates (alpha, beta, z) for 2R1T,
                                   (x, y, z) for 3T: reachable samples of ``workspace_grid`` times the cell
tip_volume_m3        m^3           convex hull of the drill-tip positions of the reachable poses
gci                  1             global conditioning index: mean 1/kappa over the reachable poses
singularity_margin   1             smallest 1/kappa over every pose the IK reaches within the limits
max_tilt_x_rad       rad           largest |alpha| at beta = 0 over all heights (paper_claims.max_tilt)
max_tilt_y_rad       rad           largest |beta| at alpha = 0 over all heights
drilling_coverage    1             fraction of ``holes`` (default :data:`.holes.COVERAGE_HOLES`) that
                                   :func:`~puu_pin.analysis.drilling_plan.plan_drilling` finds feasible
peak_force_N         N             largest |f_i| of the three actuators along the default drilling feed
==================== ============= =====================================================================
"""

from __future__ import annotations

import csv
import functools
import hashlib
import itertools
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from puu_pin.analysis import COVERAGE_HOLES, MIN_INVERSE_CONDITION
from puu_pin.design import PARAMETERS, Design, canonical_name, check_value
from puu_pin.exceptions import CriterionError, DesignError, PuuPinError, SchedulerUnreachableError, SweepError

FORMAT = 1
"""Version of the layout of a sweep folder (manifest and chunk files)."""

DEFAULT_CHUNK_SIZE = 4
"""Designs per task. At 0.1 to 0.7 s a design a task lasts 0.4 to 3 s: hundreds of times the
scheduler's few milliseconds per task, and short enough that a killed worker or an interruption
loses little and the last tasks do not leave workers idle for long."""

BONE_LIFT_CLEARANCE = 0.001
"""Gap between a lifted bone and the base beams' top [m] (see :attr:`Options.bone_lift`)."""

CONNECT_TIMEOUT = 10.0
"""Seconds to wait for an existing scheduler before :class:`SchedulerUnreachableError`."""

@dataclass(frozen=True)
class Options:
    """Resolutions and settings of the criteria (SI). Part of a sweep's identity (its manifest).

    Attributes:
        workspace_grid: Points per coordinate of the workspace grid, at least 2 each (default
            25 x 25 x 13 = 8125 poses, 0.03 to 0.08 s a design with collisions).
        workspace_ranges: (3, 2) sampling ranges of the coordinates, or None for
            :func:`~puu_pin.analysis.workspace_grid.default_ranges` of each design.
        collisions: Check the workspace poses against the scene (robot and procedural bone).
        bone_pose: ``(x, y, z, roll, pitch, yaw)`` [m, rad] of the procedural bone in the world
            (as :func:`puu_pin.collision.bone.load_bone` takes it), or None for its default pose, which
            rests the bone on the plane of the paper's design's base beams (its lowest point at
            their top, z = -70 mm).
        bone_lift: When this design's base cuts through the bone at ``bone_pose`` (longer beams
            from a larger R, or beams higher up from a shorter stroke or slider), lift the bone
            along z until its lowest point is :data:`BONE_LIFT_CLEARANCE` above the beams' top.
            False: such designs fail the scene's criteria with that
            :class:`~puu_pin.collision.bone.BoneError`. (A bone cut by a rail fails either way.)
        min_inverse_condition: Singularity margin of the workspace: poses with a smaller 1/kappa
            are not reachable.
        u_joints: Apply the design's U-joint limits to the tilt criteria (False: the stroke and
            the 90 deg bend of a U-joint only, the paper's stated limit).
        holes: Planned holes ``(entry, target)`` [m] in the bone frame for drilling_coverage.
        plan_yaws: Turns of the base about each hole's line tried by the planner.
        plan_heights: Base heights along each line tried by the planner.
        plan_step: Feed sampling step of the planner [m].
        force_rate_hz: Samples per second of the drilling feed of peak_force_N [Hz].
        delay_s: Extra seconds each design waits before it returns: stands for a costly
            criterion in tests and demonstrations of the fault tolerance (0 otherwise).
    """

    workspace_grid: tuple[int, int, int] = (25, 25, 13)
    workspace_ranges: tuple[tuple[float, float], ...] | None = None
    collisions: bool = True
    bone_pose: tuple[float, ...] | None = None
    bone_lift: bool = True
    min_inverse_condition: float = MIN_INVERSE_CONDITION
    u_joints: bool = True
    holes: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = COVERAGE_HOLES
    plan_yaws: int = 4
    plan_heights: int = 2
    plan_step: float = 0.001
    force_rate_hz: float = 100.0
    delay_s: float = 0.0

    def __post_init__(self) -> None:
        def positive_int(name: str, value: Any) -> None:
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise SweepError(f"options.{name} must be a positive integer; got {value!r}")

        grid = tuple(self.workspace_grid)
        if len(grid) != 3:
            raise SweepError(
                f"options.workspace_grid must be three point counts; got {self.workspace_grid!r}"
            )
        for n in grid:
            positive_int("workspace_grid", n)
            if n < 2:  # a single level has no cell to measure a volume with
                raise SweepError(f"options.workspace_grid needs at least 2 points per axis; got {grid!r}")
        object.__setattr__(self, "workspace_grid", tuple(int(n) for n in grid))
        if self.workspace_ranges is not None:
            r = np.asarray(self.workspace_ranges, dtype=float)
            if r.shape != (3, 2) or not np.all(np.isfinite(r)) or np.any(r[:, 1] < r[:, 0]):
                raise SweepError(
                    "options.workspace_ranges must be three finite (low, high) pairs; got "
                    f"{self.workspace_ranges!r}"
                )
            object.__setattr__(self, "workspace_ranges", tuple(tuple(map(float, p)) for p in r))
        if self.bone_pose is not None:
            pose = np.asarray(self.bone_pose, dtype=float)
            if pose.shape != (6,) or not np.all(np.isfinite(pose)):
                raise SweepError(
                    f"options.bone_pose must be six finite numbers [m, rad]; got {self.bone_pose!r}"
                )
            object.__setattr__(self, "bone_pose", tuple(map(float, pose)))
        holes = tuple(self.holes)
        if not holes:
            raise SweepError("options.holes is empty: drilling_coverage needs at least one planned hole")
        cleaned = []
        for k, hole in enumerate(holes):
            h = np.asarray(hole, dtype=float)
            if h.shape != (2, 3) or not np.all(np.isfinite(h)):
                raise SweepError(
                    f"options.holes[{k}] must be (entry, target), two finite points [m]; got {hole!r}"
                )
            cleaned.append((tuple(map(float, h[0])), tuple(map(float, h[1]))))
        object.__setattr__(self, "holes", tuple(cleaned))
        for name in ("plan_yaws", "plan_heights"):
            positive_int(name, getattr(self, name))
        for name, low in (("min_inverse_condition", 0.0), ("plan_step", 0.0), ("force_rate_hz", 0.0),
                          ("delay_s", 0.0)):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            if not ok or value < low or (value == low and name in ("plan_step", "force_rate_hz")):
                raise SweepError(f"options.{name} must be a finite number above {low:g}; got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.min_inverse_condition >= 1.0:
            raise SweepError(
                f"options.min_inverse_condition must be in [0, 1); got {self.min_inverse_condition!r}"
            )
        for name in ("collisions", "bone_lift", "u_joints"):
            if not isinstance(getattr(self, name), bool):
                raise SweepError(f"options.{name} must be True or False; got {getattr(self, name)!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (lists for tuples), as stored in a manifest."""
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Options:
        """Inverse of :meth:`to_dict` (unknown keys raise :class:`SweepError`)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise SweepError(f"unknown options {unknown}; valid: {', '.join(sorted(known))}")
        return cls(**data)


# ---------------------------------------------------------------------------------------------
# One design under evaluation
# ---------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=4)
def _bone(pose: tuple[float, ...] | None = None):
    """The procedural bone at ``pose`` (None: the default), once per process and pose.

    Its distance grid (about half a second to build) lives in the bone's cache, so every design
    of a worker shares it; :func:`puu_pin.collision.queries.default_scene` would rebuild it per design.
    """
    from puu_pin.collision import load_bone

    return load_bone(pose=None if pose is None else list(pose))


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
    def robot(self):
        """The :class:`~puu_pin.Robot`."""
        from puu_pin.robot import Robot

        return Robot(self.design)

    @functools.cached_property
    def scene(self):
        """The collision scene with the procedural bone at ``options.bone_pose`` (lifted, see there).

        Raises:
            BoneError: When the bone cuts through this design's base (rails, or beams without
                ``bone_lift``).
        """
        from puu_pin.collision import (
            PAIRS,
            BoneError,
            Scene,
            bone_geometry,
            build_scene,
            dimensions,
            place_bone,
        )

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
    def workspace(self):
        """The :class:`~puu_pin.analysis.workspace_grid.WorkspaceResult` on the options' grid."""
        from puu_pin.analysis import workspace

        o = self.options
        return workspace(
            self.robot,
            grid=o.workspace_grid,
            ranges=None if o.workspace_ranges is None else np.array(o.workspace_ranges),
            scene=self.scene if o.collisions else None,
            collisions=o.collisions,
            min_inverse_condition=o.min_inverse_condition,
            progress=False,
        )

    @functools.cached_property
    def tilt(self) -> dict[str, float]:
        """:func:`puu_pin.paper.claims.max_tilt` of the design (degrees, as that returns)."""
        from puu_pin.paper import max_tilt

        return max_tilt(self.design, self.options.u_joints)


def workspace_volume(case: Case) -> float:
    """Reachable volume in the independent coordinates [rad^2 m for 2R1T, m^3 for 3T].

    The number of reachable ``workspace_grid`` samples times the grid cell, range / (N - 1) per
    axis; reachable means within reach, stroke and U-joint limits, 1/kappa above the margin and,
    with ``collisions``, clear. The workspace lies inside the sampled box, so each sample stands
    for one cell around it; :meth:`~puu_pin.analysis.workspace_grid.WorkspaceResult.volume` (reachable
    fraction times the box) counts the box's faces as half cells and is lower by the factor
    prod((N - 1) / N), 0.87 at 25 x 25 x 13. At the default grid this is within about 3 % of a
    61 x 61 x 31 grid for the paper's design, L = 90 mm and the 3T layout.
    """
    result = case.workspace
    ranges = np.asarray(result.settings["ranges"])
    cell = np.prod((ranges[:, 1] - ranges[:, 0]) / (np.array(result.grid_shape) - 1))
    return float(result.reachable.sum() * cell)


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
    (:func:`~puu_pin.analysis.workspace_grid.condition_number`); 0 means a singular pose inside the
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

    :func:`puu_pin.paper.claims.max_tilt`: a 0.5 deg scan refined by bisection, 61 heights then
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

    Each hole is planned by :func:`~puu_pin.analysis.drilling_plan.plan_drilling` with the base free to move
    (``plan_yaws`` x ``plan_heights`` placements, feed every ``plan_step``), in the scene with the
    procedural bone. A hole at least as deep as the design's bit counts as not covered.

    Raises:
        DrillingError: For a malformed hole (an entry off the bone surface, too oblique, ...).
    """
    from puu_pin.analysis import plan_drilling

    o = case.options
    covered = 0
    for entry, target in o.holes:
        if math.dist(entry, target) >= case.design.bit_length:
            continue  # the drill body would enter the bone: this design cannot drill it
        plan = plan_drilling(
            case.robot, entry, target, scene=case.scene, yaws=o.plan_yaws, heights=o.plan_heights,
            step=o.plan_step,
        )
        covered += bool(plan.feasible)
    return covered / len(o.holes)


def peak_force_N(case: Case) -> float:  # noqa: N802 - the unit is part of the name
    """Largest actuator force |f_i| [N] along the default drilling feed, loaded.

    The default feed (10 mm approach, 3 mm at 3 mm/s, retract; sampled at ``force_rate_hz``)
    under the default drilling wrench, by :func:`puu_pin.dynamics.feed.feed_dynamics`: the
    largest entry of its ``envelope.max_abs_force``, as ``puu-pin dynamics`` prints it.

    Raises:
        UnreachablePoseError: When the feed leaves the design's reach or limits.
    """
    from puu_pin.dynamics import feed_dynamics

    feed = feed_dynamics(case.robot.mechanism, rate_hz=case.options.force_rate_hz)
    return float(np.max(feed.envelope.max_abs_force))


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
    )
}
"""Every criterion by name, in table order."""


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


# ---------------------------------------------------------------------------------------------
# Design sets
# ---------------------------------------------------------------------------------------------
def axis_values(
    name: str, low: float, high: float, count: int | None = None, step: float | None = None
) -> list[float]:
    """Evenly spaced values of one parameter from ``low`` to ``high`` (both included, SI).

    Give exactly one of ``count`` (number of values) and ``step`` (spacing, which must divide
    ``high - low``).

    Raises:
        DesignError: For an unknown parameter or an endpoint outside the parameter's range.
        SweepError: For an empty range (low > high, or low == high with more than one value),
            a count below 1, or a step that is not positive or does not divide the range.
    """
    canonical = canonical_name(name)
    if canonical == "mobility":
        raise SweepError("mobility is categorical: list its values (mobility=2R1T,3T), not a range")
    lo, hi = check_value(name, low), check_value(name, high)
    unit = PARAMETERS[canonical].unit
    if (count is None) == (step is None):
        raise SweepError(f"{name}: give exactly one of a count and a step")
    if lo > hi:
        raise SweepError(f"{name}: empty range {lo:g} .. {hi:g} {unit} (the low end is above the high end)")
    if step is not None:
        if not (math.isfinite(step) and step > 0):
            raise SweepError(f"{name}: the step must be a positive number; got {step!r} {unit}")
        ratio = (hi - lo) / step
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise SweepError(
                f"{name}: the step {step:g} {unit} does not divide the range {lo:g} .. {hi:g} {unit} "
                f"({ratio:.6g} steps); choose a step that does, or give a count"
            )
        count = round(ratio) + 1
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise SweepError(f"{name}: the number of values must be a positive integer; got {count!r}")
    if lo == hi and count > 1:
        raise SweepError(f"{name}: empty range {lo:g} .. {hi:g} {unit} for {count} values")
    return [float(v) for v in np.linspace(lo, hi, int(count))]


def grid(axes: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """Every combination of the given parameter values (the last axis varies fastest).

    Args:
        axes: Parameter name (aliases accepted) -> values (SI; ``mobility`` takes its layout
            names), e.g. ``{"leg_length": axis_values("L", 0.05, 0.1, 11), "mobility":
            ["2R1T", "3T"]}``.

    Returns:
        One parameter dictionary per design, canonical names.

    Raises:
        DesignError: For an unknown parameter or a value outside its range.
        SweepError: For no axes, an empty axis or a parameter given twice.
    """
    if not axes:
        raise SweepError("grid needs at least one parameter axis")
    names: list[str] = []
    columns: list[list[Any]] = []
    for name, values in axes.items():
        canonical = canonical_name(name)
        if canonical in names:
            raise SweepError(f"grid: parameter {canonical!r} given twice")
        values = [values] if isinstance(values, (str, int, float)) else list(values)
        if not values:
            raise SweepError(f"grid: the axis {name!r} has no values")
        names.append(canonical)
        columns.append([check_value(name, v) for v in values])
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]


def check_bounds(name: str, bound: Any) -> tuple[float, float]:
    """A parameter's ``(low, high)`` range (SI), both ends in its range spec and low < high.

    Raises:
        DesignError: For an unknown parameter or an end outside its range.
        SweepError: For something that is not a pair, or an empty range.
    """
    try:
        lo, hi = bound
    except (TypeError, ValueError):
        raise SweepError(f"{name}: bounds must be a (low, high) pair; got {bound!r}") from None
    lo, hi = check_value(name, lo), check_value(name, hi)
    if not lo < hi:
        raise SweepError(f"{name}: empty range {lo:g} .. {hi:g} {PARAMETERS[canonical_name(name)].unit}")
    return lo, hi


def _unit_sample(
    bounds: Mapping[str, Any], n: int, seed: int, unit: Callable[[int], np.ndarray]
) -> list[dict[str, Any]]:
    if not bounds:
        raise SweepError("no parameter bounds given")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise SweepError(f"the number of designs must be a positive integer; got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise SweepError(f"seed must be an integer (the sample is reproducible from it); got {seed!r}")
    names, makers = [], []
    for name, bound in bounds.items():
        canonical = canonical_name(name)
        if canonical in names:
            raise SweepError(f"parameter {canonical!r} given twice")
        names.append(canonical)
        if canonical == "mobility":
            cats = [check_value(name, v) for v in ([bound] if isinstance(bound, str) else bound)]
            if not cats:
                raise SweepError("mobility: give at least one layout")
            makers.append(lambda u, cats=cats: cats[min(int(u * len(cats)), len(cats) - 1)])
            continue
        lo, hi = check_bounds(name, bound)
        makers.append(lambda u, lo=lo, hi=hi: float(lo + u * (hi - lo)))
    sample = unit(len(names))
    return [{k: make(u) for k, make, u in zip(names, makers, row, strict=True)} for row in sample]


def latin_hypercube(bounds: Mapping[str, Any], n: int, seed: int = 0) -> list[dict[str, Any]]:
    """A Latin-hypercube sample of ``n`` designs (:class:`scipy.stats.qmc.LatinHypercube`).

    Args:
        bounds: Parameter name -> ``(low, high)`` (SI), or for ``mobility`` a list of layouts
            (each stratum of its unit column maps to one layout).
        n: Number of designs.
        seed: Seed of the sample.

    Raises:
        DesignError: For an unknown parameter or a bound outside its range.
        SweepError: For an empty range, no bounds or a bad n or seed.
    """
    from scipy.stats import qmc

    return _unit_sample(bounds, n, seed, lambda d: qmc.LatinHypercube(d=d, rng=int(seed)).random(n))


def random_designs(bounds: Mapping[str, Any], n: int, seed: int = 0) -> list[dict[str, Any]]:
    """``n`` designs uniformly at random within ``bounds`` (see :func:`latin_hypercube`)."""
    return _unit_sample(bounds, n, seed, lambda d: np.random.default_rng(int(seed)).random((n, d)))


# ---------------------------------------------------------------------------------------------
# Evaluation
# ---------------------------------------------------------------------------------------------
def _base_design(base: Design | Mapping[str, Any] | None) -> Design:
    if base is None:
        return Design()
    if isinstance(base, Design):
        return base
    return Design.from_params(**dict(base))


def evaluate(
    params: Mapping[str, Any],
    criteria: Sequence[str] = tuple(CRITERIA),
    options: Options | None = None,
    base: Design | Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Score one design on the criteria.

    Args:
        params: Parameters that differ from ``base`` (SI, aliases accepted).
        criteria: Names of :data:`CRITERIA`.
        options: Criteria settings (default :class:`Options`).
        base: The fixed design the parameters change (default the paper's).

    Returns:
        ``{"status": "ok" | "failed", "error": text, **params, **{criterion: value}}``. A design
        that cannot be built has every criterion NaN; a criterion that raises a
        :class:`~puu_pin.PuuPinError` is NaN and its error is in ``error``
        (``"name, name: Type: message"`` per distinct error, joined by ``"; "``).
    """
    options = options or Options()
    names = check_criteria(criteria)
    row: dict[str, Any] = {"status": "ok", "error": "", **params}
    values = dict.fromkeys(names, math.nan)
    errors: list[Any] = []
    try:
        design = _base_design(base).replace(**params)
    except PuuPinError as error:
        errors.append(f"{type(error).__name__}: {error}")
    else:
        case = Case(design, options)
        for name in names:
            try:
                values[name] = float(CRITERIA[name].function(case))
            except PuuPinError as error:
                errors.append((name, f"{type(error).__name__}: {error}"))
        # One entry per distinct error, naming every criterion it stopped (a bone through the
        # base stops all the scene's criteria at once).
        grouped: dict[str, list[str]] = {}
        for name, text in errors:
            grouped.setdefault(text, []).append(name)
        errors = [f"{', '.join(who)}: {text}" for text, who in grouped.items()]
    if options.delay_s:
        time.sleep(options.delay_s)
    if errors:
        row["status"], row["error"] = "failed", "; ".join(errors)
    row.update(values)
    return row


def _run_chunk(
    chunk: int, indices: list[int], designs: list[dict[str, Any]], criteria: tuple[str, ...],
    options: dict[str, Any], base: dict[str, Any],
) -> dict[str, Any]:
    """Evaluate one chunk (the task a worker runs): arrays of the chunk's rows."""
    start = time.perf_counter()
    opts = Options.from_dict(options)
    base_design = Design.from_params(**base)
    rows = [evaluate(p, criteria, opts, base_design) for p in designs]
    return {
        "seconds": time.perf_counter() - start,
        "chunk": chunk,
        "index": np.asarray(indices, dtype=np.int64),
        "status": np.array([r["status"] for r in rows], dtype=str),
        "error": np.array([r["error"] for r in rows], dtype=str),
        "values": np.array([[r[c] for c in criteria] for r in rows], dtype=float).reshape(
            len(rows), len(criteria)
        ),
        "pid": os.getpid(),
    }


# ---------------------------------------------------------------------------------------------
# The result table
# ---------------------------------------------------------------------------------------------
@dataclass
class SweepTable:
    """One row per design, in design order.

    Attributes:
        parameters: The varied parameter names (canonical), the table's parameter columns.
        criteria: The criterion names, its value columns.
        rows: ``{"index", "status", "error", **parameters, **criteria}`` per design.
        computed_chunks: Chunks computed by this run, in the order they finished (the others
            were read from ``out``).
        reused_chunks: Chunks read from ``out``.
        chunk_seconds: Compute time of each chunk computed by this run, measured where it ran
            (on its worker) [s].
        chunk_pids: Process id of the worker that computed each chunk of this run.
        out: The sweep folder, or None.
        spec_hash: The sweep's identity (see :func:`spec_hash`).
        seconds: Wall time of the run [s].
    """

    parameters: tuple[str, ...]
    criteria: tuple[str, ...]
    rows: list[dict[str, Any]]
    computed_chunks: list[int] = field(default_factory=list)
    reused_chunks: list[int] = field(default_factory=list)
    chunk_seconds: dict[int, float] = field(default_factory=dict)
    chunk_pids: dict[int, int] = field(default_factory=dict)
    out: Path | None = None
    spec_hash: str = ""
    seconds: float = 0.0

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def columns(self) -> list[str]:
        """Column names in file order."""
        return ["index", "status", "error", *self.parameters, *self.criteria]

    def column(self, name: str) -> np.ndarray:
        """One column as an array (float for criteria and numeric parameters)."""
        if name not in self.columns:
            raise KeyError(f"no column {name!r}; columns: {', '.join(self.columns)}")
        values = [r.get(name) for r in self.rows]
        if name in self.criteria:
            return np.array(values, dtype=float)
        if name == "index":
            return np.array(values, dtype=np.int64)
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            return np.array(values, dtype=float)
        return np.array(["" if v is None else str(v) for v in values])

    @property
    def ok(self) -> np.ndarray:
        """(N,) True where every criterion has a value."""
        return self.column("status") == "ok"

    def best(self, criterion: str, sense: str | None = None) -> dict[str, Any]:
        """The row with the best finite value of a criterion (default sense: the criterion's)."""
        sense = sense or CRITERIA[criterion].sense
        values = self.column(criterion)
        finite = np.flatnonzero(np.isfinite(values))
        if finite.size == 0:
            raise SweepError(f"no design has a value of {criterion!r}")
        pick = np.argmax if sense == "max" else np.argmin
        return self.rows[int(finite[pick(values[finite])])]

    def write_csv(self, path: str | Path) -> Path:
        """Write the table as CSV (see :func:`write_csv`)."""
        return write_csv(path, self.columns, self.rows)

    def write_npz(self, path: str | Path) -> Path:
        """Write every column as an array of a ``.npz`` file."""
        path = Path(path)
        with _Atomic(path, "wb") as handle:
            np.savez(handle, **{c: self.column(c) for c in self.columns})
        return path


def write_csv(path: str | Path, columns: Sequence[str], rows: Iterable[Mapping[str, Any]]) -> Path:
    """Write rows as CSV, atomically; floats with 17 significant digits so they read back exactly."""
    path = Path(path)

    def cell(v: Any) -> Any:
        return repr(float(v)) if isinstance(v, float) else ("" if v is None else v)

    with _Atomic(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for r in rows:
            writer.writerow([cell(r.get(c)) for c in columns])
    return path


class _Atomic:
    """Open ``path.tmp-PID`` for writing and rename it onto ``path`` only when closed cleanly."""

    def __init__(self, path: Path, mode: str, **kwargs: Any) -> None:
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        self.mode, self.kwargs = mode, kwargs

    def __enter__(self):
        self.handle = open(self.tmp, self.mode, **self.kwargs)
        return self.handle

    def __exit__(self, kind, error, trace) -> None:
        self.handle.close()
        if kind is None:
            os.replace(self.tmp, self.path)
        else:
            self.tmp.unlink(missing_ok=True)


# ---------------------------------------------------------------------------------------------
# Sweep identity, manifest and chunk files
# ---------------------------------------------------------------------------------------------
def _digest(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _spec(designs, base: Design, criteria, options: Options, chunk_size: int) -> dict[str, Any]:
    parts = {
        "designs": _digest(designs),
        "base": _digest(base.to_dict()),
        "criteria": _digest(list(criteria)),
        "options": _digest(options.to_dict()),
        "chunk_size": _digest(chunk_size),
    }
    return {"hash": _digest({"format": FORMAT, **parts}), "parts": parts}


def spec_hash(
    designs: Sequence[Mapping[str, Any]],
    criteria: Sequence[str] = tuple(CRITERIA),
    options: Options | None = None,
    base: Design | Mapping[str, Any] | None = None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
) -> str:
    """The identity of a sweep: SHA-256 of its designs, base, criteria, options and chunk size."""
    designs_c = _check_designs(designs)
    spec = _spec(designs_c, _base_design(base), check_criteria(criteria), options or Options(), chunk_size)
    return spec["hash"]


def _chunk_path(out: Path, k: int) -> Path:
    return out / "chunks" / f"chunk_{k:06d}.npz"


def _write_chunk(out: Path, spec: str, criteria: tuple[str, ...], result: dict[str, Any]) -> None:
    path = _chunk_path(out, int(result["chunk"]))
    with _Atomic(path, "wb") as handle:
        np.savez(
            handle, spec=np.array(spec), criteria=np.array(criteria, dtype=str),
            **{k: result[k] for k in ("index", "status", "error", "values")},
        )


def _read_chunk(out: Path, spec: str, criteria: tuple[str, ...], k: int, indices: list[int]) -> dict | None:
    """A chunk file's rows, or None when it is missing or not this sweep's (then recomputed)."""
    path = _chunk_path(out, k)
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            result = {key: data[key] for key in ("spec", "criteria", "index", "status", "error", "values")}
    except (OSError, ValueError, KeyError):
        return None
    if (
        str(result["spec"]) != spec
        or tuple(result["criteria"].tolist()) != criteria
        or result["index"].tolist() != indices
        or result["values"].shape != (len(indices), len(criteria))
    ):
        return None
    result["chunk"] = k
    return result


def _check_designs(designs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    if isinstance(designs, Mapping) or isinstance(designs, (str, bytes)):
        raise SweepError("designs must be a list of parameter dictionaries (see sweep.grid)")
    out = []
    for k, params in enumerate(designs):
        if not isinstance(params, Mapping):
            raise SweepError(f"designs[{k}] must be a parameter dictionary; got {params!r}")
        clean = {}
        for name, value in params.items():
            canonical = canonical_name(name)
            if canonical in clean:
                raise DesignError(name, value, f"given once (it duplicates {canonical!r})")
            # JSON-able SI values: numbers as floats, mobility as its name.
            number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
            clean[canonical] = float(value) if number else value
        out.append(clean)
    if not out:
        raise SweepError("designs is empty: give at least one design (see sweep.grid)")
    return out


# ---------------------------------------------------------------------------------------------
# Running a sweep
# ---------------------------------------------------------------------------------------------
def machine_workers() -> int:
    """Cores this process may use (the default number of local workers)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class connect:  # noqa: N801 - used as a function: ``with connect(...) as client``
    """A Dask client on a new LocalCluster, on an existing scheduler, or None for serial runs.

    ``with connect(scheduler, workers, timeout) as client:``; the cluster it started and the
    client are closed on exit.

    Args:
        scheduler: None (a LocalCluster of ``workers`` single-threaded processes, default one per
            core, every service on 127.0.0.1, no dashboard), ``"serial"`` (the client is None) or
            the address of a running scheduler.
        workers: Size of the local cluster.
        timeout: Seconds to wait for an existing scheduler.

    Raises:
        SchedulerUnreachableError: When the scheduler does not answer within ``timeout``.
    """

    def __init__(self, scheduler: str | None = None, workers: int | None = None,
                 timeout: float = CONNECT_TIMEOUT) -> None:
        self.scheduler, self.workers, self.timeout = scheduler, workers, timeout
        self.cluster = None
        self.client = None

    def __enter__(self):
        import logging

        if self.scheduler == "serial":
            return None
        from dask.distributed import Client, LocalCluster

        if self.scheduler is None:
            import dask

            # Two worker defaults that cost this workload (many small numpy temporaries) time and
            # buy a short-lived sweep nothing: the nanny's MALLOC_TRIM_THRESHOLD_=65536 (hands
            # memory back to the OS, and pins glibc's mmap threshold: 15 % slower; None unsets
            # it), and the statistical profiler that samples the task's stack every 10 ms for
            # the dashboard (4 %, measured with one worker busy at a time).
            settings = {
                "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                "distributed.worker.profile.enabled": False,
            }
            with dask.config.set(settings):
                self.cluster = LocalCluster(
                    n_workers=self.workers or machine_workers(),
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    # The scheduler still serves health and metrics over HTTP: on 127.0.0.1 and
                    # a free port, not the dashboard's well-known 8787.
                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                    silence_logs=logging.ERROR,
                )
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(self.scheduler, timeout=self.timeout)
            except (OSError, TimeoutError) as error:
                raise SchedulerUnreachableError(self.scheduler, self.timeout, type(error).__name__) from error
        return self.client

    def __exit__(self, *exc: Any) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def evaluate_designs(
    designs: Sequence[Mapping[str, Any]],
    criteria: Sequence[str] = tuple(CRITERIA),
    options: Options | None = None,
    base: Design | Mapping[str, Any] | None = None,
    client: Any = None,
    chunk_size: int | None = None,
) -> list[dict[str, Any]]:
    """Rows of :func:`evaluate` for several designs, in order, on a Dask client or serially.

    Nothing is written; for long runs with resume use :func:`run_sweep`.

    Args:
        designs: Parameter dictionaries over ``base``.
        criteria: Criterion names.
        options: Criteria settings.
        base: The fixed design.
        client: A client of :class:`connect`, or None to evaluate in this process.
        chunk_size: Designs per task (default: two tasks per worker).
    """
    designs_c = _check_designs(designs)
    names = check_criteria(criteria)
    options = options or Options()
    base_design = _base_design(base)
    n = len(designs_c)
    if chunk_size is None:
        workers = 1 if client is None else max(1, len(client.scheduler_info().get("workers", {})))
        chunk_size = max(1, math.ceil(n / (2 * workers)))
    chunks = [list(range(s, min(s + chunk_size, n))) for s in range(0, n, chunk_size)]
    payload = (names, options.to_dict(), base_design.to_dict())
    args = [(k, idx, [designs_c[i] for i in idx], *payload) for k, idx in enumerate(chunks)]
    if client is None:
        results = [_run_chunk(*a) for a in args]
    else:
        results = client.gather([client.submit(_run_chunk, *a, pure=False) for a in args])
    return _assemble(designs_c, names, chunks, dict(enumerate(results))).rows


def check_execution(scheduler: str | None, workers: int | None, timeout: float) -> str | None:
    """Where a run goes: ``"serial"``, None (a LocalCluster) or the scheduler address.

    Raises:
        SweepError: For a negative or non-integer worker count, a bad timeout, a scheduler that
            is not ``"serial"`` or an address, or workers given with an existing scheduler.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer))
                                or workers < 0):
        raise SweepError(f"workers must be a non-negative integer (0: serial); got {workers!r}")
    if not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout > 0):
        raise SweepError(f"timeout must be a positive number of seconds; got {timeout!r}")
    if scheduler in ("serial",) or workers == 0:
        if scheduler not in (None, "serial"):
            raise SweepError(f"workers=0 runs serially: it does not go with scheduler={scheduler!r}")
        return "serial"
    if scheduler is not None:
        if not isinstance(scheduler, str) or "://" not in scheduler:
            raise SweepError(
                f"scheduler must be 'serial' or an address like tcp://127.0.0.1:8786; got {scheduler!r}"
            )
        if workers is not None:
            raise SweepError("workers sizes the local cluster: an existing scheduler brings its own workers")
    return scheduler


def run_sweep(
    designs: Sequence[Mapping[str, Any]],
    criteria: Sequence[str] | str = tuple(CRITERIA),
    options: Options | None = None,
    base: Design | Mapping[str, Any] | None = None,
    out: str | Path | None = None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    scheduler: str | None = None,
    workers: int | None = None,
    timeout: float = CONNECT_TIMEOUT,
    progress: bool = True,
    on_chunk: Callable[[int, int, int], None] | None = None,
) -> SweepTable:
    """Score every design on the criteria, in chunks, serially or on Dask; resumable with ``out``.

    Args:
        designs: Parameter dictionaries over ``base`` (SI, aliases accepted).
        criteria: Names of :data:`CRITERIA` (or one comma-separated string).
        options: Criteria settings (default :class:`Options`).
        base: The fixed design (default the paper's).
        out: Sweep folder (manifest, ``chunks/``, ``results.csv``, ``results.npz``), or None to
            keep nothing on disk.
        chunk_size: Designs per task (part of the sweep's identity: chunk files are per chunk).
        scheduler: None (a LocalCluster), ``"serial"`` (this process) or an address
            ``tcp://host:port`` of a running scheduler.
        workers: Local cluster size (default: the machine's cores); 0 runs serially.
        timeout: Seconds to wait for an existing scheduler.
        progress: Show a tqdm bar on stderr.
        on_chunk: Called on the client after each chunk is kept, as ``on_chunk(chunk,
            done_designs, total_designs)``; an exception it raises stops the sweep (finished
            chunks stay on disk).

    Returns:
        The :class:`SweepTable`, rows in design order.

    Raises:
        SweepError: For bad arguments, or an ``out`` that holds a different sweep.
        DesignError: For an unknown parameter name.
        SchedulerUnreachableError: When ``scheduler`` cannot be reached within ``timeout``
            (nothing is written then).
    """
    start = time.perf_counter()
    designs_c = _check_designs(designs)
    names = check_criteria(criteria)
    options = options or Options()
    if not isinstance(options, Options):
        raise SweepError(f"options must be a sweep.Options; got {type(options).__name__}")
    base_design = _base_design(base)
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise SweepError(f"chunk_size must be a positive integer; got {chunk_size!r}")
    mode = check_execution(scheduler, workers, timeout)
    spec = _spec(designs_c, base_design, names, options, int(chunk_size))
    chunk_size = int(chunk_size)
    n = len(designs_c)
    chunks = [list(range(s, min(s + chunk_size, n))) for s in range(0, n, chunk_size)]
    out_dir = None if out is None else Path(out)
    done: dict[int, dict] = {}
    if out_dir is not None:
        _check_manifest(out_dir, spec)
        for k, idx in enumerate(chunks):
            found = _read_chunk(out_dir, spec["hash"], names, k, idx)
            if found is not None:
                done[k] = found
    reused = sorted(done)
    missing = [k for k in range(len(chunks)) if k not in done]
    computed: list[int] = []
    manifest = {
        "format": FORMAT, "spec_hash": spec["hash"], "parts": spec["parts"], "n_designs": n,
        "chunk_size": chunk_size, "n_chunks": len(chunks), "criteria": list(names),
        "options": options.to_dict(), "base": base_design.to_dict(), "parameters": _parameters(designs_c),
    }
    payload = (names, options.to_dict(), base_design.to_dict())

    def keep(result: dict) -> None:
        k = int(result["chunk"])
        if k in done:  # a rerun of a task whose first result was already kept
            return
        if result["index"].tolist() != chunks[k]:
            raise SweepError(f"chunk {k} came back with design indices {result['index'].tolist()}")
        if out_dir is not None:
            _write_chunk(out_dir, spec["hash"], names, result)
        done[k] = result
        computed.append(k)
        bar.update(len(chunks[k]))
        if on_chunk is not None:
            on_chunk(k, sum(len(chunks[j]) for j in done), n)

    from tqdm.auto import tqdm

    bar = tqdm(total=n, initial=sum(len(chunks[k]) for k in reused), unit="design", desc="sweep",
               disable=not progress, leave=False)
    try:
        if missing and mode == "serial":
            _prepare(out_dir, manifest, designs_c)
            for k in missing:
                keep(_run_chunk(k, chunks[k], [designs_c[i] for i in chunks[k]], *payload))
        elif missing:
            with connect(mode, workers, timeout) as client:
                # Only now, with a scheduler that answers, does anything go to disk.
                _prepare(out_dir, manifest, designs_c)
                _run_distributed(client, spec["hash"], chunks, missing, designs_c, payload, keep)
        else:
            _prepare(out_dir, manifest, designs_c)
    finally:
        bar.close()
    table = _assemble(designs_c, names, chunks, done)
    table.computed_chunks, table.reused_chunks = computed, reused
    table.chunk_seconds = {k: float(done[k]["seconds"]) for k in computed}
    table.chunk_pids = {k: int(done[k]["pid"]) for k in computed}
    table.out, table.spec_hash = out_dir, spec["hash"]
    if out_dir is not None:
        table.write_csv(out_dir / "results.csv")
        table.write_npz(out_dir / "results.npz")
    table.seconds = time.perf_counter() - start
    return table


def _run_distributed(client, spec: str, chunks, missing, designs_c, payload, keep) -> None:
    from dask.distributed import as_completed

    futures = [
        client.submit(
            _run_chunk, k, chunks[k], [designs_c[i] for i in chunks[k]], *payload,
            key=f"puu-sweep-{spec[:16]}-chunk-{k}", pure=False, retries=0,
        )
        for k in missing
    ]
    try:
        # This client's loop: as_completed defaults to the process's default client, which is
        # another one when the caller has its own client open (a notebook's, a test's).
        for future in as_completed(futures, loop=client.loop):
            keep(future.result())
    except BaseException:
        client.cancel(futures)
        raise


def _parameters(designs_c: list[dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(k for p in designs_c for k in p))


def _check_manifest(out: Path, spec: dict[str, Any]) -> None:
    if out.exists() and not out.is_dir():
        raise SweepError(f"{out} is a file: the sweep folder must be a directory")
    path = out / "manifest.json"
    if not path.exists():
        if out.exists() and any(out.iterdir()):
            raise SweepError(f"{out} is not empty and holds no sweep manifest: choose a new or empty folder")
        return
    try:
        manifest = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise SweepError(f"{path} is unreadable ({error}): move it away or choose another folder") from None
    if manifest.get("spec_hash") == spec["hash"]:
        return
    old = manifest.get("parts", {})
    differ = [k for k, v in spec["parts"].items() if old.get(k) != v] or ["format"]
    raise SweepError(
        f"{out} holds a different sweep ({', '.join(differ)} differ): a sweep resumes only into its own "
        "folder; choose another --out, or delete the folder to start over"
    )


def _prepare(out: Path | None, manifest: dict[str, Any], designs_c: list[dict[str, Any]]) -> None:
    if out is None:
        return
    (out / "chunks").mkdir(parents=True, exist_ok=True)
    if not (out / "manifest.json").exists():
        with _Atomic(out / "designs.json", "w") as handle:
            json.dump(designs_c, handle)
        with _Atomic(out / "manifest.json", "w") as handle:
            json.dump(manifest, handle, indent=2)


def _assemble(designs_c, names, chunks, done) -> SweepTable:
    rows = []
    for k in range(len(chunks)):
        result = done[k]
        for j, i in enumerate(result["index"].tolist()):
            row = {"index": i, "status": str(result["status"][j]), "error": str(result["error"][j]),
                   **designs_c[i]}
            row.update({c: float(v) for c, v in zip(names, result["values"][j], strict=True)})
            rows.append(row)
    rows.sort(key=lambda r: r["index"])
    return SweepTable(tuple(_parameters(designs_c)), names, rows)


def load_table(out: str | Path) -> SweepTable:
    """The table of a finished sweep folder (its manifest and chunk files).

    Raises:
        SweepError: When the folder holds no manifest or some chunks are missing.
    """
    out = Path(out)
    try:
        manifest = json.loads((out / "manifest.json").read_text())
        designs_c = json.loads((out / "designs.json").read_text())
    except (OSError, ValueError) as error:
        raise SweepError(f"{out} holds no readable sweep ({error})") from None
    names = tuple(manifest["criteria"])
    size = int(manifest["chunk_size"])
    chunks = [list(range(s, min(s + size, len(designs_c)))) for s in range(0, len(designs_c), size)]
    done = {}
    for k, idx in enumerate(chunks):
        found = _read_chunk(out, manifest["spec_hash"], names, k, idx)
        if found is None:
            raise SweepError(f"{out}: chunk {k} is missing; rerun the sweep to finish it")
        done[k] = found
    table = _assemble(designs_c, names, chunks, done)
    table.out, table.spec_hash, table.reused_chunks = out, manifest["spec_hash"], list(range(len(chunks)))
    return table


__all__ = [
    "CRITERIA",
    "DEFAULT_CHUNK_SIZE",
    "WORKSPACE_CRITERIA",
    "Case",
    "Criterion",
    "CriterionError",
    "Options",
    "SweepTable",
    "axis_values",
    "check_bounds",
    "check_criteria",
    "check_execution",
    "connect",
    "drilling_coverage",
    "evaluate",
    "evaluate_designs",
    "gci",
    "grid",
    "latin_hypercube",
    "load_table",
    "machine_workers",
    "max_tilt_x_rad",
    "max_tilt_y_rad",
    "peak_force_N",
    "random_designs",
    "run_sweep",
    "singularity_margin",
    "spec_hash",
    "tip_volume_m3",
    "workspace_volume",
    "write_csv",
]
