"""Full Pinocchio configurations of the closed loop: q, q_dot and q_ddot from the actuators.

q comes in closed form from the pose: each leg's passive angles follow from its leg direction
and the platform orientation (the ``joint_angles`` of :func:`puu_pin.kinematics.inverse.solve`).
Velocities and accelerations solve the closure exactly with Pinocchio's constraint Jacobian Jc
(12 x 15) and the actuator selection S (3 x 15):

    [Jc; S] q_dot = [0; d_dot],      [Jc; S] q_ddot = [-drift; d_ddot],

where drift = (a_1 - 1X2 a_2) at q_ddot = 0 is the relative spatial acceleration of the welded
frames (LOCAL frame of frame 1), the same convention as Pinocchio's Jc = J1 - 1X2 J2.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgesv as _gesv

from puu_pin.description import Mechanism, constraint_jacobian
from puu_pin.exceptions import KinematicsError, SingularPoseError
from puu_pin.kinematics.forward import FLOAT, check_actuators, compiled_pose, fk, fk_single_with_angles
from puu_pin.kinematics.inverse import solve
from puu_pin.kinematics.nominal_only import require_nominal
from puu_pin.kinematics.pose import Pose

CLOSURE_TOLERANCE = 1e-10
"""A configuration counts as closed when every weld's log6 residual is below this."""


def configuration_from_pose(mechanism: Mechanism, pose: Pose, d: np.ndarray) -> np.ndarray:
    """Q (N, nq) of closed poses (valid poses, their actuator displacements d (N, 3)).

    Raises:
        AsBuiltUnsupportedError: For an as-built mechanism (the closed-form angles would not close
            it; its kinematic model's ``configuration`` does).
    """
    require_nominal(mechanism.design, "configuration_from_pose", "configuration")
    return nominal_angles(mechanism, pose, d)


def nominal_angles(mechanism: Mechanism, pose: Pose, d: np.ndarray) -> np.ndarray:
    """Q (N, nq): the nominal closed-form joint angles at ``pose`` with d on the actuators.

    For a nominal mechanism this is :func:`configuration_from_pose`; for an as-built one it is
    the seed of its closure Newton (not closed: within the deviations of it).
    """
    design = mechanism.design.nominal
    coords = np.atleast_2d(pose.coordinates(design.coordinates))
    d = np.atleast_2d(d)
    result = solve(
        design,
        check_limits=False,
        with_angles=True,
        **{n: coords[:, k] for k, n in enumerate(design.coordinates)},
    )
    q = np.zeros((coords.shape[0], mechanism.model.nq))
    leg_q = mechanism.leg_q
    for leg in range(3):
        q[:, leg_q[leg, 0]] = d[:, leg]
        q[:, leg_q[leg, 1:]] = result.joint_angles[:, leg, :]
    return q


def configuration(
    mechanism: Mechanism,
    d: np.ndarray,
    seed: Pose | np.ndarray | None = None,
    verify: bool = True,
    on_failure: str = "raise",
) -> np.ndarray:
    """Full configuration q (nq,) or (N, nq) of the closed pose with actuator displacements d.

    Args:
        mechanism: The Pinocchio model.
        d: (3,) or (N, 3) actuator displacements [m].
        seed: FK seed pose (continuity along a trajectory).
        verify: Check every closure residual (log6 of each weld) < 1e-10 with Pinocchio.
        on_failure: ``"raise"`` or ``"nan"`` (NaN rows for failing poses).

    Raises:
        UnreachablePoseError, KinematicsError: As :func:`puu_pin.kinematics.forward.fk`; KinematicsError also
            when a verified configuration does not close.
        AsBuiltUnsupportedError: An as-built mechanism (use its kinematic model's ``configuration``).
    """
    require_nominal(mechanism.design, "configuration", "configuration")
    if seed is None and type(d) is np.ndarray and d.shape == (3,) and d.dtype == FLOAT:
        q = np.empty(mechanism.model.nq)
        if (
            on_failure in ("raise", "nan")
            and compiled_pose(mechanism.design, d, mechanism.leg_q, q) is not None
        ):
            if verify:
                _verify_closed(mechanism, q, d)
            return q
    scalar = np.ndim(d) == 1
    dd = check_actuators(mechanism.design, d)
    if scalar:
        return _configuration_single(mechanism, dd[0], seed, verify, on_failure)
    pose = fk(mechanism.design, dd, seed=seed, on_failure=on_failure)
    mask = np.atleast_1d(pose.mask)
    q = np.full((dd.shape[0], mechanism.model.nq), np.nan)
    good = np.flatnonzero(mask)
    if good.size:
        q[good] = configuration_from_pose(mechanism, _take(pose, good, scalar), dd[good])
    if verify:
        for k in good:
            _verify_closed(mechanism, q[k], dd[k])
    return q


