import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import brentq

import puu_pin
from puu_pin import KinematicsError, SingularPoseError, UnreachablePoseError
from puu_pin import dynamics as dy
from puu_pin.dynamics.trajectory import minimum_jerk
from puu_pin.exceptions import InvalidValueError
from puu_pin.kinematics import manifold as cfg


def _random_states(robot, n, seed):
    """Random reachable actuator states (d, d_dot, d_ddot) and tool wrenches, seeded."""
    rng = np.random.default_rng(seed)
    stroke = robot.design.stroke
    d = rng.uniform(-0.15, 0.15, (n, 3)) * stroke
    return d, rng.normal(0, 0.05, (n, 3)), rng.normal(0, 1.0, (n, 3)), rng.normal(0, 10.0, (n, 6))


def _tool_jacobian(robot, data, q):
    pin.computeJointJacobians(robot.model, data, q)
    return pin.getFrameJacobian(
        robot.model, data, robot.model.getFrameId("drill_tip"), pin.LOCAL_WORLD_ALIGNED
    )


def test_inverse_then_forward_gives_back_the_accelerations(robot):
    d, dd, ddd, w = _random_states(robot, 12, seed=1)
    res = dy.inverse_dynamics(robot.mechanism, d, dd, ddd, tool_wrench=w)
    model = robot.model
    data = model.createData()
    cds = pin.StdVec_RigidConstraintData()
    for cm in robot.constraint_models:
        cds.append(cm.createData())
    pin.initConstraintDynamics(model, data, robot.constraint_models, cds)
    settings = pin.ProximalSettings(1e-14, 0.0, 1)  # mu = 0: exact KKT solve
    for k in range(len(d)):
        tau = np.zeros(model.nv)
        tau[robot.actuated_v] = res.force[k]
        tau += _tool_jacobian(robot, data, res.q[k]).T @ w[k]
        a = pin.constraintDynamics(
            model, data, res.q[k], res.q_dot[k], tau, robot.constraint_models, cds, settings
        )
        scale = max(1.0, np.max(np.abs(res.q_ddot[k])))
        assert np.max(np.abs(a - res.q_ddot[k])) < 1e-9 * scale
        # The multipliers agree with Pinocchio's too.
        assert np.allclose(data.lambda_c, res.closure_wrench[k].ravel(), rtol=1e-7, atol=1e-7)


def test_states_match_the_kinematics_layer(robot_2r1t):
    d, dd, ddd, _ = _random_states(robot_2r1t, 4, seed=2)
    res = dy.inverse_dynamics(robot_2r1t.mechanism, d, dd, ddd)
    for k in range(4):
        q, qd, qdd = robot_2r1t.configuration_acceleration(d[k], dd[k], ddd[k])
        assert np.max(np.abs(q - res.q[k])) < 1e-12
        assert np.max(np.abs(qd - res.q_dot[k])) < 1e-11
        assert np.max(np.abs(qdd - res.q_ddot[k])) < 1e-9


def test_pose_path_equals_actuator_path(robot):
    rng = np.random.default_rng(3)
    z0 = robot.design.home_height
    if robot.design.mobility == "2R1T":
        c = np.stack(
            [rng.uniform(-0.2, 0.2, 6), rng.uniform(-0.2, 0.2, 6), z0 + rng.uniform(-0.01, 0.01, 6)], -1
        )
    else:
        c = np.stack(
            [rng.uniform(-0.01, 0.01, 6), rng.uniform(-0.01, 0.01, 6), z0 + rng.uniform(-0.01, 0.01, 6)], -1
        )
    cd, cdd, w = rng.normal(0, 0.1, (6, 3)), rng.normal(0, 1.0, (6, 3)), rng.normal(0, 5.0, (6, 6))
    by_pose = dy.inverse_dynamics_pose(robot.mechanism, c, cd, cdd, tool_wrench=w)
    by_d = dy.inverse_dynamics(
        robot.mechanism, by_pose.d, by_pose.d_dot, by_pose.d_ddot, tool_wrench=w, seed=c
    )
    scale = np.max(np.abs(by_d.force))
    assert np.max(np.abs(by_pose.force - by_d.force)) < 1e-9 * scale
    assert np.max(np.abs(by_pose.q_ddot - by_d.q_ddot)) < 1e-9 * max(1.0, np.max(np.abs(by_d.q_ddot)))


