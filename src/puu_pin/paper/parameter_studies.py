"""The paper's parameter studies: how the tilt and the actuators change with L and with theta0.

The leg-length study (L 50 -> 100 mm, :data:`~puu_pin.paper.claimed_values.LEG_STUDY_M`) has
two readings (:func:`leg_length_variants`) and states a :func:`percent_change` of the tilt; the
initial-angle study (:data:`~puu_pin.paper.claimed_values.THETA0_STUDY_DEG`, the paper's Fig. 5)
plots the actuator positions against alpha and beta (:func:`actuator_curves`) and states a
:func:`trend`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from puu_pin.design import Design
from puu_pin.kinematics import solve
from puu_pin.paper.claimed_values import THETA0_STUDY_DEG


def leg_length_variants(base: Design) -> dict[str, Callable[[float], Design]]:
    """The two readings of the paper's leg-length study: name -> (L [m] -> design).

    The paper does not say what else changes with L: either theta0 stays (and R = r + L cos
    theta0 grows with L), or the base radius R stays (and theta0 = acos((R - r) / L) follows).
    """
    return {
        f"theta0 = {math.degrees(base.theta0):.4g} deg, R = r + L cos theta0": lambda L: base.replace(
            leg_length=L
        ),
        f"R = {base.R * 1e3:.2f} mm fixed, theta0 derived": lambda L: Design.from_base_radius(
            base.R,
            **{
                k: v
                for k, v in base.replace(leg_length=L).to_dict().items()
                if k not in ("theta0", "base_radius")
            },
        ),
    }


def percent_change(before: float, after: float) -> float:
    """Change from ``before`` to ``after`` in percent of ``before``."""
    return 100.0 * (after - before) / before


def trend(values: tuple[float, ...]) -> str:
    """``"increases"``, ``"decreases"``, ``"constant"`` or ``"not monotonic"`` along ``values``."""
    diffs = np.diff(values)
    if np.all(diffs > 0):
        return "increases"
    if np.all(diffs < 0):
        return "decreases"
    if np.all(diffs == 0):
        return "constant"
    return "not monotonic"


def actuator_curves(
    design: Design, axis: str, angles_deg: np.ndarray, theta0s_deg: tuple[float, ...] = THETA0_STUDY_DEG
) -> dict[float, np.ndarray]:
    """Actuator positions d (K, 3) [m] against alpha (beta = 0) or beta (alpha = 0) at z0.

    One array per initial angle theta0 (R = r + L cos theta0 and z0 = L sin theta0 follow it);
    no limits are applied (the paper's Fig. 5 axes); NaN where a leg cannot reach.
    """
    out = {}
    angles = np.radians(np.asarray(angles_deg, dtype=float))
    for theta in theta0s_deg:
        d = design.replace(theta0=math.radians(theta))
        zero = np.zeros_like(angles)
        alpha, beta = (angles, zero) if axis == "alpha" else (zero, angles)
        out[float(theta)] = solve(d, check_limits=False, alpha=alpha, beta=beta, z=d.home_height).d
    return out