def _verify_closed(mechanism: Mechanism, q: np.ndarray, d: np.ndarray) -> None:
    if clearly_closed(mechanism, q):
        return
    res = closure_error(mechanism, q)
    if not res < CLOSURE_TOLERANCE:
        raise KinematicsError(
            f"configuration for d = {d.tolist()} m does not close: residual {res:.3g}",
            residual=res,
            input=d.copy(),
        )


def _closure_pairs(mechanism: Mechanism) -> tuple:
    """The (constraint model, constraint data) of each closure as a Python tuple, cached on the mechanism.

    Iterating Pinocchio's std::vector wrappers costs about 5 us a call; a tuple, nothing.
    """
    cached = mechanism.__dict__.get("_closure_pairs")
    if cached is None or cached[0] is not mechanism.constraint_datas:
        cms, cds = mechanism.constraint_models, mechanism.constraint_datas
        cached = (cds, tuple((cms[k], cds[k]) for k in range(len(cms))))
        mechanism.__dict__["_closure_pairs"] = cached
    return cached[1]


TYPE_II_RATIO = 1e-9
"""Type II test of the closure rates: smallest over largest singular value of [Jc; S] below this."""

IDENTITY_PRECISION = 0.5 * CLOSURE_TOLERANCE
"""Precision of :func:`clearly_closed`'s test: half the tolerance, so it only ever accepts."""


def clearly_closed(mechanism: Mechanism, q: np.ndarray) -> bool:
    """Whether every weld of q is closed well within :data:`CLOSURE_TOLERANCE` (a sufficient test).

    ``c1Mc2.isIdentity(t)`` (Eigen's: every off-diagonal entry of R and every entry of p at most
    t, each diagonal entry within t of 1), with t half the tolerance, implies a log6 residual
    below the tolerance: the angular part of log6 is theta * axis, whose components exceed the
    off-diagonal differences (R - R^T) / 2 = sin(theta) axis by the factor theta / sin(theta)
    (1 + 1e-20 here), and the linear part differs from p by about theta |p| (1e-20 m). So True
    is the answer of :func:`closure_error` < tolerance; False (open, NaN, or within a factor 2
    of the tolerance) leaves the decision to :func:`closure_error`. It costs 4 us against 11.
    """
    model, data = mechanism.model, mechanism.data
    pin.forwardKinematics(model, data, q)
    for cm, cd in _closure_pairs(mechanism):
        cm.calc(model, data, cd)
        if not cd.c1Mc2.isIdentity(IDENTITY_PRECISION):
            return False
    return True


def closure_error(mechanism: Mechanism, q: np.ndarray) -> float:
    """Max |closure_residual(mechanism, q)|: the largest log6 component of either weld.

    The same number without stacking arrays (a few microseconds instead of twelve).
    """
    model, data = mechanism.model, mechanism.data
    pin.forwardKinematics(model, data, q)
    worst = 0.0
    for cm, cd in _closure_pairs(mechanism):
        cm.calc(model, data, cd)
        err = abs(pin.log6(cd.c1Mc2).vector).max()
        if not err <= worst:  # NaN propagates, as in np.max
            worst = err
    return float(worst)


def _configuration_single(
    mechanism: Mechanism, d: np.ndarray, seed, verify: bool, on_failure: str
) -> np.ndarray:
    design = mechanism.design
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan'; got {on_failure!r}")
    pose, angles = fk_single_with_angles(design, d, seed, on_failure, True)
    q = np.full(mechanism.model.nq, np.nan)
    if not pose.mask:
        return q
    leg_q = mechanism.leg_q
    for leg in range(3):
        q[leg_q[leg, 0]] = d[leg]
        q[leg_q[leg, 1:]] = angles[leg]
    if verify:
        _verify_closed(mechanism, q, d)
    return q


def _take(pose: Pose, idx: np.ndarray, scalar: bool) -> Pose:
    if scalar:
        return Pose(*(np.atleast_1d(getattr(pose, f)) for f in ("x", "y", "z", "alpha", "beta", "gamma")))
    return pose[idx]


def _selection(mechanism: Mechanism) -> np.ndarray:
    S = np.zeros((3, mechanism.model.nv))
    S[np.arange(3), mechanism.actuated_v] = 1.0
    return S


