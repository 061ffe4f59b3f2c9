"""What a paper check is: its poses (:class:`Grid`), its input (:class:`Context`), its result.

A check is a function ``(context) -> list[CheckResult]``; a :class:`Check` names it for the
report. Each result holds, for one variant (``printed``, ``reading`` ...) of one equation group,
the poses it was evaluated at and signed errors (variant minus exact) in columns whose names
carry their unit (``err_d1_mm``, ``err_alpha_deg``, ``relerr_J``: see
:mod:`puu_pin.paper.check_output`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from puu_pin.design import Design


@dataclass(frozen=True)
class Grid:
    """Platform poses (alpha, beta, z) of the check, flattened (N,), SI.

    Attributes:
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        z: Height of O' [m].
        angles: The distinct angle values [rad] (used for the one-angle checks of eqs 7, 8).
        heights: The distinct heights [m] (used for eq 9).
    """

    alpha: np.ndarray
    beta: np.ndarray
    z: np.ndarray
    angles: np.ndarray
    heights: np.ndarray

    def __len__(self) -> int:
        return int(self.alpha.size)


MAX_ANGLE_DEG = 90.0
"""Largest ``angle_max_deg`` of a check grid [deg] (a tilt past 90 deg turns the platform over)."""

MAX_Z_OFFSET_MM = 1000.0
"""Largest |z offset| of a check grid [mm]: a height 1 m from home is no pose of this robot."""

MAX_GRID_POSES = 250_000
"""Most poses of a check grid (the default grid has 147)."""


def make_grid(
    design: Design,
    angle_max_deg: float = 30.0,
    angle_step_deg: float = 10.0,
    z_offsets_mm: Sequence[float] = (-10.0, 0.0, 10.0),
) -> Grid:
    """The full tensor grid alpha x beta x z: angles in [-max, max] deg, z = z0 + offsets.

    Args:
        design: The design (z0 = its home height).
        angle_max_deg: Largest |alpha| and |beta| [deg].
        angle_step_deg: Step of alpha and beta [deg]; 0 is always on the grid.
        z_offsets_mm: Heights relative to z0 [mm].

    Raises:
        ValueError: For a step that is not positive and finite, a maximum outside
            [0, :data:`MAX_ANGLE_DEG`], no heights or a height beyond :data:`MAX_Z_OFFSET_MM`, or
            a grid of more than :data:`MAX_GRID_POSES` poses.
    """
    finite = math.isfinite(angle_step_deg) and math.isfinite(angle_max_deg)
    offsets = [float(v) for v in z_offsets_mm]
    if (
        not finite
        or not angle_step_deg > 0
        or not 0 <= angle_max_deg <= MAX_ANGLE_DEG
        or len(offsets) == 0
        or not all(abs(v) <= MAX_Z_OFFSET_MM for v in offsets)  # NaN fails it too
    ):
        raise ValueError(
            f"grid needs a finite angle_step_deg > 0, angle_max_deg in [0, {MAX_ANGLE_DEG:g}] deg and "
            f"at least one z offset within +-{MAX_Z_OFFSET_MM:g} mm; got {angle_step_deg}, "
            f"{angle_max_deg}, {offsets}"
        )
    n = math.floor(angle_max_deg / angle_step_deg + 1e-9)
    poses = (2 * n + 1) ** 2 * len(set(offsets))
    if poses > MAX_GRID_POSES:
        raise ValueError(
            f"grid of angle_max_deg {angle_max_deg:g} in steps of angle_step_deg {angle_step_deg:g} and "
            f"{len(set(offsets))} heights has {poses:,} poses, more than {MAX_GRID_POSES:,}: use a "
            "larger step"
        )
    angles = np.radians(angle_step_deg * np.arange(-n, n + 1))
    heights = design.home_height + 1e-3 * np.asarray(sorted(set(offsets)), dtype=float)
    a, b, z = np.meshgrid(angles, angles, heights, indexing="ij")
    return Grid(alpha=a.ravel(), beta=b.ravel(), z=z.ravel(), angles=angles, heights=heights)


@dataclass
class CheckResult:
    """Errors of one variant of one equation group at a set of poses.

    Attributes:
        check: Short name of the check (``ik``, ``tool_ik``, ``fk_assumed`` ...).
        equations: The paper's equation numbers (``"1-3"``).
        variant: ``printed``, ``reading`` or another named variant.
        alpha: (N,) pose alpha [rad].
        beta: (N,) pose beta [rad].
        z: (N,) pose z of O' [m].
        errors: Column name -> (N,) signed error (variant - exact) in the column's unit; NaN
            where the variant has no value (e.g. ``acos`` of a number above 1).
        note: One line on what the variant is.
    """

    check: str
    equations: str
    variant: str
    alpha: np.ndarray
    beta: np.ndarray
    z: np.ndarray
    errors: dict[str, np.ndarray] = field(default_factory=dict)
    note: str = ""

    def __len__(self) -> int:
        return int(np.size(self.alpha))


@dataclass(frozen=True)
class Context:
    """What every check is run on.

    Attributes:
        design: The design.
        grid: The poses.
        check_limits: Keep only poses reachable within the stroke and U-joint limits (else every
            pose whose legs close).
    """

    design: Design
    grid: Grid
    check_limits: bool = True


CheckFunction = Callable[[Context], list[CheckResult]]


@dataclass(frozen=True)
class Check:
    """A named check of the report.

    Attributes:
        name: Short name, the ``check`` column.
        equations: The paper's equation numbers.
        run: ``(context) -> list[CheckResult]``.
        description: What is compared with what, for the report header.
    """

    name: str
    equations: str
    run: CheckFunction
    description: str
