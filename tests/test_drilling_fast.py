"""The drilling run's fast routes against the routes they replaced (tests/drilling_reference.py).

The control loop repeats the reference's floating-point operations in the same order (bit for bit
on the development machine); the heat solve's banded Cholesky factor is another exact solver than
SuperLU, and the dose rate's exp2 another rounding of the same power, so their numbers differ by
round-off: all are held to 1e-12 of each array's largest value.
"""

import importlib

import numpy as np
import pytest
from drilling_reference import reference_dose_rate, reference_loop, reference_solver

from puu_pin.drilling import HeatOptions, default_hole, simulate
from puu_pin.drilling.line import BoneLine
from puu_pin.process import BoneThermal, Grid, conduct, dose_rate, thermal
from puu_pin.process.thermal import _operator, _solver

RUN_ARRAYS = (
    "depth",
    "thrust",
    "torque",
    "thrust_measured",
    "tip",
    "tip_rigid",
    "actuator_forces",
    "d",
    "feed_command",
    "depth_command",
)
TOL = 1e-12
# the module, not the function puu_pin.drilling re-exports under its name
drilling_simulate = importlib.import_module("puu_pin.drilling.simulate")


def _close(a, b, tol=TOL):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(float(np.max(np.abs(a))), 1e-300)
    return a.shape == b.shape and float(np.max(np.abs(a - b))) <= tol * scale


def _layered_line(entry):
    """Cortex (HU), marrow, a cortex of two CT numbers, air: partial engagements at every edge."""
    edges = np.array([-0.01, 0.0, 0.8e-3, 1.6e-3, 2.1e-3, 2.9e-3, 0.013])
    bone = (None, 1500.0, None, 1300.0, 1700.0, None)
    return BoneLine(np.asarray(entry, float), np.array([0.0, 0.0, -1.0]), 2.9e-3, edges, bone)


@pytest.mark.parametrize("case", ["plate", "layers"])
def test_fast_loop_equals_the_reference_loop(robot_2r1t, monkeypatch, case):
    entry, target = default_hole(robot_2r1t.design)
    kw = {"rate_hz": 500.0, "standoff": 0.2e-3, "max_overtravel": 0.5e-3, "heat": False}
    if case == "layers":
        line = _layered_line(entry)
        target = entry - [0.0, 0.0, line.length]
        kw |= {"bone": line, "detector": "cusum", "feed": 3e-3, "seed": 3}
    fast = simulate(robot_2r1t, entry, target, **kw)
    monkeypatch.setattr(drilling_simulate, "run_loop", reference_loop)
    ref = simulate(robot_2r1t, entry, target, **kw)
    for name in RUN_ARRAYS:
        assert _close(getattr(fast, name), getattr(ref, name)), name
    assert fast.detected_time == ref.detected_time and fast.stop_time == ref.stop_time
    assert fast.breakthrough_time == ref.breakthrough_time
    assert fast.overdrill == pytest.approx(ref.overdrill, rel=TOL, abs=1e-15)
    assert fast.thrust.max() > 50  # it drilled
    if case == "layers":  # the tip crossed every edge, the marrow between the cortices cut nothing
        depth, thrust = fast.depth, fast.thrust
        assert np.all(thrust[(depth > 0.8e-3 + 1e-3) & (depth < 1.6e-3)] == 0.0)
        assert fast.detected_time is not None


def _grid_matrix(nz, nr):
    props = BoneThermal()
    grid = Grid.uniform(6e-3, nr, -1e-3, -1e-3 + nz * 0.3e-3, nz)
    from scipy.sparse import diags

    cap = (props.density * props.specific_heat * grid.volume).ravel()
    L, _ = _operator(grid, props, "body")
    return (diags(cap / 0.02) + L).tocsc()


@pytest.mark.parametrize("shape", [(30, 12), (7, 40), (1, 25), (12, 2), (20, 20)])
def test_banded_solve_equals_a_dense_solve(shape, monkeypatch):
    matrix = _grid_matrix(*shape)
    rhs = np.random.default_rng(1).uniform(0.0, 5.0, matrix.shape[0])
    exact = np.linalg.solve(matrix.toarray(), rhs)
    assert _close(_solver(matrix, shape)(rhs), exact)
    monkeypatch.setattr(thermal, "BAND_MAX", 0)  # the SuperLU route of wide grids
    assert _close(_solver(matrix, shape)(rhs), exact)


def test_heat_of_a_run_equals_the_superlu_and_pow_route(robot_2r1t, monkeypatch):
    entry, target = default_hole(robot_2r1t.design)
    kw = {"rate_hz": 500.0, "standoff": 0.2e-3, "max_overtravel": 0.5e-3}
    kw["heat"] = HeatOptions(cool_time=3.0, radius=5e-3)
    fast = simulate(robot_2r1t, entry, target, **kw)
    monkeypatch.setattr(thermal, "_solver", reference_solver)
    monkeypatch.setattr(thermal, "dose_rate", reference_dose_rate)
    ref = simulate(robot_2r1t, entry, target, **kw)
    a, b = fast.heat, ref.heat
    for name in ("temperature_max_c", "cem43_wall", "heat_in", "heat_stored", "heat_lost"):
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=TOL), name
    assert a.necrosis_radius == b.necrosis_radius
    for name in ("temperature_c", "peak_c", "cem43"):
        assert _close(getattr(a.thermal, name), getattr(b.thermal, name)), name
    assert a.thermal.balance_error < 1e-10


def test_a_line_source_on_one_layer_takes_the_ring_ordering(monkeypatch):
    # nz = 1: the cells are numbered ring by ring (a tridiagonal band); checked against SuperLU
    grid = Grid.uniform(radius=4e-3, nr=160, z0=0.0, z1=1e-3, nz=1)
    t = np.linspace(0.0, 2.0, 101)
    q = np.zeros((1, 160))
    q[0, 0] = 0.02

    def run():
        return conduct(grid, t, lambda k, tk: q, ends="insulated", probes=np.array([[0, 10], [0, 40]]))

    fast = run()
    monkeypatch.setattr(thermal, "_solver", reference_solver)
    ref = run()
    assert _close(fast.probe_c, ref.probe_c) and _close(fast.temperature_c, ref.temperature_c)
    assert fast.balance_error < 1e-10


def test_dose_rate_equals_pow_to_an_ulp():
    temp = np.concatenate([np.linspace(-40.0, 160.0, 20001), [43.0, 100.0, 37.0]])
    assert np.allclose(dose_rate(temp), reference_dose_rate(temp), rtol=4e-16, atol=0)
    assert dose_rate(43.0) == 1.0 and dose_rate(47.0) == 16.0 and dose_rate(41.0) == 0.0625
    assert np.isnan(dose_rate(np.nan))
