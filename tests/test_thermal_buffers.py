"""The heat step in buffers (issue 22, fifth round) against the former step, bit for bit.

``conduct`` builds the right-hand side in a buffer the banded solve overwrites, tests the power's
finiteness through its sum and scales the dose rate in place; ``heat_of_run`` hands it one power
array a run. tests/thermal_reference.py keeps the former step (a fresh array per expression).
"""

import numpy as np
import pytest
from thermal_reference import reference_conduct

from puu_pin.drilling import HeatOptions, default_hole, simulate
from puu_pin.drilling import heat as heat_module
from puu_pin.exceptions import InvalidValueError
from puu_pin.process import Grid, conduct, thermal

FIELDS = ("temperature_c", "peak_c", "cem43", "probe_c")


def _same(a, b) -> None:
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), name
    for name in ("heat_in", "heat_stored", "heat_lost"):
        assert getattr(a, name) == getattr(b, name), name


def _moving_source(nz, nr):
    """A source walking down the layers, switched off for a few steps, one array a call."""
    rng = np.random.default_rng(3)
    share = rng.uniform(0.5, 1.5, nr)

    def power(k, tk):
        q = np.zeros((nz, nr))
        if k % 7 != 3:
            q[(k // 2) % nz] = share * (0.4 + 0.1 * np.sin(tk))
        return q

    return power


@pytest.mark.parametrize("shape", [(30, 12), (7, 40), (20, 20)])
@pytest.mark.parametrize("ends", ["body", "insulated"])
@pytest.mark.parametrize("superlu", [False, True])
def test_conduct_equals_the_former_step(shape, ends, superlu, monkeypatch):
    # (30, 12) layer by layer, (7, 40) ring by ring (the reordered band), SuperLU for wide grids
    if superlu:
        monkeypatch.setattr(thermal, "BAND_MAX", 0)
    nz, nr = shape
    grid = Grid.uniform(4e-3, nr, -1e-3, -1e-3 + nz * 0.25e-3, nz)
    t = np.arange(61) * 0.05
    probes = np.array([[0, 0], [nz // 2, nr - 1], [nz - 1, nr // 3]])
    power = _moving_source(nz, nr)
    fast = conduct(grid, t, power, ends=ends, probes=probes)
    _same(fast, reference_conduct(grid, t, power, ends=ends, probes=probes))
    assert fast.balance_error < 1e-10


def test_conduct_with_one_array_for_every_step_and_a_transposed_power():
    # a caller that hands back the same array (as heat_of_run does) and one that is not contiguous
    nz, nr = 16, 10
    grid = Grid.uniform(3e-3, nr, 0.0, nz * 0.25e-3, nz)
    t = np.arange(41) * 0.05
    q = np.zeros((nz, nr))
    qt = np.zeros((nr, nz))

    def same_array(k, tk):
        q[:] = 0.0
        q[k % nz] = 0.3
        return q

    def fresh(k, tk):
        out = np.zeros((nz, nr))
        out[k % nz] = 0.3
        return out

    def transposed(k, tk):
        qt[:] = 0.0
        qt[:, k % nz] = 0.3
        return qt.T

    ref = reference_conduct(grid, t, fresh)
    _same(conduct(grid, t, same_array), ref)
    _same(conduct(grid, t, transposed), ref)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_conduct_still_refuses_a_non_finite_power(bad):
    grid = Grid.uniform(3e-3, 8, 0.0, 2e-3, 8)
    t = np.arange(6) * 0.05

    def power(k, tk):
        q = np.zeros((8, 8))
        if k == 3:
            q[2, 5] = bad
        return q

    with pytest.raises(InvalidValueError, match="power"):
        conduct(grid, t, power)
    with pytest.raises(InvalidValueError, match="power"):
        conduct(grid, t, lambda k, tk: np.zeros((8, 7)))


@pytest.mark.filterwarnings("ignore:overflow encountered")
def test_a_finite_power_whose_sum_overflows_is_accepted_as_before():
    # the sum test only sends a non-finite sum to the exact test: finite entries still pass
    grid = Grid.uniform(3e-3, 4, 0.0, 1e-3, 4)
    t = np.array([0.0, 0.05])
    q = np.full((4, 4), 1.7e308)
    res = conduct(grid, t, lambda k, tk: q)
    assert res.heat_in == np.inf


def test_heat_of_run_hands_conduct_one_heated_layer_a_step(robot_2r1t, monkeypatch):
    # heat_of_run's one power array: the layer of the previous step cleared before the next is set
    seen = []

    def recording(grid, t, power, props=None, ends="body", probes=None):
        def copy(k, tk):
            q = power(k, tk)
            seen.append(q.copy())
            return q

        return reference_conduct(grid, t, copy, props, ends, probes)

    entry, target = default_hole(robot_2r1t.design)
    kw = {"rate_hz": 500.0, "standoff": 0.2e-3, "max_overtravel": 0.5e-3}
    kw["heat"] = HeatOptions(cool_time=1.0, radius=4e-3)
    fast = simulate(robot_2r1t, entry, target, **kw)
    monkeypatch.setattr(heat_module, "conduct", recording)
    ref = simulate(robot_2r1t, entry, target, **kw)
    _same(fast.heat.thermal, ref.heat.thermal)
    rows = [np.flatnonzero(q.any(axis=1)) for q in seen]
    assert all(r.size <= 1 for r in rows)
    heated = [int(r[0]) for r in rows if r.size]
    assert len(heated) > 20 and len(set(heated)) > 3  # the tip moved through several layers
    dt = float(np.diff(ref.heat.thermal.t)[0])
    assert sum(dt * float(q.sum()) for q in seen) == pytest.approx(ref.heat.heat_in, rel=1e-12)
