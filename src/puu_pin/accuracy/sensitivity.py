"""The identification Jacobian: how the drill tip and axis move with each as-built deviation.

d (tip, axis) / d deviation by central differences of the as-built forward map
(:func:`~puu_pin.accuracy.as_built_tip`), each pose converged to 1e-13 m, so the derivative is
good to about 1e-6 relative. The readings' Jacobian follows exactly from the zero offsets: a
reading is d_true + zero, so d tip / d reading = -d tip / d zero.
"""

from __future__ import annotations

import numpy as np

from puu_pin.accuracy.as_built import as_built_tip
from puu_pin.accuracy.deviations import PARAMETER_NAMES, Deviations
from puu_pin.design import Design

STEP = 1e-6
"""Central-difference step [m or rad]; the closure is solved to 1e-13 m, so this keeps the
truncation (~STEP^2) and rounding (~1e-13 / STEP) errors below 1e-6 relative."""

ZERO_COLUMNS = np.array([k for k, n in enumerate(PARAMETER_NAMES) if n.endswith(".zero")])
"""Columns of the zero offsets, legs 1, 2, 3."""


def tip_jacobian(design: Design, deviations: Deviations, d: np.ndarray) -> np.ndarray:
    """(N, 6, 30) derivative of (tip [m], axis) wrt the 30 deviations at readings d (N, 3).

    Rows: tip x, y, z, then the unit drill axis x, y, z (world). Columns:
    :data:`~puu_pin.accuracy.PARAMETER_NAMES` (m/m or m/rad).
    """
    dd = np.atleast_2d(np.asarray(d, dtype=float))
    base = deviations.vector()
    cols = []
    for k in range(base.size):
        step = np.zeros_like(base)
        step[k] = STEP
        plus = np.concatenate(as_built_tip(design, _unchecked(base + step), dd), axis=1)
        minus = np.concatenate(as_built_tip(design, _unchecked(base - step), dd), axis=1)
        cols.append((plus - minus) / (2 * STEP))
    return np.stack(cols, axis=-1)


def reading_jacobian(jacobian: np.ndarray) -> np.ndarray:
    """(N, 6, 3) derivative of (tip, axis) wrt the actuator readings, from the tip Jacobian."""
    return -jacobian[..., ZERO_COLUMNS]


def _unchecked(vector: np.ndarray) -> Deviations:
    # the perturbed vectors differ from a validated one by STEP: skip the dictionary round trip
    per_leg = vector.reshape(3, -1)
    return Deviations(
        per_leg[:, 0:3].copy(),
        per_leg[:, 3:5].copy(),
        per_leg[:, 5:8].copy(),
        per_leg[:, 8].copy(),
        per_leg[:, 9].copy(),
    )
