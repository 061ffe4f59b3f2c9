"""The first-order error budget of the drill tip: actuator error, each geometric tolerance, the load.

Every error source k is uniform on +-a_k and independent (standard deviation a_k / sqrt 3). To
first order the tip moves by sum_k J_k e_k (J the identification Jacobian), so source k
contributes the RMS tip error |J_k| a_k / sqrt 3, and the RMS of the total (sqrt of E|dtip|^2)
is the root sum of squares of the terms. The worst case is sum_k |J_k| a_k (a bound on |dtip|).
The load is not random: the tip deflection under the drilling wrench (``C @ w``) is a separate,
systematic term.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puu_pin.accuracy.compliance import tip_deflection
from puu_pin.accuracy.sensitivity import reading_jacobian, tip_jacobian
from puu_pin.design import ANGULAR, KINDS, PARAMETER_NAMES, Deviations
from puu_pin.exceptions import AccuracyError

ACTUATOR_ERROR = 10e-6
"""Default actuator error (resolution and backlash), +- [m]."""

TOLERANCE = 0.1e-3
"""Default geometric tolerance of every offset, length and zero, +- [m]."""

TILT_TOLERANCE = 0.1e-3 / 0.1
"""Default rail tilt tolerance, +- [rad]: 0.1 mm over a 100 mm rail (1 mrad)."""

SOURCES: tuple[str, ...] = (*PARAMETER_NAMES, "actuator_1", "actuator_2", "actuator_3")
"""The budget's terms: the 30 deviations, then each actuator's error."""


@dataclass(frozen=True)
class ErrorBudget:
    """The tip error budget at N poses.

    Attributes:
        sources: Names of the terms (:data:`SOURCES`).
        amplitude: (n_sources,) half-range a_k of each source [m or rad].
        position: (N, n_sources) RMS tip position error of each term [m].
        axis: (N, n_sources) RMS drill axis error of each term [rad].
        position_rms: (N,) RMS tip position error of all terms together [m].
        axis_rms: (N,) RMS axis error together [rad].
        position_worst: (N,) first-order worst case of |dtip| [m].
        covariance: (N, 6, 6) covariance of (tip [m], axis) to first order.
        deflection: (N, 6) tip displacement [m] and rotation [rad] under the load, or zeros.
    """

    sources: tuple[str, ...]
    amplitude: np.ndarray
    position: np.ndarray
    axis: np.ndarray
    position_rms: np.ndarray
    axis_rms: np.ndarray
    position_worst: np.ndarray
    covariance: np.ndarray
    deflection: np.ndarray

    def largest(self) -> tuple[str, float]:
        """The term with the largest RMS position error over the poses, and that error [m]."""
        worst = self.position.max(axis=0)
        k = int(np.argmax(worst))
        return self.sources[k], float(worst[k])

    def by_kind(self) -> dict[str, np.ndarray]:
        """(N,) RMS position error of each kind (base, rail, ..., actuator), legs together [m]."""
        out = {}
        for kind in (*KINDS, "actuator"):
            cols = [
                k for k, s in enumerate(self.sources) if s.split(".")[1 if "." in s else 0].startswith(kind)
            ]
            out[kind] = np.sqrt((self.position[:, cols] ** 2).sum(axis=1))
        return out


def amplitudes(actuator_error: float, tolerance: float, tilt_tolerance: float) -> np.ndarray:
    """The half-range of every source in :data:`SOURCES` [m or rad].

    Raises:
        AccuracyError: A negative or non-finite amplitude.
    """
    for name, value in (
        ("actuator_error", actuator_error),
        ("tolerance", tolerance),
        ("tilt_tolerance", tilt_tolerance),
    ):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise AccuracyError(name, value, "a finite non-negative number (m or rad)")
    geo = [tilt_tolerance if n.split(".")[1] in ANGULAR else tolerance for n in PARAMETER_NAMES]
    return np.array([*geo, actuator_error, actuator_error, actuator_error], dtype=float)


def error_budget(
    robot,
    d: np.ndarray,
    actuator_error: float = ACTUATOR_ERROR,
    tolerance: float = TOLERANCE,
    tilt_tolerance: float = TILT_TOLERANCE,
    wrench: np.ndarray | None = None,
    deviations: Deviations | None = None,
    **compliance: object,
) -> ErrorBudget:
    """The first-order tip error budget at actuator readings d (N, 3) [m].

    Args:
        robot: A :class:`~puu_pin.Robot` (its design is used).
        d: Readings (3,) or (N, 3) [m].
        actuator_error: +- error of each actuator (resolution, backlash) [m].
        tolerance: +- of every base, platform, length and zero deviation [m].
        tilt_tolerance: +- of every rail tilt [rad].
        wrench: Optional tip wrench (force N, torque N m; world), (6,) or (N, 6), for the
            deflection term.
        deviations: The as-built point the budget is linearised about (default the robot's
            design's own deviations, none for a nominal design).
        **compliance: Options of :func:`~puu_pin.accuracy.tip_compliance` for the deflection.
    """
    dd = np.atleast_2d(np.asarray(d, dtype=float))
    a = amplitudes(actuator_error, tolerance, tilt_tolerance)
    J = tip_jacobian(robot.design, robot.design.deviations if deviations is None else deviations, dd)
    J = np.concatenate([J, reading_jacobian(J)], axis=-1)  # (N, 6, 33)
    sigma = a / math.sqrt(3.0)
    position = np.linalg.norm(J[:, :3, :], axis=1) * sigma
    axis = np.linalg.norm(J[:, 3:, :], axis=1) * sigma
    Js = J * sigma
    covariance = Js @ np.swapaxes(Js, 1, 2)
    worst = np.linalg.norm(J[:, :3, :], axis=1) @ a  # a bound: triangle inequality per term
    deflection = np.zeros((dd.shape[0], 6))
    if wrench is not None:
        deflection = np.atleast_2d(tip_deflection(robot, dd, wrench, **compliance))
    return ErrorBudget(
        SOURCES,
        a,
        position,
        axis,
        np.sqrt((position**2).sum(axis=1)),
        np.sqrt((axis**2).sum(axis=1)),
        worst,
        covariance,
        deflection,
    )
