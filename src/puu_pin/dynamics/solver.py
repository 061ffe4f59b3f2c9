"""The inverse-dynamics solver of a mechanism: its constant parts, cached, and the batched passes.

:func:`solver_cache` builds, once per mechanism, what every call needs (its own Pinocchio data
and a pool of one model for Pinocchio's batched RNEA, the closure geometry, the actuated and
passive columns, the row scaling of the closure block). Two passes over the N samples are the
only Python loops of the inverse dynamics; all that follows them is batched numpy, and the RNEA
is one Pinocchio call for all the samples:

- :func:`kinematic_pass`: Pinocchio's world joint Jacobian ``data.J`` at q (one
  ``computeJointJacobians`` a sample), the welds' closure (``calc`` and ``c1Mc2.isIdentity``) and
  the placement oMc1 of the first weld's frame 1; from them, batched, the closure Jacobian Jc
  and the ``platform`` and ``drill_tip`` frame Jacobians (:func:`frame_jacobians`);
- :func:`motion_pass`: Pinocchio's world Jacobian time variation ``data.dJ`` at (q, q_dot), from
  which :func:`closure_drift` and :func:`platform_motion` take the q_ddot = 0 accelerations;
- :func:`passive_inverse`: the inverse of the passive closure block Jc_p and its Type II
  conditioning, the one 12 x 12 inverse that serves velocities, accelerations and multipliers;
- :func:`rnea_pass`: tau = rnea(q, q_dot, q_ddot), ``pin.rneaInParallel`` on one thread.

Every weld's frame 1 and both task frames are on one joint, the platform (the tip of leg 1;
:func:`solver_cache` checks it), so one placement a sample, oMc1 of weld 0, places them all by
constant offsets. Pinocchio's Jc of a 6D weld in the LOCAL frame of frame 1 is the world
velocity difference of its two bodies, (J1 - J2) q_dot, seen from frame 1: X (J * signs), with
X the world-to-LOCAL motion transform of oMc1 and the columns of J1 - J2 the weld's
:func:`weld_signs`. Its rate at q_ddot = 0 is the closure drift, X (dJ * signs) q_dot (the
world velocities of the two bodies are equal on the closure, so no velocity product is left);
on the closure this is :func:`puu_pin.kinematics.manifold.closure_drift` (a1 - X a2 + (v1 - X
v2) x X v2, from the joint motions; its last term is zero there), the reference the tests hold
it to. A frame Jacobian in LOCAL_WORLD_ALIGNED is the world Jacobian's supporting columns with
their linear rows moved to the frame's origin. tests/solver_reference.py keeps the route of one
Pinocchio call per quantity and sample (``getConstraintsJacobian``, ``getFrameJacobian``,
``getFrameJacobianTimeVariation``, ``rnea``), which the tests hold this one to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from puu_pin.description import PLATFORM_FRAME, TOOL_FRAME, Mechanism
from puu_pin.dynamics.spatial import mv
from puu_pin.exceptions import InvalidValueError, KinematicsError, SingularPoseError
from puu_pin.kinematics import CLOSURE_TOLERANCE, IDENTITY_PRECISION
from puu_pin.kinematics.vectors import cross, skew

MAX_CONDITION = 1e8
"""Largest accepted 1-norm condition number of the scaled passive closure block Jc_p.