def test_power_balance_along_a_trajectory(robot):
    # f . d_dot + tool power = d(K + V)/dt, energies from Pinocchio, derivative by central
    # differences of the exact trajectory (error O(h^2) ~ 1e-10 relative here).
    z0 = robot.design.home_height
    if robot.design.mobility == "2R1T":
        start, goal = [0.0, 0.0, z0], [0.25, -0.2, z0 - 0.02]
    else:
        start, goal = [0.0, 0.0, z0], [0.01, -0.008, z0 - 0.02]
    times = np.array([0.13, 0.37, 0.5, 0.71])
    h = 1e-5
    t = np.stack([times - h, times, times + h], axis=-1).ravel()  # increasing
    traj = minimum_jerk(start, goal, 1.0, names=robot.coordinates, t=t)
    wrench = np.array([1.5, -2.0, 20.0, 0.01, -0.02, 0.05])
    res = dy.inverse_dynamics_pose(robot.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, wrench)
    kinetic, potential = dy.energies(robot.mechanism, res.q, res.q_dot)
    energy = (kinetic + potential).reshape(-1, 3)
    rate = (energy[:, 2] - energy[:, 0]) / (2 * h)
    power = (res.actuator_power + res.tool_power).reshape(-1, 3)[:, 1]
    scale = np.max(np.abs(res.force * res.d_dot)) + np.max(np.abs(res.tool_power))
    assert np.max(np.abs(power - rate)) < 1e-6 * scale


def test_statics_is_the_gradient_of_the_potential(robot):
    rng = np.random.default_rng(4)
    d = rng.uniform(-0.2, 0.2, 3) * robot.design.stroke
    f = robot.inverse_dynamics(d, np.zeros(3), np.zeros(3))
    h = 1e-6
    grad = np.empty(3)
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        v_plus = pin.computePotentialEnergy(robot.model, robot.data, robot.configuration(d + e))
        v_minus = pin.computePotentialEnergy(robot.model, robot.data, robot.configuration(d - e))
        grad[i] = (v_plus - v_minus) / (2 * h)
    assert np.max(np.abs(f - grad)) < 1e-6 * np.max(np.abs(f))
    # Gravity alone: the actuators carry the whole weight.
    weight = sum(robot.model.inertias[j].mass for j in range(1, robot.model.njoints)) * 9.81
    assert abs(f.sum() - weight) > 0  # legs lean, so the sum differs from the weight, but not by much
    assert f.sum() == pytest.approx(weight, rel=0.5)


def test_joint_reactions_project_to_the_actuation(robot_2r1t):
    robot = robot_2r1t
    d, dd, ddd, w = _random_states(robot, 3, seed=5)
    res = robot.inverse_dynamics(d, dd, ddd, tool_wrench=w, reactions=True)
    model = robot.model
    data = model.createData()
    for k in range(3):
        pin.computeJointJacobians(model, data, res.q[k])
        for j in range(1, model.njoints):
            iv = model.joints[j].idx_v
            axis = pin.getJointJacobian(model, data, j, pin.LOCAL)[:, iv]
            along = axis @ res.joint_reactions[k, iv]
            expected = res.force[k, list(robot.actuated_v).index(iv)] if iv in robot.actuated_v else 0.0
            assert abs(along - expected) < 1e-9 * max(1.0, np.max(np.abs(res.force[k])))
    # By name: the slider of leg 1 transmits f_1 along its rail (z of its frame).
    assert np.allclose(res.reaction("actuator_1")[:, 2], res.force[:, 0], rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="no joint"):
        res.reaction("elbow")
    with pytest.raises(ValueError, match="reactions=True"):
        robot.inverse_dynamics(d, dd, ddd, details=True).reaction("actuator_1")


