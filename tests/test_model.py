"""The Pinocchio model: the home pose closes, and the measured mobility is the layout's.

Screw theory (docs/mobility.md): in the 2R1T layout each leg is kinematically P-R-S, whose
constraint wrench is a force through the distal U centre a_i along the tangent t_i; so every free
platform twist (v, w) at the platform centre p has t_i . (v + w x (a_i - p)) = 0. In the 3T layout
each leg's constraint wrench is a couple, and three independent couples leave w = 0.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.linalg import null_space
from support import MOBILITIES, newton_close, random_closed_configuration, random_design

import puu_pin
from puu_pin.description import LEGS
from puu_pin.description.mechanism import closure_residual, constraint_jacobian
from puu_pin.kinematics.legs import LEG_ANGLES

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _designs() -> list[puu_pin.Design]:
    rng = np.random.default_rng(17)
    return [puu_pin.Design(mobility=m) for m in MOBILITIES] + [random_design(rng, m) for m in MOBILITIES * 3]


DESIGNS = _designs()


@pytest.fixture(scope="module", params=range(len(DESIGNS)), ids=lambda k: f"{DESIGNS[k].mobility}-{k}")
def robot(request) -> puu_pin.Robot:
    return puu_pin.load(DESIGNS[request.param])


def _free_twists(robot: puu_pin.Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal basis N (nv, k) of the free velocities and the platform twists (6, k) they make."""
    jacobian = constraint_jacobian(robot.mechanism, q)
    basis = null_space(jacobian, rcond=1e-10)
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    platform = robot.model.getFrameId("platform")
    twists = pin.getFrameJacobian(robot.model, data, platform, LWA) @ basis
    # getFrameVelocity gives the same twists (checked on the first basis vector).
    pin.forwardKinematics(robot.model, data, q, basis[:, 0])
    velocity = pin.getFrameVelocity(robot.model, data, platform, LWA)
    np.testing.assert_allclose(velocity.vector, twists[:, 0], atol=1e-14)
    return basis, twists


def _leg_plane_residuals(robot: puu_pin.Robot, q: np.ndarray, twists: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    p = data.oMf[robot.model.getFrameId("platform")].translation
    out = []
    for leg, phi in zip(LEGS, LEG_ANGLES, strict=True):
        a = data.oMf[robot.model.getFrameId(f"yoke_{leg}")].translation  # distal U centre
        t = np.array([-np.sin(phi), np.cos(phi), 0.0])
        v, w = twists[:3], twists[3:]
        out.append(t @ (v + np.cross(w.T, a - p).T))
    return np.array(out)


def test_home_closes(robot):
    q = robot.neutral()
    assert np.max(np.abs(closure_residual(robot.mechanism, q))) < 1e-12
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    platform = data.oMf[robot.model.getFrameId("platform")]
    np.testing.assert_allclose(platform.translation, [0, 0, robot.design.home_height], atol=1e-12)
    np.testing.assert_allclose(platform.rotation, np.eye(3), atol=1e-12)


def test_constraint_jacobian_rank_and_home_mobility(robot):
    q = robot.neutral()
    jacobian = constraint_jacobian(robot.mechanism, q)
    assert jacobian.shape == (12, 15)
    singular = np.linalg.svd(jacobian, compute_uv=False)
    assert singular[-1] > 1e-3  # rank 12, far from rank loss
    basis, twists = _free_twists(robot, q)
    assert basis.shape == (15, 3)
    if robot.design.mobility == "2R1T":
        free_rows, blocked_rows = [3, 4, 2], [0, 1, 5]  # (w_x, w_y, v_z) free; v_x, v_y, w_z blocked
    else:
        free_rows, blocked_rows = [0, 1, 2], [3, 4, 5]
    assert np.max(np.abs(twists[blocked_rows])) < 1e-10
    assert np.linalg.svd(twists[free_rows], compute_uv=False)[-1] > 1e-3


def test_mobility_at_random_closed_configurations(robot):
    rng = np.random.default_rng(23)
    for _ in range(5):
        q = random_closed_configuration(robot.mechanism, rng)
        assert np.max(np.abs(closure_residual(robot.mechanism, q))) < 1e-12
        assert np.max(np.abs(q[robot.actuated_q])) > 1e-3  # really away from home
        basis, twists = _free_twists(robot, q)
        assert basis.shape == (15, 3)
        if robot.design.mobility == "3T":
            assert np.max(np.abs(twists[3:])) < 1e-10
            assert np.linalg.svd(twists[:3], compute_uv=False)[-1] > 1e-3
        else:
            assert np.max(np.abs(_leg_plane_residuals(robot, q, twists))) < 1e-10
            assert np.linalg.svd(twists[[3, 4, 2]], compute_uv=False)[-1] > 1e-3
            # Away from home the parasitic motions appear: the check above is not trivial.
            assert np.max(np.abs(twists[[0, 1, 5]])) > 1e-6


def test_newton_with_actuators_free_also_closes(robot):
    rng = np.random.default_rng(29)
    q = robot.neutral() + rng.normal(0.0, 0.02, robot.model.nq)
    assert np.max(np.abs(closure_residual(robot.mechanism, q))) > 1e-4
    q = newton_close(robot.mechanism, q)
    assert np.max(np.abs(closure_residual(robot.mechanism, q))) < 1e-12
    assert null_space(constraint_jacobian(robot.mechanism, q), rcond=1e-10).shape[1] == 3


def test_mass_matrix_symmetric_positive_definite(robot):
    rng = np.random.default_rng(31)
    model, data = robot.model, robot.model.createData()
    zero = np.zeros(model.nv)
    for _ in range(3):
        q = random_closed_configuration(robot.mechanism, rng)
        crba = pin.crba(model, data, q).copy()
        # Column k of M is rnea(q, 0, e_k) - rnea(q, 0, 0): a full M independent of crba.
        bias = pin.rnea(model, data, q, zero, zero).copy()
        columns = np.column_stack([pin.rnea(model, data, q, zero, e) - bias for e in np.eye(model.nv)])
        np.testing.assert_allclose(columns, columns.T, rtol=0, atol=1e-14)
        np.testing.assert_allclose(crba, columns, rtol=0, atol=1e-14)
        assert np.linalg.eigvalsh(columns)[0] > 1e-10
    # Also far from closure (the tree alone).
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, model.nq)
        assert np.linalg.eigvalsh(pin.crba(model, data, q))[0] > 1e-10
