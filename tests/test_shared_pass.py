"""The drilling loop's one pass a step (issue 22, fourth round) against the passes it replaces.

Each control step of ``drilling/loop.py`` runs one ``computeJointJacobiansTimeVariation`` at
(q, q_dot) (:func:`~puu_pin.kinematics.manifold.rate_pass`) and reads from it the tip's
placement and velocity (the controller's ``forwardKinematics``), the closure acceleration
(:func:`~puu_pin.kinematics.manifold.pass_acceleration`, ``fast_acceleration``'s solve) and the
Jacobians the inverse dynamics needs (``inverse_dynamics_sample(..., jacobians=...)``, which
then skips its own ``computeJointJacobians``). Held here, bit for bit: each read against its
own Pinocchio pass, on closed and drifted states; the inverse dynamics with and without the
given Jacobians, with their refusals (Type II, NaN); and the loop whose fast route is refused
at every step against the reference loop of tests/drilling_reference.py, which takes the same
checked routes.
"""

import importlib

import numpy as np
import pinocchio as pin
import pytest
from conftest import coords_kw, random_coordinates
from drilling_reference import RUN_ARRAYS, reference_loop
from test_closure_acceleration import _near_type_two

import puu_pin
from puu_pin.drilling import default_hole, simulate
from puu_pin.dynamics import inverse_dynamics_sample, solver_cache
from puu_pin.exceptions import InvalidValueError
from puu_pin.kinematics import manifold
from puu_pin.kinematics.manifold import fast_acceleration, pass_acceleration, rate_pass, velocity

LOOP = importlib.import_module("puu_pin.drilling.loop")
SIMULATE = importlib.import_module("puu_pin.drilling.simulate")
LWA = pin.LOCAL_WORLD_ALIGNED


def _states(robot, n, seed, drift):
    """(q, q_dot) closed (drift 0) or with every joint moved by about ``drift`` (the simulator's)."""
    mech = robot.mechanism
    rng = np.random.default_rng(seed)
    coords = random_coordinates(robot, n, seed=seed, span=0.8)
    out = []
    for d in robot.ik(**coords_kw(robot, coords)):
        q = manifold.configuration(mech, d) + drift * rng.normal(size=mech.model.nq)
        q_dot = velocity(mech, q, rng.normal(size=3) * 0.05) if not drift else rng.normal(size=mech.model.nv)
        out.append((q, q_dot))
    return out


def _jacobians(mech, ws, q):
    """(Jc, J_tool) by inverse_dynamics_sample's own pass, on a data of their own."""
    data = mech.model.createData()
    pin.computeJointJacobians(mech.model, data, q)
    for cm, cd in zip(ws.cms, ws.cds, strict=True):
        cm.calc(mech.model, data, cd)
    Jc = pin.getConstraintsJacobian(mech.model, data, ws.cms, ws.cds)
    return Jc, pin.getFrameJacobian(mech.model, data, ws.tool_id, LWA)


@pytest.mark.parametrize("drift", [0.0, 1e-9])
def test_one_pass_gives_the_bits_of_each_pass(robot, drift):
    mech = robot.mechanism
    ws = solver_cache(mech)
    model, data = mech.model, mech.data
    tool = mech.frame_id("drill_tip")
    closed = 0
    for q, q_dot in _states(robot, 12, seed=21, drift=drift):
        own = model.createData()
        pin.forwardKinematics(model, own, q, q_dot)
        tip = pin.updateFramePlacement(model, own, tool).translation.copy()
        tip_v = pin.getFrameVelocity(model, own, tool, LWA).linear.copy()
        expected = manifold.clearly_closed(mech, q)  # on mechanism.data too: before the pass
        ok = rate_pass(mech, q, q_dot)
        closed += ok
        assert ok == expected
        assert np.array_equal(pin.updateFramePlacement(model, data, tool).translation, tip)
        assert np.array_equal(pin.getFrameVelocity(model, data, tool, LWA).linear, tip_v)
        Jc, j_tool = _jacobians(mech, ws, q)
        assert np.array_equal(pin.getFrameJacobian(model, data, tool, LWA), j_tool)
        if ok:
            d_ddot = np.array([0.3, -0.1, 0.2])
            q_ddot, Jc_pass = pass_acceleration(mech, q_dot, d_ddot)
            assert np.array_equal(Jc_pass, Jc)
            assert np.array_equal(q_ddot, fast_acceleration(mech, q, q_dot, d_ddot))
    assert closed == (12 if drift == 0.0 else 0)  # a 1e-9 drift is not clearly closed