def test_fast_single_sample_matches_batch(robot_2r1t):
    d, dd, ddd, _ = _random_states(robot_2r1t, 3, seed=6)
    res = dy.inverse_dynamics(robot_2r1t.mechanism, d, dd, ddd)
    ws = dy.solver_cache(robot_2r1t.mechanism)
    for k in range(3):
        f = dy.inverse_dynamics_sample(ws, res.q[k], res.q_dot[k], res.q_ddot[k])
        assert np.max(np.abs(f - res.force[k])) < 1e-10 * np.max(np.abs(res.force[k]))
        state = dy.inverse_dynamics_state(robot_2r1t.mechanism, res.q[k], res.q_dot[k], res.q_ddot[k])
        assert np.max(np.abs(state.force[0] - res.force[k])) < 1e-10 * np.max(np.abs(res.force[k]))


@pytest.mark.parametrize("where", ["q", "q_dot", "q_ddot", "tool_wrench"])
@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_the_fast_single_sample_refuses_a_non_finite_state(robot_2r1t, where, bad):
    d, dd, ddd, _ = _random_states(robot_2r1t, 1, seed=7)
    res = dy.inverse_dynamics(robot_2r1t.mechanism, d, dd, ddd)
    state = {"q": res.q[0].copy(), "q_dot": res.q_dot[0].copy(), "q_ddot": res.q_ddot[0].copy()}
    state["tool_wrench"] = np.array([0.0, 0.0, 30.0, 0.0, 0.0, 0.03])
    state[where][1] = bad
    ws = dy.solver_cache(robot_2r1t.mechanism)
    with pytest.raises(InvalidValueError, match="non-finite"):
        dy.inverse_dynamics_sample(ws, state["q"], state["q_dot"], state["q_ddot"], state["tool_wrench"])


def test_scalar_and_batch_shapes(robot_2r1t):
    f = robot_2r1t.inverse_dynamics(np.zeros(3), np.zeros(3), np.zeros(3))
    assert f.shape == (3,)
    fb = robot_2r1t.inverse_dynamics(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)))
    assert fb.shape == (2, 3)
    assert np.allclose(fb[0], f, rtol=1e-12, atol=0)
    # Symmetric home pose: the two legs that mirror each other carry the same load.
    assert f[1] == pytest.approx(f[2], rel=1e-9)


def _type_two_alpha(robot):
    z = robot.design.home_height
    alphas = np.linspace(0.0, 1.4, 281)
    det_b = robot.singularity(np.stack([alphas, 0 * alphas, z + 0 * alphas], -1)).det_B
    k = np.flatnonzero(np.diff(np.sign(det_b)) != 0)[0]
    return brentq(lambda a: robot.singularity([a, 0.0, z]).det_B[0], alphas[k], alphas[k + 1], xtol=1e-15)


def test_type_two_singularity_raises_with_the_sample_index(robot_2r1t):
    robot = robot_2r1t
    a_star = _type_two_alpha(robot)
    z = robot.design.home_height
    coords = np.array([[0.0, 0.0, z], [0.3, 0.0, z], [0.5 * a_star, 0.0, z], [a_star, 0.0, z], [0.1, 0.0, z]])
    zeros = np.zeros_like(coords)
    with pytest.raises(SingularPoseError, match="sample 3") as info:
        dy.inverse_dynamics_pose(robot.mechanism, coords, zeros, zeros, check_limits=False)
    assert info.value.index == 3
    assert info.value.condition > dy.MAX_CONDITION
    # The fast single-sample path refuses it too.
    q_star = dy.configurations_of_coordinates(robot.mechanism, coords[3:4], check_limits=False)[0]
    with pytest.raises(SingularPoseError, match="Type II"):
        dy.inverse_dynamics_sample(dy.solver_cache(robot.mechanism), q_star, np.zeros(15), np.zeros(15))
    # Close to it the forces grow without bound (like 1 / distance).
    near = dy.inverse_dynamics_pose(
        robot.mechanism,
        [[a_star - 1e-3, 0.0, z], [a_star - 1e-4, 0.0, z]],
        zeros[:2],
        zeros[:2],
        check_limits=False,
    )
    growth = np.max(np.abs(near.force[1])) / np.max(np.abs(near.force[0]))
    assert 5.0 < growth < 20.0
    assert near.condition[1] > 5 * near.condition[0]


