"""Segment geometry of the capsule parts: segment-segment distance, box and cylinder SDFs, golden search.

The distance of a capsule to a convex shape is the minimum of the shape's signed distance
function (SDF) along the capsule's axis minus its radius; that SDF is convex, so a golden-section
search finds the minimum (:data:`GOLDEN_STEPS` steps: 1e-8 of the segment length). For
separated shapes this is the distance; for overlapping ones it is minus the deepest penetration
of the axis plus the radius, which has the same sign as coal's EPA depth but may be smaller in
magnitude.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from puu_pin.kinematics.vectors import cross

GOLDEN_STEPS = 40
"""Golden-section steps along a capsule axis: the interval shrinks to 0.618^40 = 4.5e-9."""

_G = (math.sqrt(5.0) - 1.0) / 2.0


def segment_segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Distance (N,) between segments p1-q1 and p2-q2 ((N, 3) each), Ericson's closed form."""
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        # Parallel segments (denom ~ 0): any s works; take 0 and let the clamping below fix t.
        s = np.where(denom > 1e-14 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = (b * s + f) / e
        s = np.where(t < 0.0, np.clip(-c / a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    gap = r + d1 * s[:, None] - d2 * t[:, None]
    return np.sqrt(np.einsum("ij,ij->i", gap, gap))


def box_sdf(x: np.ndarray, y: np.ndarray, z: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Exact signed distance [m] of points (component arrays) to a centred box of half sizes ``half``."""
    qx = np.abs(x) - half[0]
    qy = np.abs(y) - half[1]
    qz = np.abs(z) - half[2]
    outside = np.sqrt(np.maximum(qx, 0.0) ** 2 + np.maximum(qy, 0.0) ** 2 + np.maximum(qz, 0.0) ** 2)
    return outside + np.minimum(np.maximum(np.maximum(qx, qy), qz), 0.0)


def cylinder_sdf(x: np.ndarray, y: np.ndarray, z: np.ndarray, shape: tuple[float, float]) -> np.ndarray:
    """Exact signed distance [m] of points to a cylinder about z, ``shape`` = (radius, half height)."""
    radius, half_height = shape
    qr = np.sqrt(x * x + y * y) - radius
    qz = np.abs(z) - half_height
    outside = np.sqrt(np.maximum(qr, 0.0) ** 2 + np.maximum(qz, 0.0) ** 2)
    return outside + np.minimum(np.maximum(qr, qz), 0.0)


_COMPILED_KINDS = {box_sdf: 0, cylinder_sdf: 1}
"""The SDFs the compiled search knows, by its kind number (``compiled_segments.BOX``, ``CYLINDER``)."""


def segment_convex_sdf(
    p0: np.ndarray, p1: np.ndarray, sdf: Callable[..., np.ndarray], shape: Any, steps: int = GOLDEN_STEPS
) -> np.ndarray:
    """Minimum (N,) of a convex SDF along segments p0-p1 ((N, 3), in the shape's own frame).

    Golden-section search over t in [0, 1] (the SDF of a convex set is convex, so this finds
    the minimum); the end points are checked too. ``sdf(x, y, z, shape)`` takes component arrays.
    For :func:`box_sdf` and :func:`cylinder_sdf` the segments with finite end points are searched
    by :mod:`puu_pin.collision.compiled_segments` (the same bits); the rest, and any other SDF,
    by :func:`golden_search`, the numpy route.
    """
    kind = _COMPILED_KINDS.get(sdf)
    if kind is None or p0.shape[0] == 0:
        return golden_search(p0, p1, sdf, shape, steps)
    from puu_pin.collision import compiled_segments  # numba: loaded on the first search only

    n = p0.shape[0]
    if kind == compiled_segments.BOX:
        table = np.broadcast_to(np.asarray(shape, dtype=float), (n, 3))
    else:
        radius, half_height = shape
        table = np.column_stack([np.broadcast_to(radius, n), np.broadcast_to(half_height, n), np.zeros(n)])
    finite = np.isfinite(p0).all(axis=1) & np.isfinite(p1).all(axis=1) & np.isfinite(table).all(axis=1)
    if finite.all():
        return compiled_segments.search(kind, *map(_c_order, (p0, p1, table)), steps)
    out = np.empty(n)
    out[finite] = compiled_segments.search(kind, *(_c_order(a[finite]) for a in (p0, p1, table)), steps)
    rest = ~finite
    parameters = tuple(table[rest].T) if kind == compiled_segments.BOX else tuple(table[rest, :2].T)
    out[rest] = golden_search(p0[rest], p1[rest], sdf, parameters, steps)
    return out


def _c_order(a: np.ndarray) -> np.ndarray:
    # One layout for numba: a kernel compiles once per argument layout.
    return np.ascontiguousarray(a, dtype=float)


def golden_search(
    p0: np.ndarray, p1: np.ndarray, sdf: Callable[..., np.ndarray], shape: Any, steps: int = GOLDEN_STEPS
) -> np.ndarray:
    """:func:`segment_convex_sdf` in numpy, for any SDF (the reference of the compiled search)."""
    x0, y0, z0 = p0[:, 0], p0[:, 1], p0[:, 2]
    dx, dy, dz = p1[:, 0] - x0, p1[:, 1] - y0, p1[:, 2] - z0

    def f(t):
        return sdf(x0 + t * dx, y0 + t * dy, z0 + t * dz, shape)

    n = p0.shape[0]
    lo = np.zeros(n)
    hi = np.ones(n)
    c = hi - _G
    e = lo + _G
    fc, fe = f(c), f(e)
    for _ in range(steps):
        left = fc < fe  # the minimum lies in [lo, e]
        hi = np.where(left, e, hi)
        lo = np.where(left, lo, c)
        width = hi - lo
        t = np.where(left, hi - _G * width, lo + _G * width)
        ft = f(t)
        c, e = np.where(left, t, e), np.where(left, c, t)
        fc, fe = np.where(left, ft, fe), np.where(left, fc, ft)
    return np.minimum(np.minimum(fc, fe), np.minimum(f(np.zeros(n)), f(np.ones(n))))


def frame_z_along(direction: np.ndarray) -> np.ndarray:
    """Rotations (N, 3, 3) whose z axis is the unit direction (N, 3) (for capsule transforms)."""
    z = direction / np.linalg.norm(direction, axis=1, keepdims=True)
    helper = np.where(np.abs(z[:, 0:1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    x = cross(helper, z)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = cross(z, x)
    return np.stack([x, y, z], axis=2)


__all__ = ["GOLDEN_STEPS", "golden_search", "segment_convex_sdf", "segment_segment_distance"]