def _closure_matrix(mechanism: Mechanism, q: np.ndarray) -> np.ndarray:
    K = np.vstack([constraint_jacobian(mechanism, q), _selection(mechanism)])
    sigma = np.linalg.svd(K, compute_uv=False)
    if sigma[-1] < TYPE_II_RATIO * sigma[0]:
        raise SingularPoseError(
            f"the actuators do not fix the motion at this configuration (Type II singularity): "
            f"smallest singular value of [Jc; S] is {sigma[-1]:.3g} (relative {sigma[-1] / sigma[0]:.3g})"
        )
    return K


def velocity(mechanism: Mechanism, q: np.ndarray, d_dot: np.ndarray) -> np.ndarray:
    """q_dot (nv,) on the constraint manifold at a closed q, for actuator rates d_dot [m/s]."""
    K = _closure_matrix(mechanism, q)
    rhs = np.concatenate([np.zeros(12), np.asarray(d_dot, dtype=float)])
    return np.linalg.solve(K, rhs)


def closure_drift(mechanism: Mechanism, q: np.ndarray, q_dot: np.ndarray) -> np.ndarray:
    """Relative spatial acceleration (12,) of the welded frames at q_ddot = 0 (LOCAL of frame 1)."""
    model, data = mechanism.model, mechanism.data
    pin.forwardKinematics(model, data, q, q_dot, np.zeros(model.nv))
    out = []
    for cm, cd in zip(mechanism.constraint_models, mechanism.constraint_datas, strict=True):
        cm.calc(model, data, cd)
        a1 = cm.joint1_placement.actInv(data.a[cm.joint1_id])
        a2 = cm.joint2_placement.actInv(data.a[cm.joint2_id])
        v1 = cm.joint1_placement.actInv(data.v[cm.joint1_id])
        v2 = cm.joint2_placement.actInv(data.v[cm.joint2_id])
        # d/dt (v1 - X v2) = a1 - X a2 + (v1 - X v2) x (X v2); the last term vanishes on the
        # manifold but is kept so the drift is exact for any q_dot.
        x_v2 = cd.c1Mc2.act(v2)
        out.append((a1 - cd.c1Mc2.act(a2) + (v1 - x_v2).cross(x_v2)).vector)
    return np.concatenate(out)


def acceleration(mechanism: Mechanism, q: np.ndarray, q_dot: np.ndarray, d_ddot: np.ndarray) -> np.ndarray:
    """q_ddot (nv,) on the constraint manifold for actuator accelerations d_ddot [m/s^2].

    The fast route (:func:`fast_acceleration`: the drift from one Jacobian time variation, a
    12 x 12 solve) where the pose is clearly closed and clearly
    far from Type II; :func:`checked_acceleration` (which raises the typed errors) otherwise.

    Raises:
        SingularPoseError: At a Type II singularity (from the checked route).
    """
    out = fast_acceleration(mechanism, q, q_dot, d_ddot)
    return checked_acceleration(mechanism, q, q_dot, d_ddot) if out is None else out


def checked_acceleration(
    mechanism: Mechanism, q: np.ndarray, q_dot: np.ndarray, d_ddot: np.ndarray
) -> np.ndarray:
    """:func:`acceleration` by the checked route: the SVD rank test of [Jc; S], the drift from joint motions.

    Raises:
        SingularPoseError: The smallest singular value of [Jc; S] below 1e-9 of the largest.
    """
    K = _closure_matrix(mechanism, q)
    rhs = np.concatenate([-closure_drift(mechanism, q, q_dot), np.asarray(d_ddot, dtype=float)])
    return np.linalg.solve(K, rhs)


@dataclass(frozen=True)
class _RateConstants:
    """What :func:`fast_acceleration` needs of a mechanism, built once (cached on it)."""

    datas: Any  # the constraint datas these were built for (a new list invalidates them)
    pairs: tuple  # ((cm, cd), ...) as Python objects
    signs: np.ndarray  # (nv, n_welds): +1 on the columns of joint 1's support only, -1 on joint 2's
    act: np.ndarray
    pas: np.ndarray
    perm: np.ndarray  # pas, then act
    eye: np.ndarray  # (n_pas, n_pas + n_act + 1), Fortran order: the identity, then room for [Jc_a, b]
    welds: tuple  # ((cd, joint 1, its rows of Jc, its column of r_a), ...): pass_acceleration's loop


