"""Fast paths against the slow, obviously correct routes they replace (issue: speed)."""

from __future__ import annotations

import numpy as np
import pytest

from puu_pin import Design
from puu_pin.kinematics import feasible, solve
from puu_pin.paper.tilt_ranges import angle_range, unlimited


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
@pytest.mark.parametrize("limited", [True, False])
@pytest.mark.parametrize("check_limits", [True, False])
def test_feasible_is_solve_ok(mobility, limited, check_limits):
    design = Design(mobility=mobility)
    design = design if limited else unlimited(design)
    rng = np.random.default_rng(3)
    n = 50_000
    if mobility == "2R1T":
        c = (rng.uniform(-2.5, 2.5, n), rng.uniform(-2.5, 2.5, n), rng.uniform(0.0, 0.15, n))
    else:
        c = (rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n), rng.uniform(0.0, 0.15, n))
    ok = solve(design, check_limits=check_limits, **dict(zip(design.coordinates, c, strict=True))).ok
    fast = feasible(design, *c, check_limits=check_limits)
    assert 0.005 < ok.mean() < 0.995  # both outcomes are exercised
    np.testing.assert_array_equal(fast, ok)


@pytest.mark.parametrize("axis", ["alpha", "beta"])
def test_feasible_at_the_tilt_boundary(axis):
    """Within 1e-12 rad of a range end, where rounding decides, both routes still agree."""
    design = Design()
    for d in (design, unlimited(design)):
        rng = angle_range(d, axis, "home")
        angles = np.concatenate([e + np.linspace(-1e-12, 1e-12, 201) for e in (rng.low, rng.high)])
        zero = np.zeros_like(angles)
        alpha, beta = (angles, zero) if axis == "alpha" else (zero, angles)
        z = np.full_like(angles, design.home_height)
        result = solve(d, alpha=alpha, beta=beta, z=z)
        ok = result.ok
        np.testing.assert_array_equal(ok, np.isfinite(result.d).all(axis=1))  # no OK with NaN d
        np.testing.assert_array_equal(feasible(d, alpha, beta, z), ok)
        assert ok.any() and not ok.all()
