"""The drilling run's fast routes against the routes they replaced (tests/drilling_reference.py).

The control loop repeats the reference's floating-point operations in the same order but for
the closure acceleration's route (see :func:`_equal_runs` for the tolerances that gives). The
heat solve's banded Cholesky factor is another exact solver than SuperLU, and the dose rate's
exp2 another rounding of the same power, so their numbers differ by round-off: they are held
to 1e-12 of each array's largest value."""

import importlib

import numpy as np
import pytest
from drilling_reference import RUN_ARRAYS, reference_dose_rate, reference_loop, reference_solver

from puu_pin.drilling import HeatOptions, default_hole, simulate
from puu_pin.drilling.line import BoneLine
from puu_pin.process import BoneThermal, Grid, conduct, dose_rate, thermal
from puu_pin.process.thermal import _operator, _solver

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


POSITIONS = ("depth", "tip", "tip_rigid", "d", "depth_command")
FEED_FORCES = 1e-11  # of each force's largest value, until the feed slows (see _equal_runs)
FEED_POSITIONS = 1e-12  # [m], the same
REST_FORCES = 1e-4  # of each force's largest value, once the feed has stopped (see below)
REST_POSITIONS = 1e-9  # [m], the same


def _equal_runs(fast, ref):
    """Fast and reference runs equal to round-off until the feed slows; within the rest bounds after.

    The closure acceleration's fast route rounds differently from the checked route (1e-17 of
    q_ddot), so the runs agree to round-off, not bit for bit. Until the commanded feed slows
    the positions stay within 1e-12 m (measured: 1e-15 m) and the forces (thrust, torque, the
    sensor's, the actuators') within 1e-11 of their largest values (measured: up to 1.2e-12,
    the round-off of the tip's speed accumulated over the run, times the feed exponent). As
    the drill stops, and after, when
    the tip creeps at 1e-11 m/s under the servo, the process law (v / feed) ** b (b < 1) has an
    unbounded slope at v = 0: a round-off in the tip's speed grows there to up to 1e-5 of the
    peak thrust (and C times that, 1e-10 m, in the compliant tip's depth), while the rigid
    robot (tip_rigid, d) stays within 1e-15 m. So from the stop on: forces within REST_FORCES
    of their largest value, positions within REST_POSITIONS.
    """
    cmd = ref.feed_command
    full = int(np.argmax(cmd))  # the first step at the full feed
    slowing = np.flatnonzero(cmd[full:] < cmd[full])
    end = full + int(slowing[0]) if slowing.size else cmd.size  # the first step of the stop
    for name in RUN_ARRAYS:
        a, b = getattr(fast, name), getattr(ref, name)
        if name in POSITIONS:
            assert float(np.max(np.abs(a[:end] - b[:end]))) <= FEED_POSITIONS, name
        else:
            assert _close(a[:end], b[:end], FEED_FORCES), name
        scale = float(np.max(np.abs(b)))
        bound = REST_POSITIONS if name in POSITIONS else REST_FORCES * scale
        assert a.shape == b.shape and float(np.max(np.abs(a[end:] - b[end:]), initial=0.0)) <= bound, name


@pytest.mark.parametrize("case", ["plate", "layers", "rest"])
def test_fast_loop_equals_the_reference_loop(robot_2r1t, monkeypatch, case):
    entry, target = default_hole(robot_2r1t.design)
    kw = {"rate_hz": 500.0, "standoff": 0.2e-3, "max_overtravel": 0.5e-3, "heat": False}
    if case == "layers":
        line = _layered_line(entry)
        target = entry - [0.0, 0.0, line.length]
        kw |= {"bone": line, "detector": "cusum", "feed": 3e-3, "seed": 3}
    if case == "rest":  # a second at rest after the stop, the tip still in the bone
        kw = {"rate_hz": 1000.0, "heat": False, "detector": "cusum", "feed": 3e-3, "seed": 4}
    fast = simulate(robot_2r1t, entry, target, **kw)
    monkeypatch.setattr(drilling_simulate, "run_loop", reference_loop)
    ref = simulate(robot_2r1t, entry, target, **kw)
    _equal_runs(fast, ref)
    assert fast.detected_time == ref.detected_time and fast.stop_time == ref.stop_time
    assert fast.breakthrough_time == ref.breakthrough_time
    assert fast.overdrill == pytest.approx(ref.overdrill, rel=1e-6, abs=REST_POSITIONS)
    assert fast.thrust.max() > 50  # it drilled
    if case == "layers":  # the tip crossed every edge, the marrow between the cortices cut nothing
        depth, thrust = fast.depth, fast.thrust
        assert np.all(thrust[(depth > 0.8e-3 + 1e-3) & (depth < 1.6e-3)] == 0.0)
        assert fast.detected_time is not None
    if case == "rest":
        assert fast.t.size - np.flatnonzero(fast.feed_command > 0)[-1] > 1000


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
