"""The drilling step's fifth-round changes (issue 22) against the forms they replace, bit for bit.

- ``pass_acceleration`` reads each weld's constraint data, joint and rows from a tuple built once
  (``_RateConstants.welds``) and Pinocchio's joint velocities through one wrapper: held to the
  former loop (enumerate over the pairs, a slice and a wrapper a weld), copied here.
- ``run_loop`` draws the sensor's noise for the whole run at once: numpy's Generator gives the
  draws one call each would (checked here); the loop against the reference loop of
  tests/drilling_reference.py, which draws one a step, is tests/test_shared_pass.py's (bit for bit).
"""

import numpy as np
import pinocchio as pin
import pytest
from test_shared_pass import _states

from puu_pin.kinematics import manifold
from puu_pin.kinematics.manifold import pass_acceleration, rate_pass


def _former_pass_acceleration(mechanism, q_dot, d_ddot):
    """pass_acceleration as it was before the fifth round (the weld loop's lookups each time)."""
    model, data = mechanism.model, mechanism.data
    c = manifold._rate_constants(mechanism)
    Jc = pin.getConstraintsJacobian(model, data, mechanism.constraint_models, mechanism.constraint_datas)
    n, na = c.pas.size, c.act.size
    Jx = Jc.take(c.perm, axis=1)
    Jc_a = Jx[:, n:]
    r_a = data.dJ.dot(c.signs * q_dot[:, None])
    jv = Jc.dot(q_dot)
    rhs = c.eye.copy(order="F")
    rhs[:, n : n + na] = Jc_a
    b = rhs[:, n + na]
    for k, (cm, cd) in enumerate(c.pairs):
        to_local = cd.oMc1
        row = slice(6 * k, 6 * k + 6)
        v1 = to_local.actInv(data.ov[cm.joint1_id])
        b[row] = v1.action.dot(jv[row]) - to_local.actionInverse.dot(r_a[:, k])
    b -= Jc_a.dot(d_ddot)
    _, _, x, info = manifold._gesv(Jx[:, :n], rhs, overwrite_b=True)
    if info != 0:
        return None
    inv = x[:, : n + na].ravel("K")
    k_norm2 = np.vdot(Jc, Jc) + na
    if not (k_norm2 * (inv.dot(inv) + na)) < (0.5 / manifold.TYPE_II_RATIO) ** 2:
        return None
    out = np.empty(model.nv)
    out[c.act] = d_ddot
    out[c.pas] = x[:, n + na]
    return out, Jc


@pytest.mark.parametrize("drift", [0.0, 1e-12])
def test_pass_acceleration_equals_its_former_loop(robot, drift):
    mech = robot.mechanism
    rng = np.random.default_rng(11)
    checked = 0
    for q, q_dot in _states(robot, 12, seed=5, drift=drift):
        if not rate_pass(mech, q, q_dot):
            continue
        d_ddot = rng.normal(size=3)
        new, old = pass_acceleration(mech, q_dot, d_ddot), _former_pass_acceleration(mech, q_dot, d_ddot)
        assert (new is None) == (old is None)
        if new is not None:
            checked += 1
            assert new[0].tobytes() == old[0].tobytes() and new[1].tobytes() == old[1].tobytes()
    assert checked >= 6


@pytest.mark.parametrize("seed", [0, 1, 7, 20260, 2**40 + 3])
def test_noise_drawn_at_once_is_the_draws_one_at_a_time(seed):
    one_by_one = np.random.default_rng(seed)
    singles = [one_by_one.standard_normal() for _ in range(6109)]
    assert np.random.default_rng(seed).standard_normal(6109).tolist() == singles