Measured at home with the default design: 39 (2R1T) and 313 (3T). It grows like the inverse
distance to a Type II singularity, and the actuator forces with it."""

RNEA_THREADS = 1
"""Threads of the batched RNEA (``pin.rneaInParallel``): one, so a call never takes a core that
another job of the machine holds; its pool has one model and data."""

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass
class SolverCache:
    """The constant parts of the inverse dynamics of one mechanism, with its own Pinocchio data."""

    model: pin.Model
    data: pin.Data
    cms: pin.StdVec_RigidConstraintModel
    cds: pin.StdVec_RigidConstraintData
    act: np.ndarray
    pas: np.ndarray
    row_scale: np.ndarray
    tool_id: int
    platform_id: int
    joints1: tuple[int, ...]
    joints2: tuple[int, ...]
    weld_signs: np.ndarray  # (nc, nv) +1 / -1 / 0: the columns of J1 - J2 of each weld
    weld_transforms: np.ndarray  # (nc, 6, 6) motion transforms c1 of weld 0 -> c1 of weld c
    platform_columns: slice | np.ndarray  # the columns of v that move the platform joint
    platform_point: np.ndarray  # (3,) the platform frame's origin in c1 of weld 0 [m]
    tool_point: np.ndarray  # (3,) the drill_tip frame's origin in c1 of weld 0 [m]
    pool: pin.ModelPool  # one copy of the model and a data, for pin.rneaInParallel
    mobility: str
    joint_names: tuple[str, ...] = ()


def solver_cache(mechanism: Mechanism) -> SolverCache:
    """The dynamics solver cache of a mechanism (constant matrices, own data), cached on it.

    It has its own Pinocchio data, so kinematics calls on ``mechanism.data`` and dynamics calls
    never overwrite each other.

    Raises:
        InvalidValueError: A mechanism whose welds' frames 1 and the platform and tool frames
            are not all on one joint (every mechanism :func:`~puu_pin.description.build_mechanism`
            builds has them on the platform).
    """
    ws = mechanism.__dict__.get("_dynamics_solver_cache")
    if ws is not None:
        return ws
    model = mechanism.model
    cms = mechanism.constraint_models
    data, cds = mechanism.new_datas()
    act = np.asarray(mechanism.actuated_v)
    pas = np.setdiff1d(np.arange(model.nv), act)
    row_scale = np.tile(np.r_[np.full(3, 1.0 / mechanism.design.leg_length), np.ones(3)], len(cms))
    platform_id = mechanism.frame_id(PLATFORM_FRAME)
    tool_id = mechanism.frame_id(TOOL_FRAME)
    body = cms[0].joint1_id
    joints = {cm.joint1_id for cm in cms} | {model.frames[f].parentJoint for f in (platform_id, tool_id)}
    if joints != {body}:
        raise InvalidValueError(
            "the mechanism's joints of the welds' frames 1 and of the platform and tool frames",
            sorted(joints),
            "one joint, the platform's",
        )
    c1 = cms[0].joint1_placement.inverse()  # the platform joint's frame -> c1 of weld 0
    ws = SolverCache(
        model=model,
        data=data,
        cms=cms,
        cds=cds,
        act=act,
        pas=pas,
        row_scale=row_scale,
        tool_id=tool_id,
        platform_id=platform_id,
        joints1=tuple(cm.joint1_id for cm in cms),
        joints2=tuple(cm.joint2_id for cm in cms),
        weld_signs=weld_signs(model, cms),
        weld_transforms=np.array([(c1 * cm.joint1_placement).inverse().action for cm in cms]),
        platform_columns=_columns(np.flatnonzero(_support(model)[body])),
        platform_point=(c1 * model.frames[platform_id].placement).translation.copy(),
        tool_point=(c1 * model.frames[tool_id].placement).translation.copy(),
        pool=pin.ModelPool(model, RNEA_THREADS),
        mobility=mechanism.design.mobility,
        joint_names=tuple(
            sorted(
                (model.names[j] for j in range(1, model.njoints)),
                key=lambda nm: model.joints[model.getJointId(nm)].idx_v,
            )
        ),
    )
    mechanism.__dict__["_dynamics_solver_cache"] = ws
    return ws


def _support(model: pin.Model) -> np.ndarray:
    """(njoints, nv): 1 where column k of v moves joint j (k is j's or one of its ancestors')."""
    support = np.zeros((model.njoints, model.nv))
    for j in range(1, model.njoints):
        for i in model.supports[j]:
            if i > 0:
                joint = model.joints[i]
                support[j, joint.idx_v : joint.idx_v + joint.nv] = 1.0
    return support


def _columns(index: np.ndarray) -> slice | np.ndarray:
    """A slice for consecutive column indices (numpy views, no copies), else the indices."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index


def weld_signs(model: pin.Model, cms) -> np.ndarray:
    """(nc, nv): +1 where column k moves the weld's joint 1 and not its joint 2, -1 the reverse, else 0.

    So (J1 - J2) of a weld is the world Jacobian's columns times these signs.
    """
    support = _support(model)
    return np.array([support[cm.joint1_id] - support[cm.joint2_id] for cm in cms])


