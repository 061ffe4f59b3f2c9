"""Collision kernels against the routes they replaced, in the same run: time and same bits.

- the golden-section search of a box / cylinder SDF along segments
  (``segments.segment_convex_sdf``, compiled) against ``segments.golden_search`` (numpy);
- a part's distance-grid bounds (``DistanceGrid.part_bounds``, compiled) against
  ``DistanceGrid.bounds`` and the minimum over the samples (numpy);
- ``segments.frame_z_along`` (``kinematics.vectors.cross``) against the same with ``np.cross``.

Run: python bench/bench_collision_kernels.py   (one core: BLAS threads 1)
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import functools
import timeit

import numpy as np

from puu_pin.collision import bone_geometry, load_bone
from puu_pin.collision.segments import (
    box_sdf,
    cylinder_sdf,
    frame_z_along,
    golden_search,
    segment_convex_sdf,
)


def best_of(function, number: int, repeat: int = 5) -> float:
    """Seconds a call, best of ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def report(name: str, fast, slow, number: int) -> None:
    """Time the fast call and its reference (``number`` and ``number`` / 4 calls a run); compare bits."""
    t_fast, t_slow = best_of(fast, number), best_of(slow, max(1, number // 4))
    times = f"{t_fast * 1e6:9.1f} us {t_slow * 1e6:9.1f} us {t_slow / t_fast:7.1f}x"
    print(f"  {name:<44} {times}   same bits: {equal(fast, slow)}")


def equal(fast, slow) -> bool:
    """Whether two calls give the same arrays, bit for bit (a tuple of arrays compared item by item)."""
    a, b = fast(), slow()
    pairs = zip(a, b, strict=True) if isinstance(a, tuple) else [(a, b)]
    return all(np.array_equal(x, y) and np.array_equal(np.signbit(x), np.signbit(y)) for x, y in pairs)


def frame_with_np_cross(direction: np.ndarray) -> np.ndarray:
    z = direction / np.linalg.norm(direction, axis=1, keepdims=True)
    helper = np.where(np.abs(z[:, 0:1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], axis=2)


def main() -> None:
    rng = np.random.default_rng(0)
    print(f"  {'kernel':<44} {'fast':>12} {'reference':>12} {'ratio':>8}")
    half = np.array([0.03, 0.01, 0.02])
    for n in (30, 300, 3000):
        p0, p1 = rng.normal(size=(n, 3)) * 0.1, rng.normal(size=(n, 3)) * 0.1
        shape = (rng.uniform(0.005, 0.05, n), rng.uniform(0.001, 0.04, n))
        segment_convex_sdf(p0, p1, box_sdf, half)  # numba: load (or compile) outside the timing
        segment_convex_sdf(p0, p1, cylinder_sdf, shape)
        for label, sdf, parameters in (("box", box_sdf, half), ("cylinder", cylinder_sdf, shape)):
            fast = functools.partial(segment_convex_sdf, p0, p1, sdf, parameters)
            slow = functools.partial(golden_search, p0, p1, sdf, parameters)
            report(f"golden search, {label}, {n} segments", fast, slow, 20)
    grid = bone_geometry(load_bone()).grid
    for rows, k in ((20, 70), (300, 100), (2000, 8)):
        points = rng.uniform(grid.box_lo - 0.01, grid.box_hi + 0.01, size=(rows, k, 3))
        interior = np.ones(k, dtype=bool)
        fast = functools.partial(grid.part_bounds, points, interior)
        slow = functools.partial(grid._part_bounds_numpy, points, interior)
        report(f"grid bounds, {rows} rows x {k} samples", fast, slow, 20)
    for n in (8, 300):
        direction = rng.normal(size=(n, 3))
        fast = functools.partial(frame_z_along, direction)
        slow = functools.partial(frame_with_np_cross, direction)
        report(f"frame_z_along, {n} directions", fast, slow, 200)


if __name__ == "__main__":
    main()
