"""Compiled golden-section search of a box or cylinder SDF along segments, one numba loop.

:func:`puu_pin.collision.segments.segment_convex_sdf` runs the search in numpy: 40 steps, each a
dozen passes over (N,) arrays, which costs about a millisecond a call for the few hundred
segments of a drilling plan's feed. Here each segment is searched in registers. The arithmetic is
numpy's, operation for operation (same order, ``x * x`` where numpy squares, no fused
multiply-add, no fast-math), so the values are the same bits; the tests compare the two routes.

Only segments with finite end points come here: the caller leaves the others (NaN rows of
invalid poses) to the numpy route, whose NaN and inf propagation this does not copy.

numba is imported here only: :mod:`~puu_pin.collision.segments` imports this module on its first
search (see :mod:`puu_pin.kinematics.compiled_inverse` for the cache).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

G = (math.sqrt(5.0) - 1.0) / 2.0
"""The golden ratio's conjugate, as :mod:`~puu_pin.collision.segments` computes it."""

BOX, CYLINDER = 0, 1
"""The SDF kinds of :func:`search`."""


# Not ``inline="always"``: numba would type and lower its six calls in :func:`search` six times
# (1.15-1.2 s to compile the search, 0.7-0.76 s without), and LLVM inlines the call anyway: the
# same speed and the same bits (measured in docs/performance.md, "The cold start (issue 22,
# fifth round)"; the search's loop has branches and is not vectorized either way).
@njit(cache=True, error_model="numpy")
def _sdf(kind, x, y, z, a, b, c):
    """box_sdf (half sizes a, b, c) or cylinder_sdf (radius a, half height b) at one point."""
    if kind == BOX:
        qx = abs(x) - a
        qy = abs(y) - b
        qz = abs(z) - c
        mx, my, mz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
        return math.sqrt(mx * mx + my * my + mz * mz) + min(max(max(qx, qy), qz), 0.0)
    qr = math.sqrt(x * x + y * y) - a
    qz = abs(z) - b
    mr, mz = max(qr, 0.0), max(qz, 0.0)
    return math.sqrt(mr * mr + mz * mz) + min(max(qr, qz), 0.0)


@njit(cache=True, error_model="numpy")
def search(kind, p0, p1, shape, steps):
    """Minimum (N,) of the SDF along segments p0-p1 ((N, 3), finite), shape (N, 3) per segment.

    ``shape`` rows are (half x, half y, half z) for a box, (radius, half height, unused) for a
    cylinder.
    """
    n = p0.shape[0]
    out = np.empty(n)
    for k in range(n):
        x0, y0, z0 = p0[k, 0], p0[k, 1], p0[k, 2]
        dx, dy, dz = p1[k, 0] - x0, p1[k, 1] - y0, p1[k, 2] - z0
        a, b, c3 = shape[k, 0], shape[k, 1], shape[k, 2]
        lo, hi = 0.0, 1.0
        c = hi - G
        e = lo + G
        fc = _sdf(kind, x0 + c * dx, y0 + c * dy, z0 + c * dz, a, b, c3)
        fe = _sdf(kind, x0 + e * dx, y0 + e * dy, z0 + e * dz, a, b, c3)
        for _ in range(steps):
            if fc < fe:  # the minimum lies in [lo, e]
                hi = e
                t = hi - G * (hi - lo)
                ft = _sdf(kind, x0 + t * dx, y0 + t * dy, z0 + t * dz, a, b, c3)
                c, e = t, c
                fc, fe = ft, fc
            else:
                lo = c
                t = lo + G * (hi - lo)
                ft = _sdf(kind, x0 + t * dx, y0 + t * dy, z0 + t * dz, a, b, c3)
                c, e = e, t
                fc, fe = fe, ft
        f0 = _sdf(kind, x0 + 0.0 * dx, y0 + 0.0 * dy, z0 + 0.0 * dz, a, b, c3)
        f1 = _sdf(kind, x0 + 1.0 * dx, y0 + 1.0 * dy, z0 + 1.0 * dz, a, b, c3)
        out[k] = min(min(fc, fe), min(f0, f1))
    return out


__all__ = ["BOX", "CYLINDER", "search"]
