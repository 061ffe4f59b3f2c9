import numpy as np
import pytest
from conftest import coords_kw, random_coordinates
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import closure_newton_ik, platform_coordinates
from support import wide_design

import puu_pin
from puu_pin.kinematics import inverse as ik_module


def test_home_pose_needs_no_actuation(robot):
    d = robot.ik(**coords_kw(robot, [0.0, 0.0, robot.design.home_height]))
    assert d.shape == (3,)
    np.testing.assert_allclose(d, 0.0, atol=1e-15)


def test_ik_matches_full_closure_newton(robot):
    mechanism = robot.mechanism
    coords = random_coordinates(robot, 25, seed=1)
    d = robot.ik(**coords_kw(robot, coords))
    result = ik_module.solve(robot.design, with_angles=True, **coords_kw(robot, coords))
    pose, _ = robot.platform_pose(**coords_kw(robot, coords))
    for k, c in enumerate(coords):
        q = closure_newton_ik(mechanism, c)
        np.testing.assert_allclose(q[mechanism.actuated_q], d[k], atol=1e-11)
        passive = np.stack([q[mechanism.leg_q[leg, 1:]] for leg in range(3)])
        np.testing.assert_allclose(passive, result.joint_angles[k], atol=1e-10)
        np.testing.assert_allclose(platform_coordinates(mechanism, q), pose.as_array()[k], atol=1e-11)


def test_parasitic_motion_closed_form():
    # With beta = 0 the 3-PRS formulas give gamma = 0, y = 0 and x = r (1 - cos alpha) / 2.
    x, y, gamma = ik_module.parasitic_motion(np.array([0.3]), np.array([0.0]), 0.05)
    np.testing.assert_allclose([x[0], y[0], gamma[0]], [0.025 * (1 - np.cos(0.3)), 0.0, 0.0], atol=1e-16)


def test_broadcasting_and_shapes(robot_2r1t):
    d = robot_2r1t.ik(alpha=np.linspace(-0.2, 0.2, 5)[:, None], beta=np.zeros((1, 4)), z=0.066)
    assert d.shape == (5, 4, 3)
    np.testing.assert_allclose(d[2, 1], robot_2r1t.ik(alpha=0.0, beta=0.0, z=0.066), atol=1e-15)


def test_symmetry_beta_legs_two_and_three_equal(robot_2r1t):
    # The paper: to tilt about y, legs 2 and 3 move together.
    d = robot_2r1t.ik(alpha=0.0, beta=0.3, z=0.07)
    assert abs(d[1] - d[2]) < 1e-15
    assert abs(d[0] - d[1]) > 1e-3


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_input_is_value_error(robot_2r1t, value):
    with pytest.raises(ValueError, match="finite"):
        robot_2r1t.ik(alpha=[0.0, value], beta=0.0, z=0.066)


def test_platform_pose_refuses_non_finite_coordinates(robot_2r1t):
    with pytest.raises(ValueError, match="'beta' must be finite"):
        robot_2r1t.platform_pose(alpha=0.1, beta=[0.0, np.nan], z=0.066)


def test_unknown_or_missing_coordinates(robot_2r1t):
    with pytest.raises(ValueError, match="unknown: \\['x'\\]"):
        robot_2r1t.ik(alpha=0.0, beta=0.0, z=0.066, x=0.0)
    with pytest.raises(ValueError, match="missing: \\['z'\\]"):
        robot_2r1t.ik(alpha=0.0, beta=0.0)
    with pytest.raises(ValueError, match="on_unreachable"):
        robot_2r1t.ik(alpha=0.0, beta=0.0, z=0.066, on_unreachable="ignore")


def test_stroke_exceeded_names_leg_and_margin(robot_2r1t):
    design = robot_2r1t.design
    z = design.home_height + 0.06
    with pytest.raises(puu_pin.UnreachablePoseError) as info:
        robot_2r1t.ik(alpha=0.0, beta=0.0, z=z)
    err = info.value
    assert err.reason == "stroke exceeded"
    assert err.leg == 1
    assert err.margin == pytest.approx(design.stroke - 0.06, abs=1e-12)
    assert "leg 1" in str(err) and "stroke exceeded" in str(err)


def test_u_joint_limit_and_reach_and_nan_mode(robot_2r1t):
    with pytest.raises(puu_pin.UnreachablePoseError, match="U-joint limit exceeded"):
        robot_2r1t.ik(alpha=0.9, beta=0.0, z=0.06)
    robot_3t = puu_pin.load(mobility="3T")
    with pytest.raises(puu_pin.UnreachablePoseError, match="leg cannot reach the rail") as info:
        robot_3t.ik(x=-0.2, y=0.0, z=0.06)
    assert info.value.margin < 0
    d, mask = robot_2r1t.ik(alpha=[0.0, 0.9, 0.1], beta=0.0, z=0.06, on_unreachable="nan")
    assert mask.tolist() == [True, False, True]
    assert np.all(np.isnan(d[1])) and np.all(np.isfinite(d[[0, 2]]))
    with pytest.raises(puu_pin.UnreachablePoseError) as info:
        robot_2r1t.ik(alpha=[0.0, 0.9, 0.1], beta=0.0, z=0.06)
    assert info.value.index == 1


def test_u_joint_check_agrees_with_angles(robot):
    rng = np.random.default_rng(5)
    n = 20000
    if robot.design.mobility == "2R1T":
        c = np.stack([rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(0.03, 0.1, n)], -1)
    else:
        c = np.stack(
            [rng.uniform(-0.06, 0.06, n), rng.uniform(-0.06, 0.06, n), rng.uniform(0.03, 0.1, n)], -1
        )
    res = ik_module.solve(robot.design, check_limits=False, with_angles=True, **coords_kw(robot, c))
    full = ik_module.solve(robot.design, **coords_kw(robot, c))
    reach_ok = res.ok
    limits = np.array([robot.design.proximal_u_limit] * 2 + [robot.design.distal_u_limit] * 2)
    within_u = np.all(np.abs(res.joint_angles) <= limits, axis=(1, 2))
    within_stroke = np.all(np.abs(res.d) <= robot.design.stroke, axis=1)
    expected = reach_ok & within_u & within_stroke
    assert 0.05 < expected.mean() < 0.95  # the sample crosses the limits
    np.testing.assert_array_equal(full.ok, expected)
    u_fail = full.reason == ik_module.U_JOINT
    assert u_fail.any()
    # margin of a U-joint failure = worst (limit - |angle|) of that leg
    k = np.flatnonzero(u_fail)[0]
    leg = full.leg[k]
    assert full.margin[k] == pytest.approx(np.min(limits - np.abs(res.joint_angles[k, leg])), abs=1e-12)


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    r=st.floats(0.03, 0.08),
    L=st.floats(0.05, 0.12),
    theta0_deg=st.floats(40.0, 85.0),
    alpha=st.floats(-0.3, 0.3),
    beta=st.floats(-0.3, 0.3),
    dz=st.floats(-0.01, 0.01),
)
def test_random_designs_round_trip(r, L, theta0_deg, alpha, beta, dz):
    design = wide_design(r, L, theta0_deg)
    z = design.home_height + dz
    d, ok = ik_module.ik(design, on_unreachable="nan", alpha=alpha, beta=beta, z=z)
    if not ok:
        return
    pose = puu_pin.kinematics.forward.fk(design, d, check_limits=False)
    np.testing.assert_allclose([pose.alpha, pose.beta, pose.z], [alpha, beta, z], atol=1e-10)
