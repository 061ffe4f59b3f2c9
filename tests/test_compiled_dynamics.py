"""The one-sample inverse dynamics (the closed-form leg motion kernel) against the batched route."""

from __future__ import annotations

import numpy as np
import pytest

import puu_pin
from puu_pin import dynamics
from puu_pin.dynamics import one_sample, sample_forces
from puu_pin.exceptions import KinematicsError, SingularPoseError, UnreachablePoseError


def _outcome(call):
    try:
        return call(), None
    except (UnreachablePoseError, KinematicsError, SingularPoseError, ValueError) as error:
        return None, (type(error), str(error))


@pytest.fixture(scope="module", params=["2R1T", "3T"])
def robot(request):
    return puu_pin.load(mobility=request.param)


@pytest.mark.parametrize("tool", [False, True])
def test_one_sample_is_the_batched_route(robot, tool):
    """Random states in and beyond the stroke: same forces to 1e-12 relative, same errors."""
    rng = np.random.default_rng(9)
    stroke = robot.design.stroke
    done = failed = 0
    for _ in range(120):
        d = rng.uniform(-1.2 * stroke, 1.2 * stroke, 3)
        d_dot, d_ddot = rng.normal(0.0, 0.05, 3), rng.normal(0.0, 2.0, 3)
        w = np.r_[rng.normal(0.0, 20.0, 3), rng.normal(0.0, 0.5, 3)] if tool else None
        fast, error = _outcome(lambda: robot.inverse_dynamics(d, d_dot, d_ddot, tool_wrench=w))  # noqa: B023
        ref, ref_error = _outcome(
            lambda: dynamics.inverse_dynamics(robot.mechanism, d, d_dot, d_ddot, w).force[0]  # noqa: B023
        )
        assert error == ref_error
        if error is not None:
            failed += 1
            continue
        done += 1
        assert fast.shape == (3,)
        np.testing.assert_allclose(fast, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    assert done > 15 and failed > 5


def test_against_pinocchio_constraint_dynamics(robot):
    """Independent route: the forces, applied in pin.constraintDynamics, give back d_ddot."""
    import pinocchio as pin

    mech = robot.mechanism
    d, d_dot, d_ddot = (
        np.array([0.004, -0.006, 0.002]),
        np.array([0.02, -0.01, 0.03]),
        np.array([0.5, -0.2, 0.1]),
    )
    f = robot.inverse_dynamics(d, d_dot, d_ddot)
    q, q_dot = robot.configuration_velocity(d, d_dot)
    model = mech.model
    data, cds = mech.new_datas()
    pin.initConstraintDynamics(model, data, mech.constraint_models, cds)
    tau = np.zeros(model.nv)
    tau[mech.actuated_v] = f
    settings = pin.ProximalSettings(1e-14, 0.0, 1)
    a = pin.constraintDynamics(model, data, q, q_dot, tau, mech.constraint_models, cds, settings)
    np.testing.assert_allclose(a[mech.actuated_v], d_ddot, rtol=1e-6, atol=1e-8)


def test_forward_dynamics_of_the_forces_gives_back_d_ddot(robot):
    """f from the kernel, applied in pin.constraintDynamics (exact KKT, mu = 0): d_ddot to 1e-9."""
    import pinocchio as pin

    mech = robot.mechanism
    model = mech.model
    data, cds = mech.new_datas()
    pin.initConstraintDynamics(model, data, mech.constraint_models, cds)
    settings = pin.ProximalSettings(1e-14, 0.0, 1)
    done = 0
    for d, d_dot, d_ddot, _ in _random_states(robot, 30, 11):
        f = sample_forces(mech, d, d_dot, d_ddot)
        if f is None:
            continue
        q, q_dot = robot.configuration_velocity(d, d_dot)
        tau = np.zeros(model.nv)
        tau[mech.actuated_v] = f
        a = pin.constraintDynamics(model, data, q, q_dot, tau, mech.constraint_models, cds, settings)
        np.testing.assert_allclose(a[mech.actuated_v], d_ddot, rtol=0, atol=1e-9 * np.abs(d_ddot).max())
        done += 1
    assert done >= 8


def _random_states(robot, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        d = rng.uniform(-0.6, 0.6, 3) * robot.design.stroke
        yield d, rng.normal(0.0, 0.05, 3), rng.normal(0.0, 2.0, 3), None


def test_the_kernels_hand_back_what_they_cannot_answer():
    robot = puu_pin.load()
    mech = robot.mechanism
    d, d_dot, d_ddot = (
        np.array([0.01, -0.005, 0.003]),
        np.array([0.02, -0.01, 0.03]),
        np.array([0.5, -0.2, 0.1]),
    )
    assert sample_forces(mech, d, d_dot, d_ddot) is not None
    assert sample_forces(mech, d, d_dot, d_ddot, max_condition=1.0) is None  # "Type II": batched route
    with pytest.raises(SingularPoseError):
        dynamics.inverse_dynamics(mech, d, d_dot, d_ddot, max_condition=1.0)
    assert sample_forces(mech, d, np.array([0.0, np.nan, 0.0]), d_ddot) is None
    assert sample_forces(mech, d.tolist(), d_dot, d_ddot) is None
    assert sample_forces(mech, np.array([1.0, 0.0, 0.0]), d_dot, d_ddot) is None  # beyond the stroke
    assert sample_forces(mech, d, d_dot, d_ddot, np.full(6, np.inf)) is None
    as_built = puu_pin.load(deviations={"leg_1.base": [1e-4, 0.0, 0.0]})
    assert sample_forces(as_built.mechanism, d, d_dot, d_ddot) is None
    np.testing.assert_allclose(
        as_built.inverse_dynamics(d, d_dot, d_ddot),
        dynamics.inverse_dynamics(as_built.mechanism, d, d_dot, d_ddot).force[0],
        rtol=1e-12,
    )


def test_an_open_weld_takes_the_batched_route(monkeypatch):
    """A weld the kernel does not find closed to the precision is the batched route's.

    (The kernel's weld test is Pinocchio's c1Mc2 test: tests/test_compiled_motion.py.)
    """
    from puu_pin.kinematics import compiled_motion

    robot = puu_pin.load()
    mech = robot.mechanism
    d, d_dot, d_ddot = np.array([0.01, -0.005, 0.003]), np.zeros(3), np.zeros(3)
    assert sample_forces(mech, d, d_dot, d_ddot) is not None
    w = one_sample._workspace(mech, dynamics.MAX_CONDITION)
    p = w.p.copy()
    p[compiled_motion.P_SETTINGS + 4] = 0.0  # no weld is closed to 0: every one is "open"
    monkeypatch.setattr(w, "p", p)
    assert sample_forces(mech, d, d_dot, d_ddot) is None
    np.testing.assert_allclose(
        robot.inverse_dynamics(d, d_dot, d_ddot),
        dynamics.inverse_dynamics(mech, d, d_dot, d_ddot).force[0],
        rtol=1e-12,
    )


def test_the_kernel_rates_are_the_batched_routes():
    """The kernel's q_dot and q_ddot (closed form) against the batched route's (Pinocchio's closure)."""
    robot = puu_pin.load()
    mech = robot.mechanism
    rng = np.random.default_rng(2)
    done = 0
    for _ in range(40):
        d = rng.uniform(-0.5, 0.5, 3) * robot.design.stroke
        d_dot, d_ddot = rng.normal(0.0, 0.1, 3), rng.normal(0.0, 2.0, 3)
        try:
            ref = dynamics.inverse_dynamics(mech, d, d_dot, d_ddot)
        except (UnreachablePoseError, KinematicsError):
            continue
        assert sample_forces(mech, d, d_dot, d_ddot) is not None
        w = one_sample._workspace(mech, dynamics.MAX_CONDITION)
        np.testing.assert_allclose(w.v, ref.q_dot[0], rtol=0, atol=1e-13 * np.abs(ref.q_dot).max())
        np.testing.assert_allclose(w.a, ref.q_ddot[0], rtol=0, atol=1e-12 * np.abs(ref.q_ddot).max())
        done += 1
    assert done > 15


@pytest.mark.parametrize(
    "args, match",
    [
        ((np.array([0.0, np.nan, 0.0]), np.zeros(3), np.zeros(3)), "d must be finite"),
        ((np.zeros(3), np.array([0.0, np.inf, 0.0]), np.zeros(3)), "d_dot must be finite"),
        ((np.zeros(3), np.zeros(3), np.zeros(4)), "d_ddot must have shape"),
        ((np.zeros(3), np.zeros((2, 3)), np.zeros(3)), "d_dot has 2 samples"),
    ],
)
def test_bad_input_keeps_its_typed_errors(args, match):
    robot = puu_pin.load()
    with pytest.raises(ValueError, match=match):
        robot.inverse_dynamics(*args)


def test_batches_and_details_keep_the_batched_route():
    robot = puu_pin.load()
    d, d_dot, d_ddot = (
        np.array([0.01, -0.005, 0.003]),
        np.array([0.02, -0.01, 0.03]),
        np.array([0.5, -0.2, 0.1]),
    )
    one = robot.inverse_dynamics(d, d_dot, d_ddot)
    detailed = robot.inverse_dynamics(d, d_dot, d_ddot, details=True)
    np.testing.assert_allclose(detailed.force[0], one, rtol=1e-12, atol=1e-12)
    batch = robot.inverse_dynamics(np.stack([d, d]), np.stack([d_dot, d_dot]), np.stack([d_ddot, d_ddot]))
    np.testing.assert_allclose(batch, np.stack([one, one]), rtol=1e-12, atol=1e-12)


def test_the_batched_passive_inverse_names_its_singular_sample():
    from puu_pin.dynamics import solver

    robot = puu_pin.load()
    ws = dynamics.solver_cache(robot.mechanism)
    rng = np.random.default_rng(8)
    d = rng.uniform(-0.3, 0.3, (40, 3)) * robot.design.stroke
    d = d[robot.fk(d, on_failure="nan").mask]
    Q = robot.configuration(d)
    kin = solver.kinematic_pass(ws, Q, platform=False, tool=False)
    Jc = kin["Jc"].copy()
    Jc[3] = 0.0  # a singular block at sample 3
    with pytest.raises(SingularPoseError, match="at sample 3") as error:
        solver.passive_inverse(ws, Jc, 1e8)
    assert error.value.index == 3 and error.value.condition == np.inf
