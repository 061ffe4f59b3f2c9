import math

import numpy as np
import pytest

from puu_pin import dynamics as dy
from puu_pin.dynamics.trajectory import minimum_jerk
from puu_pin.paper import dynamics as pd


def test_symbols_are_the_leg_of_the_model(robot_2r1t):
    s = pd.symbols(robot_2r1t.mechanism)
    design = robot_2r1t.design
    mass = design.link_density * math.pi * design.leg_radius**2 * design.leg_length
    assert s.m == pytest.approx(mass, rel=1e-12)
    assert s.L == design.leg_length
    assert s.l == pytest.approx(mass * (3 * design.leg_radius**2 + design.leg_length**2) / 12, rel=1e-12)


def test_formula_as_printed_on_a_hand_sample():
    s = pd.PaperSymbols(m=0.5, L=0.1, l=0.002)
    value = pd.tau(s, theta=0.3, theta_dot=2.0, theta_ddot=-4.0)
    assert value == pytest.approx((0.5 * 0.1 / 2 + 0.002) * -4.0 - 0.5 * 9.81 * 0.1 / 2 * math.cos(0.3) * 2.0)


def test_leg_angles_are_exact(robot_2r1t):
    # 2R1T legs stay in their planes: theta_i = theta0 + the proximal a joint angle exactly.
    z0 = robot_2r1t.design.home_height
    traj = minimum_jerk([0, 0, z0], [0.3, -0.2, z0 - 0.01], 0.5, rate=20)
    res = dy.inverse_dynamics_pose(robot_2r1t.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot)
    theta, rate, acc = pd.leg_angles(robot_2r1t.mechanism, res.q, res.q_dot, res.q_ddot)
    prox = robot_2r1t.mechanism.leg_q[:, 1]
    assert np.max(np.abs(theta - (robot_2r1t.design.theta0 + res.q[:, prox]))) < 1e-12
    assert np.max(np.abs(rate - res.q_dot[:, prox])) < 1e-11
    assert np.max(np.abs(acc - res.q_ddot[:, prox])) < 1e-9


def test_paper_model_misses_the_static_load(robot_2r1t):
    # At rest eqs 11-13 as printed give zero, while the actuators must carry the weight.
    z0 = robot_2r1t.design.home_height
    still = minimum_jerk([0.1, 0.0, z0], [0.1, 0.0, z0], 1.0, rate=4)
    report = pd.compare(robot_2r1t.mechanism, still)
    assert np.max(np.abs(report.tau_paper)) < 1e-15
    assert np.max(np.abs(report.error + report.force_exact)) < 1e-15
    assert np.min(np.abs(report.force_exact)) > 0.5
    assert report.summary()["relative_error"] == pytest.approx(1.0, abs=1e-12)


def test_error_along_the_drilling_feed_is_reported(robot_2r1t):
    report = pd.compare(robot_2r1t.mechanism)
    summary = report.summary()
    assert summary["samples"] == 2001
    # The exact force is the weight share (about 2 N per leg); the printed model gives
    # millinewtons: the error is essentially the whole force.
    assert 1.0 < summary["max_abs_force_exact_N"] < 5.0
    assert summary["max_abs_tau_paper"] < 1e-2
    assert 0.99 < summary["relative_error"] < 1.01