def _rate_constants(mechanism: Mechanism) -> _RateConstants:
    cached = mechanism.__dict__.get("_rate_constants")
    if cached is not None and cached.datas is mechanism.constraint_datas:
        return cached
    model = mechanism.model
    pairs = _closure_pairs(mechanism)
    signs = np.zeros((model.nv, len(pairs)))
    for c, (cm, _) in enumerate(pairs):
        for joint, sign in ((cm.joint1_id, 1.0), (cm.joint2_id, -1.0)):
            for j in model.supports[joint]:
                idx, nv = model.joints[j].idx_v, model.joints[j].nv
                signs[idx : idx + nv, c] += sign  # a common support cancels to 0
    act = np.asarray(mechanism.actuated_v)
    pas = np.setdiff1d(np.arange(model.nv), act)
    n = pas.size
    cached = _RateConstants(
        mechanism.constraint_datas,
        pairs,
        signs,
        act,
        pas,
        np.concatenate([pas, act]),
        np.asfortranarray(np.eye(n, n + act.size + 1)),
        tuple((cd, cm.joint1_id, slice(6 * k, 6 * k + 6), k) for k, (cm, cd) in enumerate(pairs)),
    )
    mechanism.__dict__["_rate_constants"] = cached
    return cached


def fast_acceleration(
    mechanism: Mechanism, q: np.ndarray, q_dot: np.ndarray, d_ddot: np.ndarray
) -> np.ndarray | None:
    """:func:`acceleration` from one Jacobian time variation, or None where the checked route must answer.

    The same equations as :func:`checked_acceleration`, another route to them:

    - the drift of each weld from Pinocchio's world Jacobian time variation dJ at (q, q_dot):
      with s the signs of the columns of J1 - J2 (joint 1's support +1, joint 2's -1), the
      world spatial velocities of the two bodies differ by r_v = J s q_dot and, at q_ddot = 0,
      their rates by r_a = dJ s q_dot; frame 1 sees r_v as Jc q_dot = 1X0 r_v, whose rate is
      1X0 (r_a - v1 x r_v) (v1: joint 1's world spatial velocity; d/dt 1X0 = -1X0 (v1 x)).
      So drift = 1X0 r_a - v1_local x (Jc q_dot), exact for any q_dot (the last term vanishes
      on the closure), and a1 - X a2 + (v1 - X v2) x X v2 of :func:`closure_drift`;
    - q_ddot_a = d_ddot and Jc_p q_ddot_p = -(drift + Jc_a d_ddot), one LU of Jc_p (LAPACK
      gesv), which also gives Jc_p^-1 for the Type II test.

    None (the checked route answers, or raises) where a weld is not clearly closed
    (:func:`clearly_closed`'s test), the solve fails, or the Type II test does not clearly
    pass: sigma_max <= |K|_F and 1 / sigma_min = |K^-1|_2 <= |K^-1|_F for K = [Jc; S], whose
    inverse is [[P, -P Jc_a], [0, I]] (P = Jc_p^-1, the actuated columns last); so
    |K|_F |K^-1|_F < 0.5 / TYPE_II_RATIO implies the checked route's sigma_min / sigma_max >
    2 TYPE_II_RATIO (the factor 2 covers the rounding of P).
    """
    model = mechanism.model
    c = _rate_constants(mechanism)
    if not (_is_vector(q, model.nq) and _is_vector(q_dot, model.nv) and _is_vector(d_ddot, c.act.size)):
        return None  # lists, other shapes or types: the checked route's conversions and errors
    if not rate_pass(mechanism, q, q_dot):
        return None
    out = pass_acceleration(mechanism, q_dot, d_ddot)
    return None if out is None else out[0]


def rate_pass(mechanism: Mechanism, q: np.ndarray, q_dot: np.ndarray) -> bool:
    """One ``computeJointJacobiansTimeVariation`` at (q, q_dot) on ``mechanism.data``; q clearly closed?

    The pass leaves in ``mechanism.data`` the forward kinematics (joint placements and velocities:
    the same bits as ``forwardKinematics(q, q_dot)``), the joint Jacobians J (the same bits as
    ``computeJointJacobians(q)``) and their time variation dJ, and each weld's constraint data.
    A caller that needs the tip's placement or velocity, the closure acceleration
    (:func:`pass_acceleration`) and the closure Jacobian at one state reads them all from this
    one pass. q (nq,) and q_dot (nv,) float arrays (not checked: :func:`fast_acceleration` checks).

    Returns:
        True where every weld passes :func:`clearly_closed`'s test, False otherwise (then the
        checked route must answer).
    """
    model, data = mechanism.model, mechanism.data
    pin.computeJointJacobiansTimeVariation(model, data, q, q_dot)
    for cm, cd in _rate_constants(mechanism).pairs:
        cm.calc(model, data, cd)
        if not cd.c1Mc2.isIdentity(IDENTITY_PRECISION):
            return False
    return True


