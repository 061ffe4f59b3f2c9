"""The batched inverse dynamics' passes (issue 22, fifth round) against their slow reference.

tests/solver_reference.py is the route before this round: one Pinocchio call a sample for each
of Jc, the platform and tool frame Jacobians, each weld's oMc1, the platform's Jacobian time
variation and tau. The solver now reads ``data.J`` and ``data.dJ`` and one placement a sample,
forms the rest in batched numpy, and runs one ``pin.rneaInParallel``: the same quantities to
rounding (<= 1e-12 of each array's largest entry, asserted here on both layouts, with and
without a tool wrench and with the joint reactions), tau bit for bit.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import solver_reference as ref

import puu_pin
from puu_pin import dynamics as dy
from puu_pin.dynamics import blocks, solver
from puu_pin.dynamics import loads as drilling_loads
from puu_pin.dynamics.trajectory import Feed, drilling_feed
from puu_pin.exceptions import KinematicsError, SingularPoseError

TOLERANCE = 1e-12
FIELDS = ("force", "closure_wrench", "condition", "q", "q_dot", "q_ddot", "tool_twist", "joint_reactions")


def _close(new: np.ndarray, old: np.ndarray, scale: float | None = None) -> None:
    """new equals old to TOLERANCE of ``scale`` (default old's largest entry; not zero)."""
    scale = np.abs(old).max() if scale is None else scale
    assert scale > 0.0
    assert np.abs(new - old).max() <= TOLERANCE * scale


def _states(robot, n: int, seed: int):
    """Closed configurations with their closed velocities, from random actuator states."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(-0.15, 0.15, (n, 3)) * robot.design.stroke
    res = dy.inverse_dynamics(robot.mechanism, d, rng.normal(0.0, 0.05, (n, 3)), rng.normal(0.0, 1.0, (n, 3)))
    return res.q, res.q_dot, res.q_ddot


@pytest.fixture(scope="module", params=["2R1T", "3T"])
def robot(request):
    return puu_pin.load(mobility=request.param)


def test_the_kinematic_pass_is_pinocchios(robot):
    """Jc, the platform and tool frame Jacobians and the residual: Pinocchio's a sample's."""
    ws = dy.solver_cache(robot.mechanism)
    Q, _, _ = _states(robot, 60, seed=1)
    Q[7, 3] += 1e-6  # an opened weld: its residual is computed, not IDENTITY_PRECISION
    new = solver.kinematic_pass(ws, Q, platform=True, tool=True)
    old = ref.kinematic_pass(ws, Q, platform=True, tool=True)
    for key in ("Jc", "Jp", "Jt"):
        _close(new[key], old[key])
    assert np.array_equal(new["residual"], old["residual"])
    assert new["residual"][7] > 1e-7 and np.all(np.delete(new["residual"], 7) < 1e-10)
    # Weld 0's oMc1, through the view taken once, is each sample's own.
    assert np.array_equal(new["R"], old["anchor"][:, 0, :3, :3])
    assert np.array_equal(new["p"], old["anchor"][:, 0, :3, 3])


def test_the_drift_and_the_platform_bias_are_pinocchios(robot):
    """The drift against each weld's own oMc1 route, and Pinocchio's classical acceleration."""
    ws = dy.solver_cache(robot.mechanism)
    Q, V, _ = _states(robot, 60, seed=2)
    kin = solver.kinematic_pass(ws, Q, platform=True, tool=False)
    rates = solver.motion_pass(ws, Q, V)
    old_kin = ref.kinematic_pass(ws, Q, platform=True, tool=False)
    old_rates = ref.motion_pass(ws, Q, V, platform=True)
    _close(solver.closure_drift(ws, kin, V, rates), ref.closure_drift(ws, old_kin, V, old_rates))
    new = solver.platform_motion(ws, kin, V, rates)
    old = ref.platform_motion(old_kin, V, old_rates)
    # The scales of their terms: the 3T platform does not turn (omega is zero to rounding).
    _close(new[0], old[0], np.abs(V).max())
    accel = max(np.abs(old[1]).max(), np.abs(old[2]).max())
    _close(new[1], old[1], accel)
    _close(new[2], old[2], accel)
    # An independent route: forwardKinematics(q, q_dot, 0) and the frame's classical acceleration.
    model, data = robot.model, robot.model.createData()
    for k in range(0, 60, 7):
        pin.forwardKinematics(model, data, Q[k], V[k], np.zeros(model.nv))
        acc = pin.getFrameClassicalAcceleration(model, data, ws.platform_id, pin.LOCAL_WORLD_ALIGNED)
        vel = pin.getFrameVelocity(model, data, ws.platform_id, pin.LOCAL_WORLD_ALIGNED)
        scale = np.abs(acc.vector).max()
        assert np.abs(new[1][k] - acc.angular).max() <= TOLERANCE * scale
        assert np.abs(new[2][k] - acc.linear).max() <= TOLERANCE * scale
        assert np.abs(new[0][k] - vel.angular).max() <= TOLERANCE * np.abs(vel.vector).max()


def test_the_batched_rnea_is_pin_rnea_bit_for_bit(robot):
    ws = dy.solver_cache(robot.mechanism)
    Q, V, A = _states(robot, 50, seed=3)
    assert np.array_equal(solver.rnea_pass(ws, Q, V, A), ref.rnea_pass(ws, Q, V, A))
    assert np.array_equal(solver.rnea_pass(ws, Q[:1], V[:1], A[:1]), ref.rnea_pass(ws, Q[:1], V[:1], A[:1]))
    # Non-contiguous rows (every other sample) are copied, not misread.
    assert np.array_equal(
        solver.rnea_pass(ws, Q[::2], V[::2], A[::2]), ref.rnea_pass(ws, Q[::2], V[::2], A[::2])
    )


def test_the_batched_rnea_follows_a_gravity_set_after_the_cache():
    """The pool holds a copy of the model: a changed model renews it, tau stays pin.rnea's."""
    mechanism = puu_pin.description.build_mechanism(puu_pin.load().design)
    ws = dy.solver_cache(mechanism)
    Q, V, A = _states(puu_pin.load(), 10, seed=4)
    before = solver.rnea_pass(ws, Q, V, A)
    mechanism.model.gravity.linear = np.array([1.0, -2.0, -9.0])
    after = solver.rnea_pass(ws, Q, V, A)
    assert not np.allclose(before, after)
    assert np.array_equal(after, ref.rnea_pass(ws, Q, V, A))


def _feed(robot, n: int):
    plan = Feed()
    traj = drilling_feed(robot.design, plan, t=np.linspace(0.0, plan.duration, n))
    return traj, drilling_loads.along(robot.design, traj).wrench


@pytest.mark.parametrize("tool", [False, True])
def test_the_pose_route_is_the_reference(robot, tool):
    """inverse_dynamics_pose along the drilling feed, with the joint reactions."""
    traj, wrench = _feed(robot, 400)
    W = wrench if tool else None
    new = dy.inverse_dynamics_pose(
        robot.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, W, reactions=True
    )
    old = ref.reference_pose_forces(robot.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, W, True)
    for field in FIELDS:
        if field == "tool_twist" and not tool:
            assert np.array_equal(new.tool_twist, old.tool_twist)
            continue
        _close(getattr(new, field), getattr(old, field))


@pytest.mark.parametrize("tool", [False, True])
def test_the_actuator_route_is_the_reference(robot, tool):
    """joint_space.inverse_dynamics on random actuator states, with the joint reactions."""
    rng = np.random.default_rng(5)
    n = 200
    d = rng.uniform(-0.15, 0.15, (n, 3)) * robot.design.stroke
    d_dot, d_ddot = rng.normal(0.0, 0.05, (n, 3)), rng.normal(0.0, 1.0, (n, 3))
    W = rng.normal(0.0, 10.0, (n, 6)) if tool else None
    new = dy.inverse_dynamics(robot.mechanism, d, d_dot, d_ddot, W, reactions=True)
    old = ref.reference_actuator_forces(robot.mechanism, d, d_dot, d_ddot, W, True)
    for field in FIELDS:
        if field == "tool_twist" and not tool:
            assert np.array_equal(new.tool_twist, old.tool_twist)
            continue
        _close(getattr(new, field), getattr(old, field))


def _closed(ws, Q, max_condition=dy.MAX_CONDITION):
    """(kin, Jc_p^-1, condition) of every sample, through the blocks."""
    parts = blocks.closed_blocks(ws, Q, True, True, max_condition, lambda rows, kin, passive: (kin, *passive))
    return parts


def test_the_errors_are_the_references(robot):
    """An opened configuration and a Type II block: the same error, at the same sample."""
    ws = dy.solver_cache(robot.mechanism)
    Q, _, _ = _states(robot, 12, seed=6)
    opened = Q.copy()
    opened[5, 8] += 1e-6
    with pytest.raises(KinematicsError, match="sample 5 does not close") as new:
        _closed(ws, opened)
    old = ref.kinematic_pass(ws, opened, True, True)
    with pytest.raises(KinematicsError) as reference:
        solver.check_closed(old["residual"])
    assert str(new.value) == str(reference.value)
    # A threshold at the median condition: the first sample above it is named, with its figure.
    cond = _closed(ws, Q)[0][2]
    threshold = float(np.median(cond))
    k = int(np.flatnonzero(cond > threshold)[0])
    with pytest.raises(SingularPoseError, match=f"sample {k}") as error:
        _closed(ws, Q, threshold)
    assert error.value.index == k
    assert error.value.condition == cond[k]


@pytest.fixture
def small_blocks(monkeypatch):
    """Blocks of 4 samples, so that a few dozen samples make several blocks."""
    monkeypatch.setattr(blocks, "BLOCK", 4)


def test_blocks_give_the_one_batch_results(robot, small_blocks):
    """11 blocks of 4 (the last of 2) and one block of 42: the same numbers, bit for bit."""
    traj, wrench = _feed(robot, 42)
    args = (robot.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, wrench)
    many = dy.inverse_dynamics_pose(*args, reactions=True)
    d, d_dot, d_ddot = many.d, many.d_dot, many.d_ddot
    many_actuated = dy.inverse_dynamics(robot.mechanism, d, d_dot, d_ddot, wrench, reactions=True)
    many_states = dy.inverse_dynamics_state(robot.mechanism, many.q, many.q_dot, many.q_ddot, wrench)
    blocks.BLOCK = 1024
    one = dy.inverse_dynamics_pose(*args, reactions=True)
    one_actuated = dy.inverse_dynamics(robot.mechanism, d, d_dot, d_ddot, wrench, reactions=True)
    one_states = dy.inverse_dynamics_state(robot.mechanism, one.q, one.q_dot, one.q_ddot, wrench)
    for a, b in ((many, one), (many_actuated, one_actuated), (many_states, one_states)):
        assert len(a) == len(b) == 42 and a.joint_names == b.joint_names
        for field in FIELDS:
            x, y = getattr(a, field), getattr(b, field)
            assert (x is None and y is None) or np.array_equal(x, y), field


def test_blocks_raise_the_one_batch_error(robot, small_blocks):
    """A later check failing in an earlier block: the blocks after it are checked first."""
    ws = dy.solver_cache(robot.mechanism)
    Q, _, _ = _states(robot, 20, seed=7)
    cond = _closed(ws, Q)
    cond = np.concatenate([part[2] for part in cond])
    threshold = float(np.median(cond))
    first_singular = int(np.flatnonzero(cond > threshold)[0])
    assert first_singular < 12
    # Type II in an early block, an open configuration in a later one: the closure comes first.
    opened = Q.copy()
    opened[17, 3] += 1e-6
    with pytest.raises(KinematicsError, match="sample 17 does not close"):
        _closed(ws, opened, threshold)
    # Without it, the first Type II sample and its condition.
    with pytest.raises(SingularPoseError, match=f"sample {first_singular}") as error:
        _closed(ws, Q, threshold)
    assert error.value.index == first_singular and error.value.condition == cond[first_singular]

    # What the work raises (a singular task map) comes after every closure and Type II check.
    def task_map_fails(rows, kin, passive):
        raise SingularPoseError("singular task map")

    with pytest.raises(KinematicsError, match="sample 17"):
        blocks.closed_blocks(ws, opened, False, False, dy.MAX_CONDITION, task_map_fails)
    # The worst-conditioned sample moved into the last block, the only one above the threshold.
    worst, best = int(np.argmax(cond)), int(np.argmin(cond))
    late = Q.copy()
    late[worst], late[17] = Q[best], Q[worst]
    threshold = 0.5 * (cond[worst] + np.max(np.delete(cond, worst)))
    with pytest.raises(SingularPoseError, match="sample 17") as error:
        blocks.closed_blocks(ws, late, False, False, threshold, task_map_fails)
    assert error.value.condition == cond[worst]
    with pytest.raises(SingularPoseError, match="singular task map"):
        blocks.closed_blocks(ws, Q, False, False, dy.MAX_CONDITION, task_map_fails)
