"""Batched spatial algebra in numpy: matrix-vector products over stacks of samples.

Motions are (linear; angular) 6-vectors, Pinocchio's order; every function works on stacks
(leading axes) so that one numpy call serves all the samples of a trajectory.
"""

from __future__ import annotations

import numpy as np


def mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched matrix-vector products A @ x for (N, m, k) and (N, k)."""
    return (A @ x[..., None])[..., 0]


def mtv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched A^T @ x for (N, k, m) and (N, k)."""
    return (x[..., None, :] @ A)[..., 0, :]
