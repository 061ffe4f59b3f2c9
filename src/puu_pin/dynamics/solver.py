"""The inverse-dynamics solver of a mechanism: its constant parts, cached, and the batched passes.

:func:`solver_cache` builds, once per mechanism, what every call needs (its own Pinocchio data,
the closure geometry, the actuated and passive columns, the row scaling of the closure block).
The passes over N samples are the only Python loops of the inverse dynamics (one Pinocchio call
a sample); all that follows them is batched numpy:

- :func:`kinematic_pass`: closure Jacobian Jc, weld residual, frame Jacobians;
- :func:`motion_pass`: Pinocchio's Jacobian time variation dJ at (q, q_dot) (and the
  platform frame's), from which :func:`closure_drift` and :func:`platform_motion` take the
  q_ddot = 0 accelerations;
- :func:`passive_inverse`: the inverse of the passive closure block Jc_p and its Type II
  conditioning, the one 12 x 12 inverse that serves velocities, accelerations and multipliers;
- :func:`rnea_pass`: tau = rnea(q, q_dot, q_ddot).

The drifts come from dJ, one array a sample, and not from the joint motions of an RNEA pass
(six ``getVelocity``/``a_gf`` reads a sample, 7 us): the world spatial velocities of a weld's
two bodies differ by (J1 - J2) q_dot, zero on the closure, so their rates differ by
(dJ1 - dJ2) q_dot at q_ddot = 0, which the LOCAL frame of frame 1 sees through oMc1. On the
closure this is :func:`puu_pin.kinematics.manifold.closure_drift` (a1 - X a2 + (v1 - X v2) x
X v2, from the joint motions; its last term is zero there), the reference the tests hold it to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from puu_pin.description import PLATFORM_FRAME, TOOL_FRAME, Mechanism
from puu_pin.dynamics.spatial import mtv, mv
from puu_pin.exceptions import KinematicsError, SingularPoseError
from puu_pin.kinematics import CLOSURE_TOLERANCE, IDENTITY_PRECISION
from puu_pin.kinematics.vectors import cross

MAX_CONDITION = 1e8
"""Largest accepted 1-norm condition number of the scaled passive closure block Jc_p.

