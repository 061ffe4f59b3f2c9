"""The closed-form leg motion kernel (kinematics.compiled_motion) against independent routes.

Pinocchio's closure (the manifold's q_dot and q_ddot from Jc and the joint-motion drift), central
differences of the FK, Pinocchio's tool Jacobian, and the batched route's Type II condition.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import puu_pin
from puu_pin import dynamics
from puu_pin.dynamics import one_sample
from puu_pin.exceptions import KinematicsError, SingularPoseError, UnreachablePoseError
from puu_pin.kinematics import compiled_motion, manifold
from puu_pin.kinematics.compiled_linear_algebra import invert

Q, NV = compiled_motion.Q, compiled_motion.NV


@pytest.fixture(scope="module", params=["2R1T", "3T"])
def robot(request):
    return puu_pin.load(mobility=request.param)


def _kernel(robot, max_condition=1e8):
    w = one_sample._workspace(robot.mechanism, max_condition)
    W = np.zeros(compiled_motion.W_SIZE)

    def run(d, d_dot, d_ddot):
        status = w.kernel(w.p, d, d_dot, d_ddot, W)
        G = W[: 3 * NV].reshape(3, NV).T.copy()
        v = W[compiled_motion.V_ROW : compiled_motion.V_ROW + NV].copy()
        a = W[compiled_motion.A_ROW : compiled_motion.A_ROW + NV].copy()
        tool = W[compiled_motion.TOOL_ROWS : compiled_motion.TOOL_ROWS + 18].reshape(3, 6).T.copy()
        return status, W[Q : Q + NV].copy(), G, v, a, tool, W[compiled_motion.COND]

    return run


def _states(robot, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        d = rng.uniform(-0.9, 0.9, 3) * robot.design.stroke
        yield d, rng.normal(0.0, 0.05, 3), rng.normal(0.0, 2.0, 3)


def _answered(robot, n, seed):
    """(d, d_dot, d_ddot, (q, G, q_dot, q_ddot, tool map, condition)) of the states the kernel answers."""
    run = _kernel(robot)
    for d, d_dot, d_ddot in _states(robot, n, seed):
        status, *out = run(d, d_dot, d_ddot)
        if status == compiled_motion.OK:
            yield d, d_dot, d_ddot, out


def test_rates_and_accelerations_are_pinocchio_closures(robot):
    """q_dot solves Jc q_dot = 0 with d_dot on the actuators, q_ddot the closure acceleration: 1e-12."""
    mech = robot.mechanism
    done = 0
    for d, d_dot, d_ddot, (q, G, v, a, _tool, _cond) in _answered(robot, 60, 1):
        q_ref = manifold.configuration(mech, d)
        np.testing.assert_allclose(q, q_ref, rtol=0, atol=1e-12)
        v_ref = manifold.velocity(mech, q, d_dot)
        a_ref = manifold.checked_acceleration(mech, q, v_ref, d_ddot)
        np.testing.assert_allclose(v, v_ref, rtol=0, atol=1e-12 * np.abs(v_ref).max())
        np.testing.assert_allclose(a, a_ref, rtol=0, atol=1e-12 * np.abs(a_ref).max())
        np.testing.assert_allclose(G @ d_dot, v, rtol=0, atol=1e-15 * np.abs(v).max())
        # the closure itself, with Pinocchio's Jacobian and drift
        Jc = manifold.constraint_jacobian(mech, q)
        # residuals against the size of the terms that cancel in them
        assert np.abs(Jc @ v).max() <= 1e-13 * (np.abs(Jc) @ np.abs(v)).max()
        drift = manifold.closure_drift(mech, q, v)
        scale = (np.abs(Jc) @ np.abs(a)).max() + np.abs(drift).max()
        assert np.abs(Jc @ a + drift).max() <= 1e-13 * scale
        np.testing.assert_array_equal(G[mech.actuated_v], np.eye(3))
        done += 1
    assert done >= 15  # the 3T FK kernel leaves about half of these to the Python route


def test_rates_and_accelerations_are_fk_derivatives(robot):
    """Central differences of the FK along d(t) = d + d_dot t + d_ddot t^2 / 2."""
    mech = robot.mechanism
    done = 0
    for d, d_dot, d_ddot, (_q, G, v, a, _tool, _cond) in _answered(robot, 30, 2):
        h = 1e-3

        def q_at(t):
            return manifold.configuration(mech, d + d_dot * t + 0.5 * d_ddot * t * t)  # noqa: B023

        # Richardson-extrapolated central differences: errors O(h^4)
        def rate(h):
            return (q_at(h) - q_at(-h)) / (2 * h)

        def second(h):
            return (q_at(h) - 2 * q_at(0.0) + q_at(-h)) / (h * h)

        v_fd = (4 * rate(h / 2) - rate(h)) / 3
        a_fd = (4 * second(h / 2) - second(h)) / 3
        np.testing.assert_allclose(v, v_fd, rtol=0, atol=1e-7 * np.abs(v).max())
        np.testing.assert_allclose(a, a_fd, rtol=0, atol=1e-5 * np.abs(a).max())
        for k in range(3):  # G's columns: dq/dd_k
            e = np.eye(3)[k] * 1e-6
            g_fd = (manifold.configuration(mech, d + e) - manifold.configuration(mech, d - e)) / 2e-6
            np.testing.assert_allclose(G[:, k], g_fd, rtol=0, atol=1e-6 * np.abs(G[:, k]).max())
        done += 1
    assert done >= 6


def test_tool_map_and_condition_are_pinocchios(robot):
    """The tool twist per actuator rate is J_tool G; the condition is the batched route's (1e-12)."""
    mech = robot.mechanism
    ws = dynamics.solver_cache(mech)
    model, data = mech.model, mech.model.createData()
    done = 0
    for d, d_dot, d_ddot, (q, G, _v, _a, tool, cond) in _answered(robot, 40, 3):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        Jt = pin.getFrameJacobian(model, data, ws.tool_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(tool, Jt @ G, rtol=0, atol=1e-14 * np.abs(Jt @ G).max())
        ref = dynamics.inverse_dynamics(mech, d, d_dot, d_ddot).condition[0]
        assert cond == pytest.approx(ref, rel=1e-12)
        done += 1
    assert done >= 10


def test_type_ii_verdict_is_the_batched_routes():
    """Thresholds just above, at and below a pose's condition: the same verdicts, and the margin."""
    robot = puu_pin.load()
    mech = robot.mechanism
    d, d_dot, d_ddot = (
        np.array([0.01, -0.005, 0.003]),
        np.array([0.02, -0.01, 0.03]),
        np.array([0.5, -0.2, 0.1]),
    )
    cond = dynamics.inverse_dynamics(mech, d, d_dot, d_ddot).condition[0]
    above = dynamics.sample_forces(mech, d, d_dot, d_ddot, max_condition=cond * (1 + 1e-3))
    assert above is not None
    np.testing.assert_allclose(above, dynamics.inverse_dynamics(mech, d, d_dot, d_ddot).force[0], rtol=1e-12)
    # within the margin: the kernel leaves it to the batched route, which answers
    assert dynamics.sample_forces(mech, d, d_dot, d_ddot, max_condition=cond * (1 + 1e-5)) is None
    assert robot.inverse_dynamics(d, d_dot, d_ddot) is not None
    below = cond * (1 - 1e-3)
    assert dynamics.sample_forces(mech, d, d_dot, d_ddot, max_condition=below) is None
    with pytest.raises(SingularPoseError):
        dynamics.inverse_dynamics(mech, d, d_dot, d_ddot, max_condition=below)
    status = _kernel(robot, below)(d, d_dot, d_ddot)[0]
    assert status == compiled_motion.SINGULAR


def test_what_the_kernel_leaves_to_the_checked_route(robot):
    run = _kernel(robot)
    d = np.array([0.01, -0.005, 0.003])
    zero = np.zeros(3)
    assert run(d, zero, zero)[0] == compiled_motion.OK
    for bad in (np.array([np.nan, 0, 0]), np.array([0.0, np.inf, 0.0])):
        assert run(d, bad, zero)[0] == compiled_motion.FALLBACK
        assert run(d, zero, bad)[0] == compiled_motion.FALLBACK
        assert run(bad, zero, zero)[0] == compiled_motion.FALLBACK
    beyond = np.array([1.5 * robot.design.stroke, 0.0, 0.0])
    assert run(beyond, zero, zero)[0] == compiled_motion.FALLBACK
    with pytest.raises((UnreachablePoseError, KinematicsError)):
        dynamics.inverse_dynamics(robot.mechanism, beyond, zero, zero)


def test_the_inverse_is_lapacks():
    """Gauss-Jordan with partial pivoting against LAPACK, on well and badly scaled matrices."""
    rng = np.random.default_rng(5)
    out = np.empty((12, 12))
    for scale in (1.0, 1e-4, 1e4):
        for _ in range(20):
            a = rng.normal(0.0, 1.0, (12, 12)) * scale ** rng.uniform(0.0, 1.0, 12)[:, None]
            ref = np.linalg.inv(a)
            cond = np.linalg.cond(a, 1)
            assert invert(a.copy(), out)
            np.testing.assert_allclose(out, ref, rtol=0, atol=1e-13 * cond * np.abs(ref).max())
    assert not invert(np.zeros((12, 12)), out)


def test_the_weld_test_is_pinocchios(robot):
    """The kernel's c1Mc2 - I from the legs' frames against Pinocchio's, on opened welds."""
    mech = robot.mechanism
    w = one_sample._workspace(mech, 1e8)
    model, data = mech.model, mech.model.createData()
    cms = mech.constraint_models
    cds = [cm.createData() for cm in cms]
    leg_q = np.ascontiguousarray(mech.leg_q, dtype=np.int64)
    U, Lv, Fe, A, F = (
        np.empty((3, 4, 3)),
        np.empty((3, 3)),
        np.empty((3, 3, 3)),
        np.empty((3, 3)),
        np.empty((3, 3)),
    )
    rng = np.random.default_rng(4)
    status, q, *_ = _kernel(robot)(np.array([0.01, -0.005, 0.003]), np.zeros(3), np.zeros(3))
    assert status == compiled_motion.OK
    for eps in (0.0, 1e-12, 1e-9, 1e-7, 1e-4):
        qp = q + rng.normal(0.0, eps, q.size)
        compiled_motion._leg_frames(w.p, qp, leg_q, U, Lv, Fe, A)
        err = compiled_motion.weld_error(w.p, Fe, A, F)
        pin.forwardKinematics(model, data, qp)
        ref = 0.0
        for cm, cd in zip(cms, cds, strict=True):
            cm.calc(model, data, cd)
            ref = max(ref, np.abs(cd.c1Mc2.homogeneous[:3] - np.eye(4)[:3]).max())
        assert err == pytest.approx(ref, rel=1e-6, abs=1e-15)
