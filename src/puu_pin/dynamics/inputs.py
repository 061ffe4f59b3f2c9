"""Checked sample arrays of the inverse dynamics: (N, width) floats, finite, one N for all."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def samples(name: str, value: ArrayLike, width: int, n: int | None = None) -> np.ndarray:
    """(N, width) float array from (width,) or (N, width); finite, else ValueError naming where.

    Args:
        name: The argument's name, for the messages.
        value: The samples.
        width: Components per sample.
        n: Samples expected; one sample is broadcast to n. None: any number.
    """
    a = np.asarray(value, dtype=float)
    if a.ndim not in (1, 2) or a.shape[-1] != width:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}); got {a.shape}")
    a = np.atleast_2d(a)
    if a.shape[0] == 0:
        raise ValueError(f"{name} has no samples (shape {a.shape}); at least one ({width},) sample is needed")
    if n is not None and a.shape[0] != n:
        if a.shape[0] == 1:
            a = np.broadcast_to(a, (n, width))
        else:
            raise ValueError(f"{name} has {a.shape[0]} samples; expected {n}")
    if not np.all(np.isfinite(a)):
        k, j = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"{name} must be finite; got {a[k, j]!r} at sample {k}, component {j}")
    return np.ascontiguousarray(a)


def motion_samples(
    names: tuple[str, str, str], values: tuple[ArrayLike, ArrayLike, ArrayLike], width: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, rates and accelerations as :func:`samples`, N set by the positions."""
    x = samples(names[0], values[0], width)
    n = x.shape[0]
    return x, samples(names[1], values[1], width, n), samples(names[2], values[2], width, n)


def wrench_samples(tool_wrench: ArrayLike | None, n: int) -> np.ndarray | None:
    """(n, 6) tool wrenches (force [N]; torque [N m]) from (6,) or (n, 6); None stays None."""
    if tool_wrench is None:
        return None
    return samples("tool_wrench", tool_wrench, 6, n)
