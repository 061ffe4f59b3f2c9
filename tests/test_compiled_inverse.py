"""The compiled batch IK and feasibility against the numpy route they replace (kept as reference).

Bit for bit where the compiled ``math`` functions give numpy's bits (this project's machines):
the kernels do the numpy route's arithmetic in its order. Neither numpy nor numba promises those
bits (numpy's vector cos, sin, hypot, arctan2 and arcsin differ with the release and the CPU), so
on a machine where they differ the displacements are held to their rounding (1e-12 m) and the
verdicts to the same answers except within 1e-14 rad of a tilt limit.
"""

from __future__ import annotations

import numpy as np
import pytest
from support import compiled_math_is_numpys

from puu_pin import Design
from puu_pin.kinematics import angle_range, feasible, solve, unlimited
from puu_pin.kinematics.feasibility import feasible_reference
from puu_pin.kinematics.inverse import solve_flat_reference

D_ROUNDING = 1e-12
"""Where the compiled math is not numpy's: the largest difference of the two routes' d [m]."""


def _same_d(fast: np.ndarray, ref: np.ndarray) -> None:
    """The same displacements: bit for bit where the math agrees, else to its rounding (NaN rows
    at the same places either way)."""
    if compiled_math_is_numpys():
        np.testing.assert_array_equal(fast, ref)
    else:
        np.testing.assert_array_equal(np.isnan(fast), np.isnan(ref))
        np.testing.assert_allclose(fast, ref, rtol=0, atol=D_ROUNDING)


def _random_poses(design: Design, n: int, seed: int):
    rng = np.random.default_rng(seed)
    if design.mobility == "2R1T":
        return rng.uniform(-2.5, 2.5, n), rng.uniform(-2.5, 2.5, n), rng.uniform(0.0, 0.15, n)
    return rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n), rng.uniform(0.0, 0.15, n)


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
@pytest.mark.parametrize("limited", [True, False])
@pytest.mark.parametrize("check_limits", [True, False])
def test_solve_is_the_numpy_route_bit_for_bit(mobility, limited, check_limits):
    """d, reason, leg and margin equal to the last bit, failures of every kind included."""
    base = Design(mobility=mobility)
    design = base if limited else unlimited(base)
    c = _random_poses(design, 60_000, 11)
    fast = solve(design, check_limits=check_limits, **dict(zip(design.coordinates, c, strict=True)))
    ref = solve_flat_reference(design, *c, check_limits, False)
    _same_d(fast.d, ref.d)  # NaN rows at the same places
    np.testing.assert_array_equal(fast.reason, ref.reason)
    np.testing.assert_array_equal(fast.leg, ref.leg)
    np.testing.assert_array_equal(fast.margin, ref.margin)
    reasons = set(np.unique(ref.reason).tolist())
    assert {0, 1} <= reasons and (not check_limits or {2, 3} & reasons)  # failures exercised
    assert 0.005 < fast.ok.mean() < 0.995


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
@pytest.mark.parametrize("limited", [True, False])
@pytest.mark.parametrize("check_limits", [True, False])
def test_feasible_is_the_numpy_route(mobility, limited, check_limits):
    base = Design(mobility=mobility, theta0=1.1, stroke=0.03)
    design = base if limited else unlimited(base)
    c = _random_poses(design, 60_000, 5)
    fast = feasible(design, *c, check_limits=check_limits)
    ref = feasible_reference(design, *c, check_limits=check_limits)
    assert 0.005 < ref.mean() < 0.995
    np.testing.assert_array_equal(fast, ref)


def test_compiled_paths_near_home_and_in_short_calls():
    """The bench's range (no failures) and calls of 0, 1 and 257 poses (the block edges)."""
    design = Design()
    rng = np.random.default_rng(2)
    for n in (0, 1, 255, 256, 257, 5000):
        c = (
            rng.uniform(-0.35, 0.35, n),
            rng.uniform(-0.35, 0.35, n),
            design.home_height + rng.uniform(-0.02, 0.02, n),
        )
        ref = solve_flat_reference(design, *c, True, False)
        fast = solve(design, alpha=c[0], beta=c[1], z=c[2])
        _same_d(fast.d, ref.d)
        np.testing.assert_array_equal(fast.reason, ref.reason)
        np.testing.assert_array_equal(feasible(design, *c), feasible_reference(design, *c))


@pytest.mark.parametrize("axis", ["alpha", "beta"])
def test_compiled_feasible_at_the_tilt_boundary(axis):
    """Within 1e-12 rad of a range end, where the last bit decides, the two routes agree."""
    design = Design()
    for d in (design, unlimited(design)):
        rng = angle_range(d, axis, "home")
        angles = np.concatenate([e + np.linspace(-1e-12, 1e-12, 401) for e in (rng.low, rng.high)])
        zero = np.zeros_like(angles)
        alpha, beta = (angles, zero) if axis == "alpha" else (zero, angles)
        z = np.full_like(angles, design.home_height)
        ref = feasible_reference(d, alpha, beta, z)
        fast = feasible(d, alpha, beta, z)
        if compiled_math_is_numpys():
            np.testing.assert_array_equal(fast, ref)
        else:  # the last bit of cos/asin decides within a few ULP of the limit, nowhere else
            flips = angles[1:][ref[1:] != ref[:-1]]
            near = np.abs(angles[:, None] - flips[None, :]).min(axis=1) < 1e-14
            np.testing.assert_array_equal(fast[~near], ref[~near])
        assert ref.any() and not ref.all()


def test_bad_input_still_raises_before_the_kernel():
    design = Design()
    with pytest.raises(ValueError, match="'beta' must be finite"):
        solve(design, alpha=np.zeros(3), beta=np.array([0.0, np.nan, 0.0]), z=np.full(3, 0.07))
    with pytest.raises(ValueError, match="unknown"):
        solve(design, alpha=0.0, beta=0.0, x=0.07)


CACHE_PROBE = """
import numpy as np, puu_pin
from puu_pin.kinematics import compiled_inverse, feasible
feasible(puu_pin.Design(), np.zeros(3), np.zeros(3), np.full(3, 0.07))
stats = compiled_inverse.solve_2r1t.stats
print(sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
"""


def test_kernels_compile_once_then_load_from_the_disk_cache(tmp_path):
    """cache=True: a fresh process compiles into the cache, the next one only loads it."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}

    def run() -> list[int]:
        out = subprocess.run(
            [sys.executable, "-c", CACHE_PROBE], env=env, capture_output=True, text=True, check=True
        )
        return [int(v) for v in out.stdout.split()]

    assert run() == [0, 1]  # compiled, and written
    assert any(p.is_file() for p in tmp_path.rglob("*"))  # into this folder (its file names are numba's)
    assert run() == [1, 0]  # loaded
