"""The tip error over many poses under a drilling thrust: over the drill tilts, along a feed.

The thrust acts on the bit along -k (k the drill axis, away from the platform): the bone pushes
the bit back. Without a thrust, the default load's (:meth:`puu_pin.dynamics.DrillingLoad.default`:
the process model in human cortical bone at the default feed, 1000 rpm and the design's bit).
Every pose gets the error budget (:func:`~puu_pin.accuracy.error_budget`) and the deflection under
that thrust (elastic legs by default: leg bending dominates away from home).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from puu_pin import kinematics
from puu_pin.accuracy.budget import ACTUATOR_ERROR, TILT_TOLERANCE, TOLERANCE, ErrorBudget, error_budget
from puu_pin.dynamics import MAX_THRUST, DrillingLoad
from puu_pin.exceptions import AccuracyError


def thrust_wrench(robot, d: np.ndarray, thrust: float | None = None) -> np.ndarray:
    """(N, 6) tip wrench of a thrust [N] along -k at readings d (N, 3): (force, zero torque), world.

    ``thrust`` None: the default load's (:meth:`~puu_pin.dynamics.DrillingLoad.default`).
    """
    if thrust is None:
        thrust = DrillingLoad.default(robot.design).thrust
    if not (isinstance(thrust, (int, float)) and np.isfinite(thrust) and 0 <= thrust <= MAX_THRUST):
        raise AccuracyError(
            "thrust", thrust, f"a number in [0, {MAX_THRUST:g}] N (the drilling-load model's range)"
        )
    design = robot.design
    # the drill axis of the robot's own kinematics (as built: its closure) at these readings
    _, rot = kinematics.tool_pose(design, kinematics.kinematic_model(design).fk(np.atleast_2d(d)))
    return np.concatenate([-float(thrust) * rot[:, :, 2], np.zeros((rot.shape[0], 3))], axis=1)


@dataclass(frozen=True)
class TipErrorMap:
    """Budget and thrust deflection at N poses.

    Attributes:
        d: (N, 3) readings [m] (NaN where the pose is unreachable).
        budget: The :class:`ErrorBudget` at the reachable poses (rows of ``reachable``).
        reachable: (N,) mask.
        position_rms: (N,) RMS tip position error of the tolerances and actuators [m] (NaN outside).
        deflection: (N,) |tip displacement| under the thrust [m] (NaN outside).
    """

    d: np.ndarray
    budget: ErrorBudget
    reachable: np.ndarray
    position_rms: np.ndarray
    deflection: np.ndarray


def tip_error_map(
    robot,
    d: np.ndarray,
    thrust: float | None = None,
    actuator_error: float = ACTUATOR_ERROR,
    tolerance: float = TOLERANCE,
    tilt_tolerance: float = TILT_TOLERANCE,
    legs: str = "elastic",
    **compliance: object,
) -> TipErrorMap:
    """Budget and deflection at readings d (N, 3) [m]; NaN rows of d are skipped.

    ``thrust`` [N], None for the default load's (:func:`thrust_wrench`).
    """
    dd = np.atleast_2d(np.asarray(d, dtype=float))
    ok = np.all(np.isfinite(dd), axis=1)
    good = dd[ok]
    budget = error_budget(
        robot,
        good,
        actuator_error,
        tolerance,
        tilt_tolerance,
        wrench=thrust_wrench(robot, good, thrust),
        legs=legs,
        on_large="nan",  # a map may reach near singularities: NaN where the linear model fails
        **compliance,
    )
    rms = np.full(len(dd), np.nan)
    rms[ok] = budget.position_rms
    defl = np.full(len(dd), np.nan)
    defl[ok] = np.linalg.norm(budget.deflection[:, :3], axis=1)
    return TipErrorMap(dd, budget, ok, rms, defl)


def tilt_grid(robot, n: int = 15, span: float = 0.5) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Readings over an n x n grid of drill tilts (alpha, beta in +-span rad), tip at its home height.

    Returns:
        (alpha (n,), beta (n,), d (n*n, 3) with NaN rows where unreachable), alpha the slow index.
    """
    if robot.design.mobility != "2R1T":
        raise AccuracyError("mobility", robot.design.mobility, "'2R1T' (a 3T robot does not tilt)")
    if robot.design.as_built:
        raise AccuracyError(
            "robot", "as-built", "a nominal robot: the tilt grid is the CAD design's (load(design.nominal))"
        )
    tip, _ = kinematics.tool_pose_from_actuators(robot.design, np.zeros(3))
    a = np.linspace(-span, span, n)
    A, B = np.meshgrid(a, a, indexing="ij")
    d, _ = kinematics.tool_ik(
        robot.design, np.full(A.size, tip[2]), alpha=A.ravel(), beta=B.ravel(), on_unreachable="nan"
    )
    return a, a.copy(), d
