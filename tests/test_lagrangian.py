import math

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest
import sympy as sp

from puu_pin import dynamics as dy
from puu_pin.description import LEG_JOINTS
from puu_pin.dynamics import lagrangian as lg
from puu_pin.dynamics.trajectory import minimum_jerk


@pytest.fixture(scope="module")
def lagrangian_models():
    return {}


def _model(robot, cache):
    key = robot.design.mobility
    if key not in cache:
        cache[key] = lg.LagrangianModel(robot.mechanism)
    return cache[key]


def test_casadi_derivatives_are_exact():
    # The model differentiates its closed forms with CasADi (gradient, jacobian of the gradient,
    # jtimes); checked against sympy on the primitives it uses (+, *, /, sqrt, sin, cos).
    x, y, z = sp.symbols("x y z")
    expr = sp.sin(x) * sp.sqrt(y + 2) / (1 + z**2) - sp.cos(x * y) * z
    rng = np.random.default_rng(0)
    pts = rng.uniform(-1, 1, (4, 3))
    c, v = ca.SX.sym("c", 3), ca.SX.sym("v", 3)
    e = ca.sin(c[0]) * ca.sqrt(c[1] + 2.0) / (1.0 + c[2] * c[2]) - ca.cos(c[0] * c[1]) * c[2]
    gradient = ca.gradient(e, c)
    f = ca.Function("f", [c, v], [e, gradient, ca.jacobian(gradient, c), ca.jtimes(gradient, c, v)])
    variables = (x, y, z)
    for n, p in enumerate(pts):
        value, g, h, hv = (np.asarray(out) for out in f(p, pts[(n + 1) % 4]))
        at = dict(zip(variables, p, strict=True))
        assert value.item() == pytest.approx(float(expr.subs(at)), rel=1e-14)
        assert np.allclose(hv[:, 0], h @ pts[(n + 1) % 4], rtol=1e-13, atol=1e-14)
        for i, vi in enumerate(variables):
            assert g[i, 0] == pytest.approx(float(sp.diff(expr, vi).subs(at)), rel=1e-13, abs=1e-14)
            for j, vj in enumerate(variables):
                assert h[i, j] == pytest.approx(float(sp.diff(expr, vi, vj).subs(at)), rel=1e-12, abs=1e-13)


def _random_coordinates(robot, n, rng):
    z0 = robot.design.home_height
    if robot.design.mobility == "2R1T":
        return np.stack(
            [rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n), z0 + rng.uniform(-0.01, 0.01, n)], -1
        )
    return np.stack(
        [rng.uniform(-0.01, 0.01, n), rng.uniform(-0.01, 0.01, n), z0 + rng.uniform(-0.01, 0.01, n)], -1
    )


def test_body_frames_are_the_pinocchio_joint_frames(robot):
    # The hand-built frames of every body equal Pinocchio's joint placements at the same pose:
    # the two routes describe the same bodies (this is the only link between them besides the
    # inertias).
    rng = np.random.default_rng(1)
    c = _random_coordinates(robot, 3, rng)
    q = dy.configurations_of_coordinates(robot.mechanism, c)
    model, data = robot.model, robot.model.createData()
    c_sym = ca.SX.sym("c", 3)
    R, p = lg._platform(robot.design, c_sym)
    for leg, phi in enumerate(2 * math.pi * np.arange(3) / 3):
        frames, _ = lg._leg(robot.design, R, p, float(phi))
        evaluate = ca.Function("frames", [c_sym], [x for frame in frames for x in frame])
        for k in range(3):
            pin.forwardKinematics(model, data, q[k])
            values = [np.asarray(x) for x in evaluate(c[k])]
            for i, name in enumerate(LEG_JOINTS[leg]):
                rv, ov = values[2 * i], values[2 * i + 1][:, 0]
                placement = data.oMi[model.getJointId(name)]
                assert np.max(np.abs(placement.rotation - rv)) < 1e-12, name
                assert np.max(np.abs(placement.translation - ov)) < 1e-12, name


def test_energies_match_pinocchio(robot, lagrangian_models):
    lag = _model(robot, lagrangian_models)
    rng = np.random.default_rng(2)
    c = _random_coordinates(robot, 8, rng)
    cd = rng.normal(0, 0.2, (8, 3))
    kinetic, potential = lag.energies(c, cd)
    res = dy.inverse_dynamics_pose(robot.mechanism, c, cd, np.zeros((8, 3)))
    k_pin, v_pin = dy.energies(robot.mechanism, res.q, res.q_dot)
    assert np.max(np.abs(kinetic - k_pin)) < 1e-12 * np.max(k_pin)
    assert np.max(np.abs(potential - v_pin)) < 1e-13
    M = lag.mass_matrix(c)
    assert np.allclose(M, np.transpose(M, (0, 2, 1)), rtol=0, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_actuator_jacobian_matches_the_kinematics(robot, lagrangian_models):
    lag = _model(robot, lagrangian_models)
    c = _random_coordinates(robot, 5, np.random.default_rng(3))
    assert np.max(np.abs(lag.actuator_jacobian(c) - robot.jacobians(c).J)) < 1e-12


def test_lagrangian_forces_match_rnea_along_random_trajectories(robot, lagrangian_models):
    lag = _model(robot, lagrangian_models)
    rng = np.random.default_rng(4)
    worst = 0.0
    for _ in range(3):
        start, goal = _random_coordinates(robot, 2, rng)
        traj = minimum_jerk(start, goal, rng.uniform(0.3, 1.0), names=robot.coordinates, rate=40)
        wrench = rng.normal(0, 10.0, 6)
        f_lag = lag.actuator_forces(traj.coords, traj.coords_dot, traj.coords_ddot, wrench)
        f_pin = dy.inverse_dynamics_pose(
            robot.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, wrench
        ).force
        worst = max(worst, np.max(np.abs(f_lag - f_pin)) / np.max(np.abs(f_pin)))
    assert worst < 1e-8


def test_dynamic_terms_not_only_gravity(robot_2r1t, lagrangian_models):
    # Fast motion, no gravity loading difference: the velocity and acceleration terms agree too.
    lag = _model(robot_2r1t, lagrangian_models)
    rng = np.random.default_rng(5)
    c = _random_coordinates(robot_2r1t, 6, rng)
    cd, cdd = rng.normal(0, 2.0, (6, 3)), rng.normal(0, 40.0, (6, 3))
    f_static = lag.actuator_forces(c, 0 * cd, 0 * cdd)
    f_lag = lag.actuator_forces(c, cd, cdd) - f_static
    f_pin = dy.inverse_dynamics_pose(robot_2r1t.mechanism, c, cd, cdd).force - f_static
    assert np.max(np.abs(f_lag)) > 1.0  # the dynamic part is not small
    assert np.max(np.abs(f_lag - f_pin)) < 1e-9 * np.max(np.abs(f_pin))