def test_bad_input_names_what_and_where(robot_2r1t):
    mech = robot_2r1t.mechanism
    d = np.zeros((4, 3))
    bad = d.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"d_dot must be finite.*sample 2"):
        dy.inverse_dynamics(mech, d, bad, d)
    with pytest.raises(ValueError, match="shape"):
        dy.inverse_dynamics(mech, np.zeros(4), np.zeros(4), np.zeros(4))
    with pytest.raises(ValueError, match="samples"):
        dy.inverse_dynamics(mech, d, np.zeros((3, 3)), d)
    with pytest.raises(ValueError, match="tool_wrench"):
        dy.inverse_dynamics(mech, d, d, d, tool_wrench=np.zeros(3))
    out = d.copy()
    out[3, 0] = 2 * robot_2r1t.design.stroke
    with pytest.raises(UnreachablePoseError) as info:
        dy.inverse_dynamics(mech, out, d, d)
    assert info.value.index == 3 and info.value.reason == "stroke exceeded"


def test_trajectory_leaving_the_workspace_reports_the_first_bad_sample(robot_2r1t):
    z0 = robot_2r1t.design.home_height
    traj = minimum_jerk([0, 0, z0], [0, 0, z0 - 0.09], 1.0, t=np.linspace(0, 1, 101))
    stroke_exceeded = np.flatnonzero(traj.coords[:, 2] - z0 < -robot_2r1t.design.stroke)[0]
    with pytest.raises(UnreachablePoseError, match=f"index {stroke_exceeded}") as info:
        robot_2r1t.inverse_dynamics_pose(traj)
    assert info.value.index == stroke_exceeded
    assert info.value.reason == "stroke exceeded"


def test_never_returns_forces_for_an_open_configuration(robot_2r1t):
    q = robot_2r1t.configuration(np.array([0.01, 0.0, -0.01]))
    opened = q.copy()
    opened[3] += 1e-6
    with pytest.raises(KinematicsError, match="does not close"):
        dy.inverse_dynamics_state(
            robot_2r1t.mechanism, np.stack([q, opened]), np.zeros((2, 15)), np.zeros((2, 15))
        )


def test_envelope_and_work(robot_2r1t):
    z0 = robot_2r1t.design.home_height
    traj = minimum_jerk([0, 0, z0], [0.1, 0.1, z0 - 0.01], 0.5, rate=400)
    res = robot_2r1t.inverse_dynamics_pose(traj, details=True)
    env = dy.envelope(res, traj.t)
    assert np.allclose(env.max_abs_force, np.max(np.abs(res.force), axis=0))
    kinetic, potential = dy.energies(robot_2r1t.mechanism, res.q, res.q_dot)
    # Rest to rest: net actuator work = change of potential energy (trapezoid error only).
    assert env.energy == pytest.approx(potential[-1] - potential[0], rel=1e-3, abs=1e-6)
    assert kinetic[0] == pytest.approx(0.0, abs=1e-15) and kinetic[-1] == pytest.approx(0.0, abs=1e-15)
    assert set(env.as_dict()) >= {"max_abs_force_N", "rms_force_N", "peak_power_W"}


def test_configuration_kinematics_are_reused_consistently(robot_2r1t):
    # The batched drift equals the kinematics layer's closure_drift.
    d, dd, _, _ = _random_states(robot_2r1t, 2, seed=7)
    res = dy.inverse_dynamics(robot_2r1t.mechanism, d, dd, np.zeros((2, 3)))
    for k in range(2):
        drift = cfg.closure_drift(robot_2r1t.mechanism, res.q[k], res.q_dot[k])
        jc = puu_pin.description.mechanism.constraint_jacobian(robot_2r1t.mechanism, res.q[k])
        assert np.max(np.abs(jc @ res.q_ddot[k] + drift)) < 1e-10
