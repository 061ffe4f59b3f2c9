"""3 x 3 linear systems by Cramer's rule: stacks of them in numpy, one of them in plain floats.

The Newton steps of the forward kinematics and the parasitic rates of the velocity maps each
solve a 3 x 3 system per pose; Cramer's rule does it with a few products and no LAPACK call.
"""

from __future__ import annotations

import numpy as np


def solve3_stack(K: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Solve K x = rhs for stacks of 3 x 3 systems; K (3, 3, ...), rhs (3, ...).

    Returns:
        x (3, ...) and det K (...).
    """
    c00 = K[1, 1] * K[2, 2] - K[1, 2] * K[2, 1]
    c01 = K[1, 2] * K[2, 0] - K[1, 0] * K[2, 2]
    c02 = K[1, 0] * K[2, 1] - K[1, 1] * K[2, 0]
    det = K[0, 0] * c00 + K[0, 1] * c01 + K[0, 2] * c02
    inv = np.empty_like(K)
    inv[0, 0], inv[1, 0], inv[2, 0] = c00, c01, c02
    inv[0, 1] = K[0, 2] * K[2, 1] - K[0, 1] * K[2, 2]
    inv[0, 2] = K[0, 1] * K[1, 2] - K[0, 2] * K[1, 1]
    inv[1, 1] = K[0, 0] * K[2, 2] - K[0, 2] * K[2, 0]
    inv[1, 2] = K[0, 2] * K[1, 0] - K[0, 0] * K[1, 2]
    inv[2, 1] = K[0, 1] * K[2, 0] - K[0, 0] * K[2, 1]
    inv[2, 2] = K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0]
    return np.einsum("ij...,j...->i...", inv, rhs) / det, det


def solve3(J, f) -> tuple[float, float, float]:
    """Solve the one 3 x 3 system J x = f, given as nested lists of floats."""
    (a, b, c), (d, e, g), (h, i, k) = J
    co0, co1, co2 = e * k - g * i, g * h - d * k, d * i - e * h
    det = a * co0 + b * co1 + c * co2
    x0 = (f[0] * co0 + b * (g * f[2] - f[1] * k) + c * (f[1] * i - e * f[2])) / det
    x1 = (a * (f[1] * k - g * f[2]) + f[0] * co1 + c * (d * f[2] - f[1] * h)) / det
    x2 = (a * (e * f[2] - f[1] * i) + b * (f[1] * h - d * f[2]) + f[0] * co2) / det
    return x0, x1, x2