Measured at home with the default design: 39 (2R1T) and 313 (3T). It grows like the inverse
distance to a Type II singularity, and the actuator forces with it."""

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
    weld_signs: np.ndarray  # (2, nv) +1 / -1 / 0: the columns of J1 - J2 of each weld
    anchor_offset: np.ndarray | None  # (4, 4) c1 of weld 0 -> c1 of weld 1, both on one joint
    mobility: str
    joint_names: tuple[str, ...] = ()


def solver_cache(mechanism: Mechanism) -> SolverCache:
    """The dynamics solver cache of a mechanism (constant matrices, own data), cached on it.

    It has its own Pinocchio data, so kinematics calls on ``mechanism.data`` and dynamics calls
    never overwrite each other.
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
    signs = weld_signs(model, cms)
    ws = SolverCache(
        model=model,
        data=data,
        cms=cms,
        cds=cds,
        act=act,
        pas=pas,
        row_scale=row_scale,
        tool_id=mechanism.frame_id(TOOL_FRAME),
        platform_id=platform_id,
        joints1=tuple(cm.joint1_id for cm in cms),
        joints2=tuple(cm.joint2_id for cm in cms),
        weld_signs=signs,
        anchor_offset=(
            (cms[0].joint1_placement.inverse() * cms[1].joint1_placement).homogeneous
            if len(cms) == 2 and cms[0].joint1_id == cms[1].joint1_id
            else None
        ),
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


def weld_signs(model: pin.Model, cms) -> np.ndarray:
    """(nc, nv): +1 where column k moves the weld's joint 1 and not its joint 2, -1 the reverse, else 0.

    So (J1 - J2) of a weld is the world Jacobian's columns times these signs.
    """
    support = np.zeros((model.njoints, model.nv))
    for j in range(1, model.njoints):
        for i in model.supports[j]:
            if i > 0:
                joint = model.joints[i]
                support[j, joint.idx_v : joint.idx_v + joint.nv] = 1.0
    return np.array([support[cm.joint1_id] - support[cm.joint2_id] for cm in cms])


def kinematic_pass(ws: SolverCache, Q: np.ndarray, platform: bool, tool: bool, anchors: bool = False) -> dict:
    """Jc, closure residual and optional frame Jacobians for every sample.

    ``residual`` is :func:`weld_residual` of the sample, or IDENTITY_PRECISION (half the
    tolerance) where ``c1Mc2.isIdentity(IDENTITY_PRECISION)`` already shows each weld closed:
    every entry of p and of R - I within it bounds the residual by it (two Pinocchio calls
    instead of reading two 4 x 4 arrays). ``anchors`` adds ``anchor`` (N, nc, 4, 4), the world
    placements oMc1 of the welds' frames 1 (the drifts need them); when every weld's frame 1 is
    on the same joint (the platform), the others follow from the first by a constant placement.
    """
    model, data, cms, cds = ws.model, ws.data, ws.cms, ws.cds
    n, nv = Q.shape[0], model.nv
    nc = len(cms)
    Jc = np.empty((n, 6 * nc, nv))
    residual = np.empty(n)
    Jp = np.empty((n, 6, nv)) if platform else None
    Jt = np.empty((n, 6, nv)) if tool else None
    anchor = np.empty((n, nc, 4, 4)) if anchors else None
    cjj, get_cj, get_fj = pin.computeJointJacobians, pin.getConstraintsJacobian, pin.getFrameJacobian
    cm0, cm1 = cms[0], cms[1]
    cd0, cd1 = cds[0], cds[1]
    pid, tid = ws.platform_id, ws.tool_id
    prec = IDENTITY_PRECISION
    offset = ws.anchor_offset
    for k in range(n):
        q = Q[k]
        cjj(model, data, q)
        cm0.calc(model, data, cd0)
        cm1.calc(model, data, cd1)
        Jc[k] = get_cj(model, data, cms, cds)
        x0, x1 = cd0.c1Mc2, cd1.c1Mc2
        if x0.isIdentity(prec) and x1.isIdentity(prec):
            residual[k] = prec
        else:
            residual[k] = weld_residual(np.array([[x0.homogeneous, x1.homogeneous]]))[0]
        if anchors:
            anchor[k, 0] = cd0.oMc1.homogeneous
            if offset is None:
                anchor[k, 1] = cd1.oMc1.homogeneous
        if platform:
            Jp[k] = get_fj(model, data, pid, LWA)
        if tool:
            Jt[k] = get_fj(model, data, tid, LWA)
    if anchors and offset is not None:
        anchor[:, 1] = anchor[:, 0] @ offset
    return {"Jc": Jc, "residual": residual, "anchor": anchor, "Jp": Jp, "Jt": Jt}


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
    scaled = Jc[:, :, ws.pas] * ws.row_scale[None, :, None]
    with np.errstate(all="ignore"):
        try:
            inv_scaled = np.linalg.inv(scaled)
        except np.linalg.LinAlgError:
            inv_scaled = np.stack([_safe_inv(s) for s in scaled])
        cond = np.abs(scaled).sum(axis=1).max(axis=1) * np.abs(inv_scaled).sum(axis=1).max(axis=1)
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
    return inv_scaled * ws.row_scale[None, None, :], cond  # Jc_p^-1 = inv(D Jc_p) D


def _safe_inv(a: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.inv(a)
    except np.linalg.LinAlgError:
        return np.full_like(a, np.inf)


def closed_pass(
    ws: SolverCache,
    Q: np.ndarray,
    platform: bool,
    tool: bool,
    max_condition: float,
    anchors: bool = False,
) -> tuple[dict, np.ndarray, np.ndarray]:
    """:func:`kinematic_pass` of closed configurations: (kin, Jc_p^-1, condition).

    Raises:
        KinematicsError: A configuration does not close. SingularPoseError: Type II sample.
    """
    kin = kinematic_pass(ws, Q, platform=platform, tool=tool, anchors=anchors)
    check_closed(kin["residual"])
    Jp_inv, cond = passive_inverse(ws, kin["Jc"], max_condition)
    return kin, Jp_inv, cond


def motion_pass(ws: SolverCache, Q: np.ndarray, V: np.ndarray, platform: bool) -> dict:
    """Pinocchio's world Jacobian time variation ``dJ`` (N, 6, nv) at (q, q_dot) of every sample.

    With ``platform``, also ``dJp`` (N, 6, nv), the ``platform`` frame's (LOCAL_WORLD_ALIGNED).
    """
    model, data = ws.model, ws.data
    n = Q.shape[0]
    dJ = np.empty((n, 6, model.nv))
    dJp = np.empty((n, 6, model.nv)) if platform else None
    cjjtv, get_fjtv = pin.computeJointJacobiansTimeVariation, pin.getFrameJacobianTimeVariation
    pid = ws.platform_id
    for k in range(n):
        cjjtv(model, data, Q[k], V[k])
        dJ[k] = data.dJ
        if platform:
            dJp[k] = get_fjtv(model, data, pid, LWA)
    return {"dJ": dJ, "dJp": dJp}


def rnea_pass(ws: SolverCache, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
    """(N, nv) tau = rnea(q, q_dot, q_ddot) of every sample (gravity of the model)."""
    model, data = ws.model, ws.data
    tau = np.empty_like(A)
    rnea = pin.rnea
    for k in range(Q.shape[0]):
        tau[k] = rnea(model, data, Q[k], V[k], A[k])
    return tau


def closure_drift(ws: SolverCache, kin: dict, V: np.ndarray, motion: dict) -> np.ndarray:
    """(N, 12) relative spatial acceleration of the welded frames at q_ddot = 0, LOCAL of frame 1.

    oMc1^-1 of (dJ1 - dJ2) q_dot (see the module docstring); ``kin`` from a kinematic pass with
    ``anchors``, ``motion`` from :func:`motion_pass`. The same as
    :func:`puu_pin.kinematics.manifold.closure_drift` on the closure.
    """
    dJ = motion["dJ"]
    out = np.empty((V.shape[0], 6 * len(ws.weld_signs)))
    for c, signs in enumerate(ws.weld_signs):
        rel = mv(dJ, V * signs)  # world spatial (linear at the origin; angular)
        H = kin["anchor"][:, c]
        R, p = H[:, :3, :3], H[:, :3, 3]
        out[:, 6 * c : 6 * c + 3] = mtv(R, rel[:, :3] - cross(p, rel[:, 3:]))
        out[:, 6 * c + 3 : 6 * c + 6] = mtv(R, rel[:, 3:])
    return out


def platform_motion(kin: dict, V: np.ndarray, motion: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Platform angular velocity, angular and classical linear acceleration at q_ddot = 0.

    World frame, each (N, 3): the bias of the task coordinates, from the ``platform`` frame's
    LOCAL_WORLD_ALIGNED Jacobian (``kin["Jp"]``) and its time variation (``motion["dJp"]``),
    whose product with q_dot is the rate of (origin velocity; angular velocity) in the world.
    """
    bias = mv(motion["dJp"], V)
    return mv(kin["Jp"][:, 3:], V), bias[:, 3:], bias[:, :3]
