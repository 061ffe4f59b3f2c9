"""The slider-bone distance table: exact distances over the stroke, bounds for the broad phase."""

from __future__ import annotations

from dataclasses import dataclass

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
    ``|d - d_j|`` of the table value at the nearest point d_j.

    Attributes:
        d0: First displacement [m].
        step: Spacing [m].
        distance: (3, M) signed distances [m] of slider_1..3 (negative inside or overlapping).
    """

    d0: float
    step: float
    distance: np.ndarray

    def bounds(self, leg: int, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds (N,) of slider ``leg``'s distance at displacements d (N,)."""
        pos = (d - self.d0) / self.step
        j = np.rint(pos).astype(np.int64)
        inside = (j >= 0) & (j < self.distance.shape[1])
        value = self.distance[leg, np.clip(j, 0, self.distance.shape[1] - 1)]
        slack = np.abs(pos - j) * self.step + 1e-12
        return np.where(inside, value - slack, -np.inf), np.where(inside, value + slack, np.inf)


def slider_pose(dims: Dimensions, leg: int, d: float) -> tuple[np.ndarray, np.ndarray]:
    """World rotation (3, 3) and centre (3,) of slider ``leg`` (0-based) at displacement d [m]."""
    return yaw_matrix(LEG_ANGLES[leg]), rail_point(dims.base_radius, leg, d)


def slider_table(
    design: Design, dims: Dimensions, geometry: BoneGeometry, step: float = SLIDER_TABLE_STEP
) -> SliderTable:
    """Tabulate the three slider-bone distances over the stroke (plus one step each side).

    Each entry is :func:`~puu_pin.collision.bone_model.signed_bone_distance` of the slider box
    at that displacement (the tests compare them); the inside-the-volume test of the entries at
    positive distance is made once for the whole table instead of once per entry.
    """
    d = np.arange(-design.stroke - step, design.stroke + 1.5 * step, step)
    box = coal.Box(*(2 * dims.slider_half_extents))
    table = np.empty((3, d.size))
    centres = np.empty((3, d.size, 3))
    Rb, tb = geometry.bone.rotation, geometry.bone.translation
    for leg in range(3):
        for j, dj in enumerate(d):
            rot, pos = slider_pose(dims, leg, float(dj))
            centres[leg, j] = pos
            # A fresh request and result per query, as signed_bone_distance: a reused one warm
            # starts GJK and moves the last digit.
            table[leg, j] = coal_distance(
                box, Rb.T @ rot, (pos - tb) @ Rb, geometry.bvh, distance_request(), coal.DistanceResult()
            )
    outside = table > 0.0
    if outside.any():
        inside = geometry.bone.contains(centres[outside])
        values = table[outside]
        values[inside] = -values[inside]
        table[outside] = values
    return SliderTable(d0=float(d[0]), step=step, distance=table)
