import numpy as np
import pytest
from conftest import coords_kw, random_coordinates
from reference import closure_newton_fk, platform_coordinates

import puu_pin
from puu_pin.kinematics import forward as fk_module


def test_round_trip_10000_poses(robot):
    coords = random_coordinates(robot, 10_000, seed=11)
    d = robot.ik(**coords_kw(robot, coords))
    pose = robot.fk(d)
    assert pose.mask.all()
    np.testing.assert_allclose(pose.coordinates(robot.coordinates), coords, atol=1e-10, rtol=0)


def test_fk_matches_full_closure_newton(robot):
    coords = random_coordinates(robot, 10, seed=12)
    d = robot.ik(**coords_kw(robot, coords))
    pose = robot.fk(d)
    for k in range(len(d)):
        q = closure_newton_fk(robot.mechanism, d[k])
        np.testing.assert_allclose(platform_coordinates(robot.mechanism, q), pose.as_array()[k], atol=1e-11)


def test_seed_follows_a_trajectory(robot_2r1t):
    t = np.linspace(0, 1, 50)
    coords = np.stack([0.4 * np.sin(3 * t), 0.3 * np.cos(2 * t) - 0.3, 0.065 + 0.01 * t], -1)
    d = robot_2r1t.ik(**coords_kw(robot_2r1t, coords))
    seed = None
    for k in range(len(t)):
        pose = robot_2r1t.fk(d[k], seed=seed)
        np.testing.assert_allclose(pose.coordinates(robot_2r1t.coordinates), coords[k], atol=1e-10)
        seed = pose


def test_scalar_returns_scalars(robot_2r1t):
    pose = robot_2r1t.fk(np.zeros(3))
    assert np.ndim(pose.alpha) == 0 and pose.mask
    assert float(pose.z) == pytest.approx(robot_2r1t.design.home_height, abs=1e-14)


def test_bad_input(robot_2r1t):
    with pytest.raises(ValueError, match="shape"):
        robot_2r1t.fk(np.zeros(2))
    with pytest.raises(ValueError, match="finite"):
        robot_2r1t.fk([0.0, np.nan, 0.0])
    with pytest.raises(puu_pin.UnreachablePoseError, match="stroke exceeded") as info:
        robot_2r1t.fk([[0.0, 0.0, 0.0], [0.0, 0.06, 0.0]])
    assert info.value.index == 1 and info.value.leg == 2
    assert info.value.margin == pytest.approx(-0.01)
    with pytest.raises(ValueError, match="on_failure"):
        robot_2r1t.fk(np.zeros(3), on_failure="zero")


def test_u_joint_violation_and_nan_mode(robot_2r1t):
    # Large opposite strokes tilt the platform beyond the 45 deg U-joint limits.
    d = np.array([[0.0, 0.0, 0.0], [0.05, -0.05, -0.05]])
    pose = robot_2r1t.fk(d, on_failure="nan")
    assert pose.mask.tolist() == [True, False]
    assert np.isnan(pose.alpha[1]) and np.isfinite(pose.alpha[0])
    with pytest.raises(puu_pin.UnreachablePoseError, match=r"U-joint|reach"):
        robot_2r1t.fk(d[1])


def test_non_convergence_is_kinematics_error(monkeypatch, robot_2r1t):
    monkeypatch.setattr(fk_module, "MAX_ITERATIONS", 1)
    d = robot_2r1t.ik(alpha=0.3, beta=0.2, z=0.07)
    with pytest.raises(puu_pin.KinematicsError, match="did not converge") as info:
        robot_2r1t.fk(d)
    assert info.value.residual > fk_module.TOLERANCE
    np.testing.assert_array_equal(info.value.input, d)
    pose = robot_2r1t.fk(np.stack([d, d]), on_failure="nan")
    assert not pose.mask.any()
