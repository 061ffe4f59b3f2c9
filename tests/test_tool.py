import numpy as np
import pinocchio as pin
import pytest
from conftest import coords_kw, random_coordinates

from puu_pin.kinematics import tool


def test_drill_tip_matches_pinocchio_frame(robot):
    fid = robot.model.getFrameId("drill_tip")
    coords = random_coordinates(robot, 30, seed=41)
    d = robot.ik(**coords_kw(robot, coords))
    tips, rots = robot.drill_tip(d)
    q = robot.configuration(d)
    for k in range(len(d)):
        pin.framesForwardKinematics(robot.model, robot.data, q[k])
        M = robot.data.oMf[fid]
        np.testing.assert_allclose(M.translation, tips[k], atol=1e-14)
        np.testing.assert_allclose(M.rotation, rots[k], atol=1e-14)


def test_tool_ik_inverts_tool_pose(robot_2r1t):
    rng = np.random.default_rng(42)
    alpha, beta = rng.uniform(-0.4, 0.4, 50), rng.uniform(-0.4, 0.4, 50)
    tip_z = rng.uniform(-0.045, -0.025, 50)
    d, ok = robot_2r1t.tool_ik(tip_z, alpha=alpha, beta=beta, on_unreachable="nan")
    assert ok.mean() > 0.5
    tips, rots = robot_2r1t.drill_tip(d[ok])
    np.testing.assert_allclose(tips[:, 2], tip_z[ok], atol=1e-12)
    np.testing.assert_allclose(rots[:, :, 2], tool.drill_axis(alpha[ok], beta[ok]), atol=1e-12)
    d_axis = robot_2r1t.tool_ik(tip_z[ok], axis=tool.drill_axis(alpha[ok], beta[ok]))
    np.testing.assert_allclose(d_axis, d[ok], atol=1e-14)


def test_axis_errors(robot_2r1t):
    with pytest.raises(ValueError, match="downwards"):
        tool.axis_angles([0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="non-zero"):
        tool.axis_angles([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="alpha=, beta= or axis="):
        robot_2r1t.tool_ik(-0.03, alpha=0.1)
