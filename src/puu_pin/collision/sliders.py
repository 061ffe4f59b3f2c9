"""The slider-bone distance table: exact distances over the stroke, bounds for the broad phase.

The entries are computed when first needed: a sweep's workspace and drilling plans ask for a
few dozen of the ~600 (each a coal query of about 100 us against the bone's BVH), and most
designs for none. Every entry is the value the full table would hold, bit for bit (tested).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import coal
import numpy as np

from puu_pin.collision.bone_model import BoneGeometry, coal_distance, distance_request
from puu_pin.collision.sizes import Dimensions
from puu_pin.design import Design
from puu_pin.kinematics import LEG_ANGLES, rail_point, yaw_matrix

SLIDER_TABLE_STEP = 0.0005
"""Spacing of the slider-bone distance table in actuator displacement [m]."""


@dataclass
class SliderTable:
    """Signed slider-bone distances at actuator displacements ``d0 + step * j`` (coal, exact).

    A slider only translates along its rail, so its distance to the bone is a 1-Lipschitz
    function of its displacement d: between two table points the true value is within
    ``|d - d_j|`` of the table value at the nearest point d_j. Entries are computed on first
    use (:meth:`bounds` computes those it reads; :attr:`distance` all of them).

    Attributes:
        d0: First displacement [m].
        step: Spacing [m].
        dims: Shape sizes of the design (the slider box and the rails' radius).
        geometry: The bone geometry the distances are to.
        grid: (M,) the table's displacements [m], ``d0 + step * j`` as ``np.arange`` rounds them.
    """

    d0: float
    step: float
    dims: Dimensions = field(repr=False)
    geometry: BoneGeometry = field(repr=False)
    grid: np.ndarray = field(repr=False)
    _values: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._values = np.full((3, self.grid.size), np.nan)  # NaN: not computed yet

    @property
    def size(self) -> int:
        """Entries per slider (M)."""
        return int(self.grid.size)

    @property
    def distance(self) -> np.ndarray:
        """(3, M) signed distances [m] of slider_1..3 (negative inside or overlapping); all computed."""
        for leg in range(3):
            self._fill(leg, np.arange(self.size))
        return self._values

    @property
    def computed(self) -> int:
        """How many entries have been computed so far (of 3 M)."""
        return int(np.count_nonzero(~np.isnan(self._values)))

    def bounds(self, leg: int, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds (N,) of slider ``leg``'s distance at displacements d (N,)."""
        pos = (d - self.d0) / self.step
        j = np.rint(pos).astype(np.int64)
        inside = (j >= 0) & (j < self.size)
        self._fill(leg, np.unique(j[inside]))
        value = self._values[leg, np.clip(j, 0, self.size - 1)]
        slack = np.abs(pos - j) * self.step + 1e-12
        return np.where(inside, value - slack, -np.inf), np.where(inside, value + slack, np.inf)

    def _fill(self, leg: int, columns: np.ndarray) -> None:
        """Compute the entries ``columns`` of ``leg`` not computed yet."""
        todo = columns[np.isnan(self._values[leg, columns])]
        if todo.size == 0:
            return
        box = coal.Box(*(2 * self.dims.slider_half_extents))
        geometry = self.geometry
        Rb, tb = geometry.bone.rotation, geometry.bone.translation
        d = self.grid
        values = np.empty(todo.size)
        centres = np.empty((todo.size, 3))
        for k, j in enumerate(todo):
            rot, pos = slider_pose(self.dims, leg, float(d[j]))
            centres[k] = pos
            # A fresh request and result per query, as signed_bone_distance: a reused one warm
            # starts GJK and moves the last digit.
            values[k] = coal_distance(
                box, Rb.T @ rot, (pos - tb) @ Rb, geometry.bvh, distance_request(), coal.DistanceResult()
            )
        # One inside-the-volume test for the entries at positive distance (a BVH is a surface).
        outside = values > 0.0
        if outside.any():
            inside = geometry.bone.contains(centres[outside])
            flipped = values[outside]
            flipped[inside] = -flipped[inside]
            values[outside] = flipped
        self._values[leg, todo] = values


def slider_pose(dims: Dimensions, leg: int, d: float) -> tuple[np.ndarray, np.ndarray]:
    """World rotation (3, 3) and centre (3,) of slider ``leg`` (0-based) at displacement d [m]."""
    return yaw_matrix(LEG_ANGLES[leg]), rail_point(dims.base_radius, leg, d)


def slider_table(
    design: Design, dims: Dimensions, geometry: BoneGeometry, step: float = SLIDER_TABLE_STEP
) -> SliderTable:
    """The table of the three slider-bone distances over the stroke (plus one step each side).

    Each entry is :func:`~puu_pin.collision.bone_model.signed_bone_distance` of the slider box
    at that displacement (the tests compare them), computed when first read.
    """
    d = np.arange(-design.stroke - step, design.stroke + 1.5 * step, step)
    return SliderTable(d0=float(d[0]), step=step, dims=dims, geometry=geometry, grid=d)
