"""The three legs: their angles about the base, and the failure codes of a leg's solve.

One copy of each: every layer that places a leg (inverse and forward kinematics, the collision
scene, the plots) reads the angles here, and every solver reports a failure with these codes.
"""

from __future__ import annotations

import math

import numpy as np

LEG_ANGLES = tuple(2.0 * math.pi * k / 3.0 for k in range(3))
"""phi_i [rad] of legs 1, 2, 3 about world z: 0, 120, 240 deg, counter-clockwise, leg 1 on +x."""

LEG_COS = tuple(math.cos(phi) for phi in LEG_ANGLES)
LEG_SIN = tuple(math.sin(phi) for phi in LEG_ANGLES)
LEG_DIRECTIONS = tuple(zip(LEG_COS, LEG_SIN, strict=True))
"""cos(phi_i), sin(phi_i) as plain floats (each alone, and as (cos, sin) pairs) for the one-pose
paths, where numpy's per-call cost would dominate."""

COS = np.array(LEG_COS)[:, None]
SIN = np.array(LEG_SIN)[:, None]
"""cos(phi_i), sin(phi_i) as (3, 1) columns, so leg-wise formulas broadcast over (3, N)."""

OK, REACH, STROKE, U_JOINT, BRANCH = 0, 1, 2, 3, 4
"""Failure codes of a pose: reachable, a leg cannot reach its rail, a slider beyond its stroke, a
passive angle beyond its U-joint limit, an orientation off the home assembly branch."""

REASONS = {
    OK: "reachable",
    REACH: "leg cannot reach the rail",
    STROKE: "stroke exceeded",
    U_JOINT: "U-joint limit exceeded",
    BRANCH: "orientation outside the home assembly branch (cos alpha + cos beta <= 0)",
}
"""The message of each failure code."""


def rail_point(radius: float, leg: int, z: float = 0.0) -> np.ndarray:
    """The point of rail ``leg`` (0-based) at height z: (R cos phi_i, R sin phi_i, z) [m]."""
    return np.array([radius * LEG_COS[leg], radius * LEG_SIN[leg], z])


def yaw_matrix(angle: float) -> np.ndarray:
    """Rz(angle) as a (3, 3) array."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