def pass_acceleration(
    mechanism: Mechanism, q_dot: np.ndarray, d_ddot: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """(q_ddot (nv,), Jc (12, nv)) from the :func:`rate_pass` that returned True at (q, q_dot), or None.

    :func:`fast_acceleration`'s solve (see there), reading the pass left in ``mechanism.data``;
    Jc is Pinocchio's closure Jacobian at q (LOCAL frame of each weld's frame 1), the same bits
    as ``getConstraintsJacobian`` after ``computeJointJacobians(q)``. None where the solve fails or
    the Type II test does not clearly pass (the checked route answers or raises).
    """
    model, data = mechanism.model, mechanism.data
    c = _rate_constants(mechanism)
    Jc = pin.getConstraintsJacobian(model, data, mechanism.constraint_models, mechanism.constraint_datas)
    n, na = c.pas.size, c.act.size
    Jx = Jc.take(c.perm, axis=1)  # [Jc_p, Jc_a]
    Jc_a = Jx[:, n:]
    # ndarray.dot, not @: on these small arrays matmul's dispatch costs 3x the product
    r_a = data.dJ.dot(c.signs * q_dot[:, None])  # (6, n_welds)
    jv = Jc.dot(q_dot)
    # the right-hand sides [I, Jc_a, -(drift + Jc_a d_ddot)]: the solve gives [P, P Jc_a, q_ddot_p]
    rhs = c.eye.copy(order="F")
    rhs[:, n : n + na] = Jc_a
    b = rhs[:, n + na]
    ov = data.ov  # one wrapper of Pinocchio's std::vector for both welds
    for cd, joint1, row, k in c.welds:
        to_local = cd.oMc1
        v1 = to_local.actInv(ov[joint1])
        b[row] = v1.action.dot(jv[row]) - to_local.actionInverse.dot(r_a[:, k])  # -drift
    b -= Jc_a.dot(d_ddot)
    _, _, x, info = _gesv(Jx[:, :n], rhs, overwrite_b=True)
    if info != 0:
        return None
    inv = x[:, : n + na].ravel("K")  # P and P Jc_a (gesv's x is Fortran-ordered: a view)
    k_norm2 = np.vdot(Jc, Jc) + na
    if not (k_norm2 * (inv.dot(inv) + na)) < (0.5 / TYPE_II_RATIO) ** 2:
        return None
    out = np.empty(model.nv)
    out[c.act] = d_ddot
    out[c.pas] = x[:, n + na]
    return out, Jc


def _is_vector(a: Any, n: int) -> bool:
    return type(a) is np.ndarray and a.shape == (n,) and a.dtype == _FLOAT


_FLOAT = np.dtype(float)


def checked_rates(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float array of the actuators' ``shape``, finite (rates [m/s], [m/s^2]).

    Raises:
        ValueError: Naming ``name``, for another shape or a non-finite entry.
    """
    a = np.asarray(value, dtype=float)
    if a.shape != shape:
        raise ValueError(f"{name} must have the shape of d, {shape}; got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite; got {a.tolist()}")
    return a


def manifold_states(
    mechanism: Mechanism, d: np.ndarray, d_dot: np.ndarray, d_ddot: np.ndarray | None = None
) -> tuple[np.ndarray, ...]:
    """(q, q_dot[, q_ddot]) on the constraint manifold for d, d_dot[, d_ddot] of shape (3,) or (N, 3).

    Raises:
        ValueError: Shapes that differ from d's, NaN or inf.
        UnreachablePoseError, KinematicsError: As :func:`configuration`.
        SingularPoseError: Where the actuators do not fix the motion, naming the sample.
        AsBuiltUnsupportedError: An as-built mechanism (use its kinematic model's ``states``).
    """
    require_nominal(mechanism.design, "manifold_states", "states")
    shape = np.shape(d)
    d_dot = checked_rates("d_dot", d_dot, shape)
    d_ddot = None if d_ddot is None else checked_rates("d_ddot", d_ddot, shape)
    q = configuration(mechanism, d)
    if len(shape) == 1:
        q_dot = velocity(mechanism, q, d_dot)
        if d_ddot is None:
            return q, q_dot
        return q, q_dot, acceleration(mechanism, q, q_dot, d_ddot)
    q_dot = np.empty_like(q)
    q_ddot = None if d_ddot is None else np.empty_like(q)
    for k in range(shape[0]):
        try:
            q_dot[k] = velocity(mechanism, q[k], d_dot[k])
            if q_ddot is not None:
                q_ddot[k] = acceleration(mechanism, q[k], q_dot[k], d_ddot[k])
        except SingularPoseError as error:
            raise SingularPoseError(f"sample {k}: {error}") from error
    return (q, q_dot) if q_ddot is None else (q, q_dot, q_ddot)
