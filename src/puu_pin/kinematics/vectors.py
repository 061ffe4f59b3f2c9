"""The batched cross product of 3-vectors, shared by the layers above (collision, dynamics)."""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of (..., 3) arrays, np.cross's arithmetic (the same bits).

    np.cross costs tens of microseconds of axis handling a call, which the small batches of a
    trajectory or a drilling plan's feed pay many times over.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


__all__ = ["cross"]