def kinematic_pass(ws: SolverCache, Q: np.ndarray, platform: bool, tool: bool) -> dict:
    """Jc, closure residual and optional frame Jacobians for every sample.

    Per sample, Pinocchio's ``computeJointJacobians`` and both welds' ``calc``; ``data.J`` and
    oMc1 of weld 0 are copied from views taken once (the arrays Pinocchio writes into; see
    :func:`_rows`), so a sample costs three Pinocchio calls, two ``isIdentity`` and three
    memcpy. ``residual``
    is :func:`weld_residual` of the sample, or IDENTITY_PRECISION (half the tolerance) where
    ``c1Mc2.isIdentity(IDENTITY_PRECISION)`` already shows each weld closed: every entry of p
    and of R - I within it bounds the residual by it.

    Returns:
        ``Jc`` (N, 6 nc, nv), ``residual`` (N,), ``X`` (N, 6, 6) the world-to-LOCAL motion
        transform of oMc1 of weld 0, and ``Jp``, ``Jt`` (N, 6, nv), the ``platform`` and
        ``drill_tip`` frame Jacobians (LOCAL_WORLD_ALIGNED), or None where not asked for.
    """
    model, data, cms, cds = ws.model, ws.data, ws.cms, ws.cds
    n = Q.shape[0]
    residual = np.full(n, IDENTITY_PRECISION)
    cjj = pin.computeJointJacobians
    (cm0, cm1), (cd0, cd1) = cms, cds
    calc0, calc1 = cm0.calc, cm1.calc
    x0, x1 = cd0.c1Mc2, cd1.c1Mc2  # held: Pinocchio's calc writes into them
    closed0, closed1 = x0.isIdentity, x1.isIdentity
    anchor = cd0.oMc1
    J, J_out, J_in, sj = _rows(data.J, n)
    R, R_out, R_in, sr = _rows(anchor.rotation, n)
    p, p_out, p_in, sp = _rows(anchor.translation, n)
    prec = IDENTITY_PRECISION
    for k, q in enumerate(Q):
        cjj(model, data, q)
        calc0(model, data, cd0)
        calc1(model, data, cd1)
        if not (closed0(prec) and closed1(prec)):
            residual[k] = weld_residual(np.array([[x0.homogeneous, x1.homogeneous]]))[0]
        j, r, t = k * sj, k * sr, k * sp
        J_out[j : j + sj] = J_in
        R_out[r : r + sr] = R_in
        p_out[t : t + sp] = p_in
    X = world_to_local(R, p)
    Jc = np.empty((n, 6 * len(cms), model.nv))
    for c, (T, signs) in enumerate(zip(ws.weld_transforms, ws.weld_signs, strict=True)):
        np.multiply((X if c == 0 else T @ X) @ J, signs, out=Jc[:, 6 * c : 6 * c + 6])
    Jp = frame_jacobians(ws, J, R, p, ws.platform_point) if platform else None
    Jt = frame_jacobians(ws, J, R, p, ws.tool_point) if tool else None
    return {"Jc": Jc, "residual": residual, "X": X, "R": R, "p": p, "Jp": Jp, "Jt": Jt}


def _rows(view: np.ndarray, n: int) -> tuple[np.ndarray, memoryview, memoryview, int]:
    """An (n, *view.shape) array to copy a Pinocchio view into, row k a sample, byte for byte.

    Returns the array and the byte memoryviews of its storage and of the view, and the view's
    size in bytes: ``out[k * size : (k + 1) * size] = src`` is one memcpy, where numpy's
    ``array[k] = view`` costs three times as much (0.3 us) in the per-sample loops. Eigen's
    matrices are column-major, so their transpose is C-contiguous: the array stores each
    sample's transpose and is returned as the transposed view (a cast of anything else raises).
    """
    src = memoryview(view.T).cast("B")
    store = np.empty((n, *view.T.shape))
    return store.transpose(0, *range(view.ndim, 0, -1)), memoryview(store).cast("B"), src, src.nbytes


