"""Error budget: first order through the identification Jacobian, against a Monte Carlo on the
exact as-built kinematics (itself checked against the Pinocchio closure in test_as_built_legs)."""

import math

import numpy as np
import pytest

from puu_pin.accuracy.budget import SOURCES, amplitudes, error_budget
from puu_pin.accuracy.sensitivity import reading_jacobian, tip_jacobian
from puu_pin.design import Deviations
from puu_pin.exceptions import AccuracyError
from puu_pin.kinematics import as_built_tip

POSE = np.array([0.004, -0.003, 0.006])


def _samples(rng, n, a):
    return rng.uniform(-1.0, 1.0, (n, a.size)) * a


def test_first_order_matches_monte_carlo_on_the_exact_model(robot):
    design = robot.design
    a = amplitudes(10e-6, 0.1e-3, 1e-3)
    budget = error_budget(robot, POSE)
    J = tip_jacobian(design, Deviations(), POSE[None])[0]
    J = np.concatenate([J, reading_jacobian(J[None])[0]], axis=1)
    (tip0,), (rot0,) = robot.drill_tip(POSE[None])
    nominal = np.concatenate([tip0, rot0[:, 2]])
    rng = np.random.default_rng(21)
    e = _samples(rng, 600, a)
    moved = np.empty((len(e), 6))
    for k, ek in enumerate(e):
        tip, axis = as_built_tip(design, Deviations.from_vector(ek[:30]), (POSE + ek[30:])[None])
        moved[k] = np.concatenate([tip[0], axis[0]]) - nominal
    linear = e @ J.T
    # sample by sample the first order holds up to the second-order remainder (up to 3 % of the
    # largest error for 3T, whose orientation only constraint couples hold) ...
    remainder = np.abs(moved - linear).max()
    assert remainder < 0.05 * np.abs(linear).max()
    # ... which is second order: half the errors leave a quarter of it
    half = np.empty((100, 6))
    for k, ek in enumerate(e[:100] / 2):
        tip, axis = as_built_tip(design, Deviations.from_vector(ek[:30]), (POSE + ek[30:])[None])
        half[k] = np.concatenate([tip[0], axis[0]]) - nominal
    ratio = np.abs(moved[:100] - linear[:100]).max() / np.abs(half - linear[:100] / 2).max()
    assert 3.0 < ratio < 5.0
    # the Monte Carlo spread is the budget's: RMS position and axis error, and the covariance
    mc_pos = math.sqrt((moved[:, :3] ** 2).sum(axis=1).mean())
    mc_axis = math.sqrt((moved[:, 3:] ** 2).sum(axis=1).mean())
    assert mc_pos == pytest.approx(budget.position_rms[0], rel=0.08)
    assert mc_axis == pytest.approx(budget.axis_rms[0], rel=0.08)
    cov = np.cov(moved[:, :3].T)
    scale = np.trace(budget.covariance[0, :3, :3])
    assert np.abs(cov - budget.covariance[0, :3, :3]).max() < 0.1 * scale


def test_reading_jacobian_is_the_actuator_sensitivity(robot_2r1t):
    # independent route: difference the nominal drill tip in the readings
    design = robot_2r1t.design
    Jd = reading_jacobian(tip_jacobian(design, Deviations(), POSE[None]))[0]
    h = 1e-6
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        (p1,), (r1,) = robot_2r1t.drill_tip((POSE + e)[None])
        (p0,), (r0,) = robot_2r1t.drill_tip((POSE - e)[None])
        np.testing.assert_allclose(Jd[:3, j], (p1 - p0) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(Jd[3:, j], (r1[:, 2] - r0[:, 2]) / (2 * h), atol=1e-6)


def test_budget_terms_and_load(robot_2r1t):
    d = np.zeros((2, 3))
    b = error_budget(robot_2r1t, d, wrench=np.array([0, 0, 30.0, 0, 0, 0]))
    assert b.position.shape == (2, len(SOURCES))
    np.testing.assert_allclose(b.position_rms, np.sqrt((b.position**2).sum(1)))
    assert np.all(b.position_worst >= b.position_rms)
    np.testing.assert_allclose(b.deflection[:, 2], 1e-6, rtol=1e-9)  # 30 N on three 1e7 N/m actuators
    kinds = b.by_kind()
    np.testing.assert_allclose(np.sqrt(sum(v**2 for v in kinds.values())), b.position_rms, rtol=1e-12)
    name, value = b.largest()
    assert name in SOURCES and value == b.position.max()
    # an actuator term is its error times the tip's sensitivity: 10 um / sqrt 3 at vertical rails
    zero = error_budget(robot_2r1t, d, actuator_error=0.0)
    assert np.all(zero.position[:, -3:] == 0)


@pytest.mark.parametrize(
    "bad", [{"actuator_error": -1.0}, {"tolerance": float("nan")}, {"tilt_tolerance": "x"}]
)
def test_bad_amplitudes_are_typed_errors(robot_2r1t, bad):
    with pytest.raises(AccuracyError):
        error_budget(robot_2r1t, np.zeros(3), **bad)


def test_error_map_over_tilts_skips_unreachable_and_matches_the_budget(robot_2r1t):
    from puu_pin.accuracy import tilt_grid, tip_error_map

    _, _, d = tilt_grid(robot_2r1t, 5, span=0.6)
    m = tip_error_map(robot_2r1t, d)
    assert not m.reachable.all() and m.reachable.any()
    assert np.all(np.isnan(m.position_rms[~m.reachable]))
    k = int(np.flatnonzero(m.reachable)[0])
    single = error_budget(robot_2r1t, d[k], wrench=None)
    assert m.position_rms[k] == pytest.approx(single.position_rms[0], rel=1e-12)
    # the deflection is the default thrust (the process model's) along -k through the elastic
    # compliance; where that leaves the small-deflection model the map has NaN, the direct call raises
    from puu_pin.accuracy import thrust_wrench
    from puu_pin.exceptions import DeflectionRangeError
    from puu_pin.process import forces

    thrust = float(forces(3e-3, 1000.0, 2 * robot_2r1t.design.bit_radius, "human_cortical")[0])
    w = thrust_wrench(robot_2r1t, d[m.reachable])
    np.testing.assert_allclose(np.linalg.norm(w[:, :3], axis=1), thrust, rtol=1e-12)
    inside = m.reachable & np.isfinite(m.deflection)
    assert inside.any() and (m.reachable & ~inside).any()
    for k in (int(np.flatnonzero(inside)[0]), int(np.flatnonzero(inside)[-1])):
        dx = robot_2r1t.tip_deflection(d[k], thrust_wrench(robot_2r1t, d[k])[0], legs="elastic")
        assert m.deflection[k] == pytest.approx(np.linalg.norm(dx[:3]), rel=1e-12)
    k = int(np.flatnonzero(m.reachable & ~inside)[0])
    with pytest.raises(DeflectionRangeError):
        robot_2r1t.tip_deflection(d[k], thrust_wrench(robot_2r1t, d[k])[0], legs="elastic")
    for bad in (float("inf"), -1.0, 1e30):
        with pytest.raises(AccuracyError, match="thrust"):
            thrust_wrench(robot_2r1t, d[k], bad)