def test_pass_acceleration_refuses_type_two(robot_2r1t):
    mech = robot_2r1t.mechanism
    q = _near_type_two(robot_2r1t, 0.0)
    q_dot = np.zeros(mech.model.nv)
    assert rate_pass(mech, q, q_dot)  # closed: the refusal is the Type II test's
    assert pass_acceleration(mech, q_dot, np.array([0.1, 0.0, 0.0])) is None


@pytest.mark.parametrize("drift", [0.0, 1e-9])
def test_inverse_dynamics_with_given_jacobians_equals_its_own_pass(robot, drift):
    mech = robot.mechanism
    ws = solver_cache(mech)
    rng = np.random.default_rng(5)
    for q, q_dot in _states(robot, 10, seed=31, drift=drift):
        q_ddot = rng.normal(size=mech.model.nv)
        wrench = rng.normal(size=6) * [10, 10, 40, 0.1, 0.1, 0.5]
        jac = _jacobians(mech, ws, q)
        for w in (None, wrench):
            own = inverse_dynamics_sample(ws, q, q_dot, q_ddot, tool_wrench=w)
            given = inverse_dynamics_sample(ws, q, q_dot, q_ddot, tool_wrench=w, jacobians=jac)
            assert np.array_equal(given, own)
        assert np.array_equal(
            inverse_dynamics_sample(ws, q, q_dot, q_ddot, jacobians=(jac[0], None)),
            inverse_dynamics_sample(ws, q, q_dot, q_ddot),
        )


def test_inverse_dynamics_with_given_jacobians_refuses_as_its_own_pass(robot_2r1t):
    mech = robot_2r1t.mechanism
    ws = solver_cache(mech)
    q = _near_type_two(robot_2r1t, 0.0)
    zero = np.zeros(mech.model.nv)
    jac = _jacobians(mech, ws, q)
    for given in (None, jac):
        with pytest.raises(puu_pin.SingularPoseError, match="Type II"):
            inverse_dynamics_sample(ws, q, zero, zero, jacobians=given)
    q, q_dot = _states(robot_2r1t, 1, seed=3, drift=0.0)[0]
    jac = _jacobians(mech, ws, q)
    bad = np.full(6, np.nan)
    for given in (None, jac):
        with pytest.raises(InvalidValueError, match="non-finite"):
            inverse_dynamics_sample(ws, q, q_dot, zero, tool_wrench=bad, jacobians=given)
        q_ddot = zero.copy()
        q_ddot[4] = np.inf
        with pytest.raises(InvalidValueError, match="non-finite"):
            inverse_dynamics_sample(ws, q, q_dot, q_ddot, jacobians=given)


@pytest.mark.parametrize("refuse", ["rate_pass", "pass_acceleration"])
def test_loop_whose_fast_route_is_refused_equals_the_reference(robot_2r1t, monkeypatch, refuse):
    # every step on the checked routes (an open weld, or near Type II): the reference's very
    # operations, so its bits (the fast route itself: tests/test_drilling_fast.py)
    entry, target = default_hole(robot_2r1t.design)
    kw = {"rate_hz": 500.0, "standoff": 0.2e-3, "max_overtravel": 0.5e-3, "heat": False}
    calls = []
    if refuse == "rate_pass":

        def refused(mech, q, q_dot):
            calls.append(1)
            rate_pass(mech, q, q_dot)  # the pass the tip is read from
            return False
    else:

        def refused(mech, q_dot, d_ddot):
            calls.append(1)
            return None

    monkeypatch.setattr(LOOP, refuse, refused)
    fast = simulate(robot_2r1t, entry, target, **kw)
    assert len(calls) == fast.t.size
    monkeypatch.setattr(SIMULATE, "run_loop", reference_loop)
    ref = simulate(robot_2r1t, entry, target, **kw)
    for name in RUN_ARRAYS:
        assert np.array_equal(getattr(fast, name), getattr(ref, name)), name
    assert fast.detected_time == ref.detected_time and fast.stop_time == ref.stop_time