def world_to_local(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(N, 6, 6) motion transforms from the world to the frames placed at (R (N, 3, 3), p (N, 3)).

    A world spatial motion (linear at the origin; angular) seen in the frame: (R^T (v - p x w);
    R^T w), Pinocchio's ``actInv`` of the placement.
    """
    Rt = R.transpose(0, 2, 1)
    X = np.zeros((R.shape[0], 6, 6))
    X[:, :3, :3] = Rt
    X[:, 3:, 3:] = Rt
    X[:, :3, 3:] = -Rt @ skew(p)
    return X


def frame_jacobians(
    ws: SolverCache, J: np.ndarray, R: np.ndarray, p: np.ndarray, point: np.ndarray
) -> np.ndarray:
    """(N, 6, nv) LOCAL_WORLD_ALIGNED Jacobian of a frame on the platform at ``point`` (c1 of weld 0).

    The world Jacobian's platform columns, their linear rows moved from the world origin to the
    frame's origin o: v_o = v - o x w (``getFrameJacobian``'s, to rounding).
    """
    cols = ws.platform_columns
    out = np.zeros(J.shape)
    out[:, :, cols] = J[:, :, cols]
    out[:, :3, cols] -= skew(p + R @ point) @ J[:, 3:, cols]
    return out


def weld_residual(X: np.ndarray) -> np.ndarray:
    """(N,) closure residual from the relative placements c1Mc2 (N, nc, 4, 4).

    The largest of |translation| components [m] and of the components of sin(angle) * axis
    [rad], the vee of (R - R^T) / 2: both equal log6 of c1Mc2 to first order, which is all a
    check against 1e-10 needs, and they cost no per-sample Python call.
    """
    R, p = X[..., :3, :3], X[..., :3, 3]
    w = 0.5 * np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )
    # A half-turn has sin(angle) = 0: catch it by the trace (cos angle = (tr R - 1) / 2).
    flipped = np.trace(R, axis1=-2, axis2=-1) < 1.0
    out = np.maximum(np.abs(p).max(axis=-1), np.abs(w).max(axis=-1))
    out = np.where(flipped | ~np.isfinite(out), np.inf, out)
    return out.max(axis=-1)


def check_closed(residual: np.ndarray, offset: int = 0) -> None:
    """Raise :class:`KinematicsError` at the first sample whose closure residual is too large."""
    bad = np.flatnonzero(~(residual < CLOSURE_TOLERANCE))
    if bad.size:
        k = int(bad[0])
        raise KinematicsError(
            f"configuration at sample {k + offset} does not close: residual {residual[k]:.3g} "
            f"(tolerance {CLOSURE_TOLERANCE:g}); no forces are computed from it",
            residual=float(residual[k]),
        )


def passive_inverse(
    ws: SolverCache, Jc: np.ndarray, max_condition: float, offset: int = 0
) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of the passive block Jc_p (N, 12, 12) and its scaled 1-norm condition (N,).

    Raises:
        SingularPoseError: At the first sample whose condition exceeds ``max_condition``.
    """
    # LAPACK's batched inverse, not the one-sample route's compiled Gauss-Jordan: that one
    # costs 3 us a sample less here, but compiling it costs a fresh environment's study 3-7 s
    Jcp = np.take(Jc, ws.pas, axis=2)
    rs = ws.row_scale
    ones = np.ones(Jcp.shape[1])
    with np.errstate(all="ignore"):
        try:
            inv = np.linalg.inv(Jcp)
        except np.linalg.LinAlgError:
            inv = np.stack([_safe_inv(s) for s in Jcp])
        # The 1-norms (largest column sums of |entries|) of D Jc_p and of its inverse Jc_p^-1 D^-1,
        # from Jc_p and Jc_p^-1 with D's row weights: no scaled copies.
        cond = (rs @ np.abs(Jcp)).max(axis=1) * ((ones @ np.abs(inv)) / rs).max(axis=1)
    cond = np.where(np.isfinite(cond), cond, np.inf)
    bad = np.flatnonzero(~(cond <= max_condition))
    if bad.size:
        k = int(bad[0])
        err = SingularPoseError(
            f"Type II (parallel) singularity at sample {k + offset}: the actuators do not hold the "
            f"platform, forces are unbounded (condition of the closure block [S^T, Jc^T] "
            f"{cond[k]:.3g} > {max_condition:.3g})"
        )
        err.index = k + offset
        err.condition = float(cond[k])
        raise err
    return inv, cond


