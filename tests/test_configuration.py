import numpy as np
import pinocchio as pin
import pytest
from conftest import coords_kw, random_coordinates
from hypothesis import given, settings
from hypothesis import strategies as st
from support import wide_design

import puu_pin
from puu_pin.description.mechanism import closure_residual, constraint_jacobian
from puu_pin.kinematics import manifold as cfg


def test_configuration_closes_and_matches_platform_pose(robot):
    coords = random_coordinates(robot, 200, seed=21)
    d = robot.ik(**coords_kw(robot, coords))
    q = robot.configuration(d)
    _pose, placements = robot.platform_pose(**coords_kw(robot, coords))
    fid = robot.model.getFrameId("platform")
    for k in range(len(d)):
        assert np.max(np.abs(closure_residual(robot.mechanism, q[k]))) < 1e-12
        np.testing.assert_array_equal(q[k, robot.actuated_q], d[k])
        pin.framesForwardKinematics(robot.model, robot.data, q[k])
        M = robot.data.oMf[fid]
        np.testing.assert_allclose(M.translation, placements[k].translation, atol=1e-13)
        np.testing.assert_allclose(M.rotation, placements[k].rotation, atol=1e-13)


def test_velocity_and_acceleration_against_finite_differences(robot):
    rng = np.random.default_rng(22)
    mechanism = robot.mechanism
    for c in random_coordinates(robot, 5, seed=23, span=0.5):
        d = robot.ik(**coords_kw(robot, c))
        d_dot, d_ddot = rng.normal(size=3) * 0.02, rng.normal(size=3) * 0.2
        q, q_dot, q_ddot = robot.configuration_acceleration(d, d_dot, d_ddot)
        Jc = constraint_jacobian(mechanism, q)
        assert np.max(np.abs(Jc @ q_dot)) < 1e-13
        np.testing.assert_allclose(q_dot[robot.actuated_v], d_dot, atol=1e-15)
        np.testing.assert_allclose(q_ddot[robot.actuated_v], d_ddot, atol=1e-14)
        h = 1e-5
        path = [d + d_dot * t + 0.5 * d_ddot * t * t for t in (-h, h)]
        qs = [robot.configuration(p) for p in path]
        np.testing.assert_allclose(
            pin.difference(robot.model, qs[0], qs[1]) / (2 * h),
            q_dot,
            atol=1e-8 * max(1.0, np.abs(q_dot).max()),
        )
        vs = [cfg.velocity(mechanism, qk, d_dot + d_ddot * t) for qk, t in zip(qs, (-h, h), strict=True)]
        np.testing.assert_allclose(
            (vs[1] - vs[0]) / (2 * h), q_ddot, rtol=0, atol=1e-6 * max(1.0, np.abs(q_ddot).max())
        )


def test_configuration_errors(robot_2r1t):
    with pytest.raises(puu_pin.UnreachablePoseError):
        robot_2r1t.configuration([0.06, 0.0, 0.0])
    q = robot_2r1t.configuration([[0.0, 0.0, 0.0], [0.06, 0.0, 0.0]], on_failure="nan")
    assert np.all(np.isfinite(q[0])) and np.all(np.isnan(q[1]))


def test_batch_manifold_states_match_single_calls(robot):
    coords = random_coordinates(robot, 6, seed=24, span=0.5)
    d = robot.ik(**coords_kw(robot, coords))
    rng = np.random.default_rng(25)
    d_dot, d_ddot = rng.normal(size=d.shape) * 0.01, rng.normal(size=d.shape) * 0.1
    q, q_dot, q_ddot = robot.configuration_acceleration(d, d_dot, d_ddot)
    assert q.shape == q_dot.shape == q_ddot.shape == (6, robot.model.nq)
    for k in range(6):
        qk, vk, ak = robot.configuration_acceleration(d[k], d_dot[k], d_ddot[k])
        np.testing.assert_allclose(q[k], qk, atol=1e-12)  # batch and single-pose paths
        np.testing.assert_allclose(q_dot[k], vk, atol=1e-12)
        np.testing.assert_allclose(q_ddot[k], ak, atol=1e-10)
    with pytest.raises(ValueError, match="d_dot must have the shape of d"):
        robot.configuration_velocity(d, d_dot[:2])
    with pytest.raises(ValueError, match="d_ddot must be finite"):
        robot.configuration_acceleration(d[0], d_dot[0], [np.nan, 0, 0])


def test_type_two_pose_velocity_is_refused(robot_2r1t):
    from scipy.optimize import brentq

    z = robot_2r1t.design.home_height
    a_star = brentq(lambda a: robot_2r1t.singularity([a, 0.0, z]).det_B[0], 0.5, 1.4, xtol=1e-15)
    q = cfg.configuration_from_pose(
        robot_2r1t.mechanism,
        robot_2r1t.platform_pose(alpha=np.array([a_star]), beta=np.array([0.0]), z=np.array([z]))[0],
        robot_2r1t.ik(alpha=a_star, beta=0.0, z=z, check_limits=False)[None],
    )[0]
    with pytest.raises(puu_pin.SingularPoseError, match="Type II"):
        cfg.velocity(robot_2r1t.mechanism, q, np.array([0.01, 0.0, 0.0]))


@settings(max_examples=20, deadline=None, derandomize=True)
@given(
    mobility=st.sampled_from(["2R1T", "3T"]),
    r=st.floats(0.03, 0.08),
    L=st.floats(0.05, 0.12),
    theta0_deg=st.floats(40.0, 85.0),
    u=st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)),
)
def test_random_designs_close(mobility, r, L, theta0_deg, u):
    design = wide_design(r, L, theta0_deg, mobility)
    robot = puu_pin.load(design)
    scale = (0.25, 0.25, 0.2 * L) if mobility == "2R1T" else (0.2 * L, 0.2 * L, 0.2 * L)
    coords = np.array([0.0, 0.0, design.home_height]) + np.array(u) * scale
    d, ok = robot.ik(on_unreachable="nan", **coords_kw(robot, coords))
    if not ok:
        return
    q = robot.configuration(d)
    assert np.max(np.abs(closure_residual(robot.mechanism, q))) < 1e-12
    np.testing.assert_allclose(robot.fk(d).coordinates(robot.coordinates), coords, atol=1e-10)
