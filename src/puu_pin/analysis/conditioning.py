"""The conditioning measure of a pose: kappa of J with its angle columns divided by r, and its margin.

The workspace, the drilling plans and the sweeps all refuse poses with 1/kappa below a margin
(default :data:`MIN_INVERSE_CONDITION`).
"""

from __future__ import annotations

import numpy as np

from puu_pin.design import Design

MIN_INVERSE_CONDITION = 0.05
"""Default singularity margin: poses with 1/kappa below this (kappa > 20) are refused."""


def condition_number(design: Design, J: np.ndarray) -> np.ndarray:
    """Condition number kappa (N,) of J (N, 3, 3), angle columns divided by r (2R1T).

    The normalisation of :func:`puu_pin.kinematics.singularities.singularity` (``condition``),
    computed here from J alone because its users need nothing else of that module's measures.
    """
    scale = np.array([1 / design.r, 1 / design.r, 1.0]) if design.mobility == "2R1T" else np.ones(3)
    out = np.full(J.shape[0], np.inf)
    finite = np.all(np.isfinite(J), axis=(1, 2))
    if finite.any():
        out[finite] = np.linalg.cond(J[finite] * scale)
    return out


__all__ = ["MIN_INVERSE_CONDITION", "condition_number"]