def _safe_inv(a: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.inv(a)
    except np.linalg.LinAlgError:
        return np.full_like(a, np.inf)


def motion_pass(ws: SolverCache, Q: np.ndarray, V: np.ndarray, platform: bool = False) -> dict:
    """Pinocchio's world Jacobian time variation ``dJ`` (N, 6, nv) at (q, q_dot) of every sample.

    One ``computeJointJacobiansTimeVariation`` a sample, ``data.dJ`` copied from a view taken
    once (:func:`_rows`). ``platform`` is not used any more (the platform's bias comes from ``dJ`` too, in
    :func:`platform_motion`); it stays for the callers that pass it.
    """
    model, data = ws.model, ws.data
    dJ, out, src, size = _rows(data.dJ, Q.shape[0])
    cjjtv = pin.computeJointJacobiansTimeVariation
    for k, (q, v) in enumerate(zip(Q, V, strict=True)):
        cjjtv(model, data, q, v)
        out[k * size : (k + 1) * size] = src
    return {"dJ": dJ}


def rnea_pass(ws: SolverCache, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
    """(N, nv) tau = rnea(q, q_dot, q_ddot) of every sample (gravity of the model).

    One ``pin.rneaInParallel`` on :data:`RNEA_THREADS` thread(s): Pinocchio's RNEA on each
    column, the same bits as ``pin.rnea`` a sample. Its pool holds a copy of the model, renewed
    here when the model no longer equals it (a gravity set after the cache was built).
    """
    model = ws.model
    if not ws.pool.getModel(0) == model:
        ws.pool = pin.ModelPool(model, RNEA_THREADS)
    tau = np.empty((model.nv, Q.shape[0]), order="F")  # columns are samples
    pin.rneaInParallel(
        RNEA_THREADS,
        ws.pool,
        np.ascontiguousarray(Q, dtype=float).T,
        np.ascontiguousarray(V, dtype=float).T,
        np.ascontiguousarray(A, dtype=float).T,
        tau,
    )
    return tau.T


def closure_drift(ws: SolverCache, kin: dict, V: np.ndarray, motion: dict) -> np.ndarray:
    """(N, 6 nc) relative spatial acceleration of the welded frames at q_ddot = 0, LOCAL of frame 1.

    X_c (dJ * signs_c) q_dot (see the module docstring); ``kin`` from :func:`kinematic_pass`,
    ``motion`` from :func:`motion_pass`. The same as
    :func:`puu_pin.kinematics.manifold.closure_drift` on the closure.
    """
    dJ, X = motion["dJ"], kin["X"]
    out = np.empty((V.shape[0], 6 * len(ws.weld_signs)))
    for c, (T, signs) in enumerate(zip(ws.weld_transforms, ws.weld_signs, strict=True)):
        local = mv(X, mv(dJ, V * signs))  # world spatial (linear at the origin; angular) -> c1 of weld 0
        out[:, 6 * c : 6 * c + 6] = local if c == 0 else local @ T.T
    return out


def platform_motion(
    ws: SolverCache, kin: dict, V: np.ndarray, motion: dict
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Platform angular velocity, angular and classical linear acceleration at q_ddot = 0.

    World frame, each (N, 3): the bias of the task coordinates. The platform body's world
    spatial velocity (v; w) is J q_dot and its acceleration at q_ddot = 0 (a; w_dot) is dJ
    q_dot, over the platform's columns; its frame's origin o moves at o_dot = v + w x o, with
    the classical acceleration a + w_dot x o + w x o_dot (``getFrameJacobianTimeVariation`` in
    LOCAL_WORLD_ALIGNED times q_dot, to rounding).
    """
    cols = ws.platform_columns
    origin = kin["p"] + kin["R"] @ ws.platform_point
    twist = mv(kin["Jp"], V)  # (o_dot; w), the platform frame's LOCAL_WORLD_ALIGNED velocity
    bias = mv(motion["dJ"][:, :, cols], V[:, cols])
    omega = twist[:, 3:]
    lin_acc = bias[:, :3] + cross(bias[:, 3:], origin) + cross(omega, twist[:, :3])
    return omega, bias[:, 3:], lin_acc
