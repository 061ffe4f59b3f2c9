"""Inverse dynamics of the closed loop: RNEA on the tree plus closure multipliers.

Layer: dynamics (uses kinematics, model and design; nothing below imports it).

The tree model (nv = 15) obeys ``M a + h = S^T f + Jc^T lambda + J_tool^T w`` with ``S`` the
actuator selection (3 x 15), ``Jc`` the closure Jacobian (12 x 15, Pinocchio's ``J1 - 1X2 J2`` in
the LOCAL frame of each platform anchor), ``lambda`` the closure multipliers and ``w`` the tool
wrench. With ``tau = rnea(q, q_dot, q_ddot)`` the actuator forces solve the 15 x 15 system

    [S^T, Jc^T] [f; lambda] = tau - J_tool^T w.

Its rows at the 12 passive joints read ``Jc_p^T lambda = tau_p - ...`` (``Jc_p`` the passive
columns of Jc), so lambda needs one 12 x 12 solve and ``f = tau_a - Jc_a^T lambda``. ``Jc_p`` is
singular exactly where ``[S^T, Jc^T]`` is, at a Type II (parallel) singularity: there the
forces are unbounded. Its 1-norm condition number, with the linear rows divided by the leg length
so the figure has no unit, is returned for every sample and checked against ``max_condition``.

The same inverse serves the kinematics: on the closure ``Jc_p q_dot_p = -Jc_a d_dot`` and
``Jc_p q_ddot_p = -drift - Jc_a d_ddot`` (see :mod:`puu_pin.kinematics.manifold`). For task
coordinates c (alpha, beta, z or x, y, z) the rows of S are replaced by ``G = dc/dq`` built
from the ``platform`` frame Jacobian, and the bias ``G_dot q_dot`` from its acceleration.

Frames of the outputs:

- ``closure_wrench[k]`` (k = 0, 1 for legs 2, 3): lambda_k, the wrench (force [N]; torque [N m]
  about the frame origin) that the end of leg k+2 applies to the platform through the weld,
  in the LOCAL frame of ``platform_anchor_{k+2}``.
- ``joint_reactions[j]`` (j = 0 .. 14, tree joint j+1 in Pinocchio order: per leg actuator,
  proximal a/b, distal a/b): the spatial force [N; N m] that the parent body applies to the
  child body through the joint, at the joint frame origin, in the joint's LOCAL frame. It is
  Pinocchio's ``data.f`` of an RNEA run with the closure and tool wrenches applied as external
  forces, so each joint's component along its motion axis is its actuation (f_i on the
  sliders, 0 on the passive joints, to rounding).

Input through :func:`inverse_dynamics` (actuator space) or :func:`inverse_dynamics_pose`
(task coordinates) is checked: shapes, NaN, reach and limits (first bad sample index and the
reason), closure residual of every configuration (< 1e-10) and Type II conditioning.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from puu_pin.description import Mechanism
from puu_pin.exceptions import KinematicsError, SingularPoseError
from puu_pin.kinematics import (
    CLOSURE_TOLERANCE,
    Pose,
    configuration,
    configuration_from_pose,
    fk,
    full_pose,
    solve,
)

MAX_CONDITION = 1e8
"""Largest accepted 1-norm condition number of the scaled passive closure block Jc_p.

Measured at home with the default design: 39 (2R1T) and 313 (3T). It grows like the inverse
distance to a Type II singularity, and the actuator forces with it."""

TOOL_FRAME = "drill_tip"
PLATFORM_FRAME = "platform"

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


# ---------------------------------------------------------------------------------------------
# Solver cache: the constant parts of the computation, built once per mechanism
# ---------------------------------------------------------------------------------------------
@dataclass
class _SolverCache:
    model: pin.Model
    data: pin.Data
    cms: pin.StdVec_RigidConstraintModel
    cds: pin.StdVec_RigidConstraintData
    act: np.ndarray
    pas: np.ndarray
    row_scale: np.ndarray
    tool_id: int
    platform_id: int
    platform_joint: int
    platform_placement: pin.SE3
    joints1: tuple[int, ...]
    joints2: tuple[int, ...]
    x1_inv: np.ndarray  # (2, 6, 6) motion action of joint1_placement^-1
    x2_inv: np.ndarray  # (2, 6, 6) motion action of joint2_placement^-1
    xp_inv: np.ndarray  # (6, 6) motion action of the platform frame placement^-1
    gravity: np.ndarray
    mobility: str
    joint_names: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)


def solver_cache(mechanism: Mechanism) -> _SolverCache:
    """The dynamics solver cache of a mechanism (constant matrices, own data), cached on it.

    It has its own Pinocchio data, so kinematics calls on ``mechanism.data`` and dynamics calls
    never overwrite each other.
    """
    ws = mechanism.__dict__.get("_dynamics_solver_cache")
    if ws is not None:
        return ws
    model = mechanism.model
    cms = mechanism.constraint_models
    cds = pin.StdVec_RigidConstraintData()
    for cm in cms:
        cds.append(cm.createData())
    act = np.asarray(mechanism.actuated_v)
    pas = np.setdiff1d(np.arange(model.nv), act)
    row_scale = np.tile(np.r_[np.full(3, 1.0 / mechanism.design.leg_length), np.ones(3)], len(cms))
    platform_id = mechanism.frame_id(PLATFORM_FRAME)
    frame = model.frames[platform_id]
    ws = _SolverCache(
        model=model,
        data=model.createData(),
        cms=cms,
        cds=cds,
        act=act,
        pas=pas,
        row_scale=row_scale,
        tool_id=mechanism.frame_id(TOOL_FRAME),
        platform_id=platform_id,
        platform_joint=frame.parentJoint,
        platform_placement=frame.placement,
        joints1=tuple(cm.joint1_id for cm in cms),
        joints2=tuple(cm.joint2_id for cm in cms),
        x1_inv=np.stack([cm.joint1_placement.inverse().action for cm in cms]),
        x2_inv=np.stack([cm.joint2_placement.inverse().action for cm in cms]),
        xp_inv=frame.placement.inverse().action,
        gravity=np.array(model.gravity.linear),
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


# ---------------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------------
@dataclass
class InverseDynamicsResult:
    """Actuator forces and everything computed on the way, for N samples.

    Attributes:
        force: (N, 3) actuator forces f [N], on slider i along +z (CONVENTIONS.md).
        closure_wrench: (N, 2, 6) lambda of the two welds [N, N m], LOCAL frame of
            ``platform_anchor_2/3`` (see the module docstring).
        condition: (N,) 1-norm condition number of the scaled passive block Jc_p.
        q: (N, 15) configurations; q_dot (N, 15) [m/s, rad/s]; q_ddot (N, 15).
        d: (N, 3) actuator displacements [m]; d_dot [m/s]; d_ddot [m/s^2].
        tool_wrench: (N, 6) tool wrench (force; torque) at ``drill_tip``, world frame.
        tool_twist: (N, 6) velocity of ``drill_tip`` (linear [m/s]; angular [rad/s]), world.
        joint_reactions: (N, 15, 6) joint reaction wrenches or None (not requested).
        joint_names: Names of the 15 joints in the order of ``joint_reactions`` (and of v).
    """

    force: np.ndarray
    closure_wrench: np.ndarray
    condition: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    q_ddot: np.ndarray
    d: np.ndarray
    d_dot: np.ndarray
    d_ddot: np.ndarray
    tool_wrench: np.ndarray
    tool_twist: np.ndarray
    joint_reactions: np.ndarray | None = None
    joint_names: tuple[str, ...] = ()

    def reaction(self, joint: str) -> np.ndarray:
        """(N, 6) reaction wrench of one joint by name (e.g. ``"proximal_1a"``), its LOCAL frame.

        Raises:
            ValueError: Reactions were not requested, or no joint has that name.
        """
        if self.joint_reactions is None:
            raise ValueError("joint reactions were not computed: call with reactions=True")
        if joint not in self.joint_names:
            raise ValueError(f"no joint {joint!r}; joints are {', '.join(self.joint_names)}")
        return self.joint_reactions[:, self.joint_names.index(joint)]

    def __len__(self) -> int:
        return self.force.shape[0]

    @property
    def actuator_power(self) -> np.ndarray:
        """(N,) power the actuators put in, f . d_dot [W]."""
        return np.einsum("ni,ni->n", self.force, self.d_dot)

    @property
    def tool_power(self) -> np.ndarray:
        """(N,) power the tool wrench puts into the robot, w . twist at ``drill_tip`` [W]."""
        return np.einsum("ni,ni->n", self.tool_wrench, self.tool_twist)


# ---------------------------------------------------------------------------------------------
# Input checks
# ---------------------------------------------------------------------------------------------
def _samples(name: str, value, width: int, n: int | None = None) -> np.ndarray:
    """(N, width) float array from (width,) or (N, width); finite, else ValueError naming where."""
    a = np.asarray(value, dtype=float)
    if a.ndim not in (1, 2) or a.shape[-1] != width:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}); got {a.shape}")
    a = np.atleast_2d(a)
    if n is not None and a.shape[0] != n:
        if a.shape[0] == 1:
            a = np.broadcast_to(a, (n, width))
        else:
            raise ValueError(f"{name} has {a.shape[0]} samples; expected {n}")
    if not np.all(np.isfinite(a)):
        k, j = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"{name} must be finite; got {a[k, j]!r} at sample {k}, component {j}")
    return np.ascontiguousarray(a)


def _wrench_samples(tool_wrench, n: int) -> np.ndarray | None:
    if tool_wrench is None:
        return None
    return _samples("tool_wrench", tool_wrench, 6, n)


# ---------------------------------------------------------------------------------------------
# Per-sample Pinocchio passes (the only Python loops), then batched numpy
# ---------------------------------------------------------------------------------------------
def _kinematic_pass(ws: _SolverCache, Q: np.ndarray, platform: bool, tool: bool, mass: bool) -> dict:
    """Jc, closure residual, c1Mc2 and optional frame Jacobians / mass matrix for every sample."""
    model, data, cms, cds = ws.model, ws.data, ws.cms, ws.cds
    n, nv = Q.shape[0], model.nv
    nc = len(cms)
    Jc = np.empty((n, 6 * nc, nv))
    X = np.empty((n, nc, 4, 4))
    Jp = np.empty((n, 6, nv)) if platform else None
    Jt = np.empty((n, 6, nv)) if tool else None
    M = np.empty((n, nv, nv)) if mass else None
    cjj, get_cj, get_fj, crba = (
        pin.computeJointJacobians,
        pin.getConstraintsJacobian,
        pin.getFrameJacobian,
        pin.crba,
    )
    cm0, cm1 = cms[0], cms[1]
    cd0, cd1 = cds[0], cds[1]
    pid, tid = ws.platform_id, ws.tool_id
    for k in range(n):
        q = Q[k]
        cjj(model, data, q)
        cm0.calc(model, data, cd0)
        cm1.calc(model, data, cd1)
        Jc[k] = get_cj(model, data, cms, cds)
        X[k, 0] = cd0.c1Mc2.homogeneous
        X[k, 1] = cd1.c1Mc2.homogeneous
        if platform:
            Jp[k] = get_fj(model, data, pid, _LWA)
        if tool:
            Jt[k] = get_fj(model, data, tid, _LWA)
        if mass:
            M[k] = crba(model, data, q)
    return {"Jc": Jc, "residual": _weld_residual(X), "X": X, "Jp": Jp, "Jt": Jt, "M": M}


def _weld_residual(X: np.ndarray) -> np.ndarray:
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


def _bias_pass(ws: _SolverCache, Q: np.ndarray, V: np.ndarray) -> dict:
    """h(q, v) = rnea(q, v, 0) and the joint velocities / accelerations the drifts need."""
    model, data = ws.model, ws.data
    n = Q.shape[0]
    joints = sorted(set(ws.joints1) | set(ws.joints2) | {ws.platform_joint})
    index = {j: i for i, j in enumerate(joints)}
    h = np.empty((n, model.nv))
    vel = np.empty((n, len(joints), 6))
    acc = np.empty((n, len(joints), 6))
    zero = np.zeros(model.nv)
    rnea = pin.rnea
    dv, da = data.v, data.a_gf
    for k in range(n):
        h[k] = rnea(model, data, Q[k], V[k], zero)
        for i, j in enumerate(joints):
            vel[k, i] = dv[j].vector
            acc[k, i] = da[j].vector
    return {"h": h, "vel": vel, "acc": acc, "index": index}


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched matrix-vector products A @ x for (N, m, k) and (N, k)."""
    return (A @ x[..., None])[..., 0]


def _mtv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched A^T @ x for (N, k, m) and (N, k)."""
    return (x[..., None, :] @ A)[..., 0, :]


def _action(H: np.ndarray) -> np.ndarray:
    """(..., 6, 6) motion action matrices of homogeneous transforms (..., 4, 4)."""
    R, p = H[..., :3, :3], H[..., :3, 3]
    out = np.zeros((*H.shape[:-2], 6, 6))
    out[..., :3, :3] = R
    out[..., 3:, 3:] = R
    out[..., :3, 3:] = _skew(p) @ R
    return out


def _skew(p: np.ndarray) -> np.ndarray:
    out = np.zeros((*p.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -p[..., 2], p[..., 1]
    out[..., 1, 0], out[..., 1, 2] = p[..., 2], -p[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -p[..., 1], p[..., 0]
    return out


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of (..., 3) arrays; np.cross costs tens of microseconds of axis handling."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _motion_cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Spatial motion cross product a x b of (..., 6) motions (linear; angular)."""
    va, wa, vb, wb = a[..., :3], a[..., 3:], b[..., :3], b[..., 3:]
    return np.concatenate([_cross(wa, vb) + _cross(va, wb), _cross(wa, wb)], axis=-1)


def _closure_drift(ws: _SolverCache, kin: dict, bias: dict) -> np.ndarray:
    """(N, 12) relative spatial acceleration of the welded frames at q_ddot = 0.

    Same formula as :func:`puu_pin.kinematics.manifold.closure_drift`, batched. It uses the RNEA
    accelerations ``a_gf``, which include the base acceleration -g: a uniform acceleration field
    is a rigid motion of the whole tree and drops out of the relative acceleration of two frames
    that coincide (the welds are closed to 1e-10 here).
    """
    out = []
    idx = bias["index"]
    for c, (j1, j2) in enumerate(zip(ws.joints1, ws.joints2, strict=True)):
        v1 = bias["vel"][:, idx[j1]] @ ws.x1_inv[c].T
        a1 = bias["acc"][:, idx[j1]] @ ws.x1_inv[c].T
        v2 = bias["vel"][:, idx[j2]] @ ws.x2_inv[c].T
        a2 = bias["acc"][:, idx[j2]] @ ws.x2_inv[c].T
        X = _action(kin["X"][:, c])
        xv2 = _mv(X, v2)
        xa2 = _mv(X, a2)
        out.append(a1 - xa2 + _motion_cross(v1 - xv2, xv2))
    return np.concatenate(out, axis=1)


def _platform_motion(
    ws: _SolverCache, Rf: np.ndarray, bias: dict
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Platform angular velocity, angular and classical linear acceleration at q_ddot = 0.

    World frame, each (N, 3): the bias of the task coordinates.

    Rf (N, 3, 3) is the platform rotation in the world (closed form from the coordinates).
    """
    i = bias["index"][ws.platform_joint]
    Rj = Rf @ ws.platform_placement.rotation.T  # rotation of the platform's parent joint
    acc = bias["acc"][:, i].copy()
    acc[:, :3] += ws.gravity @ Rj  # a_gf -> a (remove the -g base field)
    vf = bias["vel"][:, i] @ ws.xp_inv.T
    af = acc @ ws.xp_inv.T
    classical = af[:, :3] + _cross(vf[:, 3:], vf[:, :3])
    omega = _mv(Rf, vf[:, 3:])
    return omega, _mv(Rf, af[:, 3:]), _mv(Rf, classical)


def _passive_inverse(ws: _SolverCache, Jc: np.ndarray, max_condition: float, offset: int = 0) -> tuple:
    """Inverse of the passive block Jc_p (N, 12, 12) and its scaled 1-norm condition (N,).

    Raises:
        SingularPoseError: At the first sample whose condition exceeds ``max_condition``.
    """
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


def _check_closed(residual: np.ndarray, offset: int = 0) -> None:
    bad = np.flatnonzero(~(residual < CLOSURE_TOLERANCE))
    if bad.size:
        k = int(bad[0])
        raise KinematicsError(
            f"configuration at sample {k + offset} does not close: residual {residual[k]:.3g} "
            f"(tolerance {CLOSURE_TOLERANCE:g}); no forces are computed from it",
            residual=float(residual[k]),
        )


def _multipliers(ws: _SolverCache, Jc: np.ndarray, Jp_inv: np.ndarray, tau: np.ndarray) -> tuple:
    """Solve [S^T, Jc^T] [f; lambda] = tau for every sample: (f (N, 3), lambda (N, 12))."""
    lam = _mtv(Jp_inv, tau[:, ws.pas])  # Jc_p^-T tau_p
    f = tau[:, ws.act] - _mtv(Jc[:, :, ws.act], lam)
    return f, lam


def _reactions(ws: _SolverCache, Q, V, A, lam, W) -> np.ndarray:
    """(N, 15, 6) joint reaction wrenches: RNEA with closure and tool wrenches as external forces."""
    model, data = ws.model, ws.data
    n = Q.shape[0]
    out = np.empty((n, model.nv, 6))
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    tool_frame = model.frames[ws.tool_id]
    for k in range(n):
        pin.forwardKinematics(model, data, Q[k])
        forces = [pin.Force.Zero() for _ in range(model.njoints)]
        for c, cm in enumerate(ws.cms):
            lam_c = pin.Force(lam[k, 6 * c : 6 * c + 6])
            # lambda acts on frame 1 (platform side), its opposite on frame 2 (leg end).
            forces[cm.joint1_id] += cm.joint1_placement.act(lam_c)
            m2 = data.oMi[cm.joint2_id] * cm.joint2_placement
            m1 = data.oMi[cm.joint1_id] * cm.joint1_placement
            forces[cm.joint2_id] -= cm.joint2_placement.act((m2.inverse() * m1).act(lam_c))
        if W is not None:
            # World-frame wrench at the tip point -> the tip's parent joint frame.
            oMj = data.oMi[tool_frame.parentJoint]
            tip = oMj * tool_frame.placement
            w_world = pin.Force(W[k, :3], W[k, 3:] + np.cross(tip.translation, W[k, :3]))
            forces[tool_frame.parentJoint] += oMj.actInv(w_world)
        for j in range(model.njoints):
            fext[j] = forces[j]
        pin.rnea(model, data, Q[k], V[k], A[k], fext)
        for j in range(1, model.njoints):
            out[k, model.joints[j].idx_v] = data.f[j].vector
    return out


def _finish(ws, kin, Q, V, A, tau, W, reactions, max_condition, Jp_inv=None, cond=None):
    Jc = kin["Jc"]
    if Jp_inv is None:
        Jp_inv, cond = _passive_inverse(ws, Jc, max_condition)
    n = Q.shape[0]
    twist = np.zeros((n, 6))
    wrench = np.zeros((n, 6)) if W is None else W
    if W is not None:
        tau = tau - _mtv(kin["Jt"], W)
        twist = _mv(kin["Jt"], V)
    f, lam = _multipliers(ws, Jc, Jp_inv, tau)
    return InverseDynamicsResult(
        force=f,
        closure_wrench=lam.reshape(n, -1, 6),
        condition=cond,
        q=Q,
        q_dot=V,
        q_ddot=A,
        d=Q[:, ws.act],
        d_dot=V[:, ws.act],
        d_ddot=A[:, ws.act],
        tool_wrench=np.array(wrench),
        tool_twist=twist,
        joint_reactions=_reactions(ws, Q, V, A, lam, W) if reactions else None,
        joint_names=ws.joint_names,
    )


# ---------------------------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------------------------
def inverse_dynamics_state(
    mechanism: Mechanism,
    q: np.ndarray,
    q_dot: np.ndarray,
    q_ddot: np.ndarray,
    tool_wrench: np.ndarray | None = None,
    reactions: bool = False,
    max_condition: float = MAX_CONDITION,
) -> InverseDynamicsResult:
    """Actuator forces for given closed states (q, q_dot, q_ddot), each (15,) or (N, 15).

    The state must lie on the closure (configuration closed to 1e-10, which is checked; the
    velocity and acceleration consistent with it, which is the caller's part).

    Args:
        mechanism: The Pinocchio model.
        q: Configurations.
        q_dot: Velocities [m/s, rad/s].
        q_ddot: Accelerations [m/s^2, rad/s^2].
        tool_wrench: (6,) or (N, 6) wrench (force [N]; torque [N m]) on the robot at
            ``drill_tip``, world frame; None for no tool load.
        reactions: Also compute every joint's reaction wrench.
        max_condition: Type II threshold (see :data:`MAX_CONDITION`).

    Raises:
        ValueError: Bad shapes or NaN. KinematicsError: A configuration does not close.
        SingularPoseError: Type II singular sample (its index in the message and ``.index``).
    """
    ws = solver_cache(mechanism)
    nv = ws.model.nv
    Q = _samples("q", q, nv)
    n = Q.shape[0]
    V = _samples("q_dot", q_dot, nv, n)
    A = _samples("q_ddot", q_ddot, nv, n)
    W = _wrench_samples(tool_wrench, n)
    kin = _kinematic_pass(ws, Q, platform=False, tool=W is not None, mass=False)
    _check_closed(kin["residual"])
    tau = np.empty((n, nv))
    for k in range(n):
        tau[k] = pin.rnea(ws.model, ws.data, Q[k], V[k], A[k])
    return _finish(ws, kin, Q, V, A, tau, W, reactions, max_condition)


def inverse_dynamics_sample(
    ws: _SolverCache,
    q: np.ndarray,
    q_dot: np.ndarray,
    q_ddot: np.ndarray,
    tool_wrench: np.ndarray | None = None,
    max_condition: float = MAX_CONDITION,
) -> np.ndarray:
    """Fast path for one state: f (3,) [N].

    No input checks beyond the Type II condition (use :func:`inverse_dynamics_state` for checked
    input); the closure is not verified either, so a simulation can call it on its slightly
    drifted states. ``ws`` is :func:`workspace` of the mechanism; ``tool_wrench`` (6,) as in
    :func:`inverse_dynamics_state`.
    """
    model, data = ws.model, ws.data
    tau = pin.rnea(model, data, q, q_dot, q_ddot)
    pin.computeJointJacobians(model, data, q)
    ws.cms[0].calc(model, data, ws.cds[0])
    ws.cms[1].calc(model, data, ws.cds[1])
    Jc = pin.getConstraintsJacobian(model, data, ws.cms, ws.cds)
    if tool_wrench is not None:
        tau = tau - pin.getFrameJacobian(model, data, ws.tool_id, _LWA).T @ tool_wrench
    # (D Jc_p)^T y = tau_p, lambda = D y: one LAPACK gesv gives y and the LU for the condition
    # estimate (1-norm of (D Jc_p)^T, i.e. the inf-norm condition of D Jc_p).
    jpt = (Jc[:, ws.pas] * ws.row_scale[:, None]).T
    lu, _, y, _ = _gesv(jpt, tau[ws.pas])
    rcond = _gecon(lu, _lange("1", jpt))[0]
    if not rcond * max_condition >= 1.0:
        raise SingularPoseError(f"Type II singularity: condition {1.0 / rcond if rcond else np.inf:.3g}")
    return tau[ws.act] - Jc[:, ws.act].T @ (y * ws.row_scale)


def _lapack():
    from scipy.linalg import lapack

    return lapack.dgesv, lapack.dgecon, lapack.dlange


_gesv, _gecon, _lange = _lapack()


def inverse_dynamics(
    mechanism: Mechanism,
    d: np.ndarray,
    d_dot: np.ndarray,
    d_ddot: np.ndarray,
    tool_wrench: np.ndarray | None = None,
    seed: Pose | np.ndarray | None = None,
    reactions: bool = False,
    max_condition: float = MAX_CONDITION,
) -> InverseDynamicsResult:
    """Actuator forces for actuator displacements, rates and accelerations, (3,) or (N, 3).

    The closed configurations come from the vectorized FK; each one's closure residual is
    checked; q_dot and q_ddot solve the closure exactly with the actuator rows.

    Args:
        mechanism: The Pinocchio model.
        d: Actuator displacements [m].
        d_dot: Actuator rates [m/s].
        d_ddot: Actuator accelerations [m/s^2].
        tool_wrench: (6,) or (N, 6) wrench at ``drill_tip``, world frame (force; torque).
        seed: FK seed pose (continuity along a trajectory).
        reactions: Also compute every joint's reaction wrench.
        max_condition: Type II threshold (see :data:`MAX_CONDITION`).

    Raises:
        ValueError: Bad shapes or NaN (naming the sample). UnreachablePoseError,
            KinematicsError: From the FK (index of the first failing sample) or a configuration
            that does not close. SingularPoseError: Type II singular sample.
    """
    ws = solver_cache(mechanism)
    D = _samples("d", d, 3)
    n = D.shape[0]
    Dd = _samples("d_dot", d_dot, 3, n)
    Ddd = _samples("d_ddot", d_ddot, 3, n)
    W = _wrench_samples(tool_wrench, n)
    if n == 1:  # the kinematics layer's scalar path is ~10x faster than a batch of one
        Q = configuration(mechanism, D[0], seed=seed, verify=False)[None, :]
    else:
        Q = configuration_from_pose(mechanism, fk(mechanism.design, D, seed=seed), D)
    kin = _kinematic_pass(ws, Q, platform=False, tool=W is not None, mass=True)
    _check_closed(kin["residual"])
    Jp_inv, cond = _passive_inverse(ws, kin["Jc"], max_condition)
    Jc_a = kin["Jc"][:, :, ws.act]
    V = np.empty_like(Q)
    V[:, ws.act] = Dd
    V[:, ws.pas] = -_mv(Jp_inv, _mv(Jc_a, Dd))
    bias = _bias_pass(ws, Q, V)
    drift = _closure_drift(ws, kin, bias)
    A = np.empty_like(Q)
    A[:, ws.act] = Ddd
    A[:, ws.pas] = -_mv(Jp_inv, drift + _mv(Jc_a, Ddd))
    tau = _mv(kin["M"], A) + bias["h"]
    return _finish(ws, kin, Q, V, A, tau, W, reactions, max_condition, Jp_inv, cond)


def configurations_of_coordinates(
    mechanism: Mechanism, coords: np.ndarray, check_limits: bool = True
) -> np.ndarray:
    """Closed configurations (N, 15) of task coordinates (N, 3), closed form, no FK.

    Raises:
        UnreachablePoseError: For the first sample out of reach (or limits), with its index.
    """
    design = mechanism.design
    C = _samples("coords", coords, 3)
    names = design.coordinates
    result = solve(design, check_limits=check_limits, **{nm: C[:, k] for k, nm in enumerate(names)})
    if not result.ok.all():
        result.raise_first(scalar=False)
    return configuration_from_pose(mechanism, full_pose(design, C), result.d)


def _task_rows(ws: _SolverCache, kin: dict, C: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """G = dc/dq (N, 3, 15) of the task coordinates, and E^-1 (N, 3, 3) for the 2R1T angles."""
    Jp = kin["Jp"]
    if ws.mobility != "2R1T":
        return Jp[:, :3], None
    ca, sa = np.cos(C[:, 0]), np.sin(C[:, 0])
    cb, sb = np.cos(C[:, 1]), np.sin(C[:, 1])
    # omega = E (alpha_dot, beta_dot, gamma_dot), E = [e_x, Rx e_y, Rx Ry e_z]; its inverse:
    einv = np.zeros((C.shape[0], 3, 3))
    einv[:, 0, 0] = 1.0
    einv[:, 0, 1] = sa * sb / cb
    einv[:, 0, 2] = -ca * sb / cb
    einv[:, 1, 1] = ca
    einv[:, 1, 2] = sa
    einv[:, 2, 1] = -sa / cb
    einv[:, 2, 2] = ca / cb
    G = np.empty((C.shape[0], 3, Jp.shape[2]))
    G[:, :2] = einv[:, :2] @ Jp[:, 3:]
    G[:, 2] = Jp[:, 2]
    return G, einv


def _task_bias(ws, C, einv, omega, omega_dot, lin_acc) -> np.ndarray:
    """(N, 3) c_ddot at q_ddot = 0 (the G_dot q_dot term)."""
    if ws.mobility != "2R1T":
        return lin_acc
    ca, sa = np.cos(C[:, 0]), np.sin(C[:, 0])
    cb, sb = np.cos(C[:, 1]), np.sin(C[:, 1])
    rates = _mv(einv, omega)  # alpha_dot, beta_dot, gamma_dot
    ex = np.broadcast_to([1.0, 0.0, 0.0], C.shape)
    ey = np.stack([0 * ca, ca, sa], axis=-1)  # Rx e_y
    ez = np.stack([sb, -sa * cb, ca * cb], axis=-1)  # Rx Ry e_z
    w_xy = rates[:, :1] * ex + rates[:, 1:2] * ey
    e_dot_r = rates[:, 1:2] * _cross(rates[:, :1] * ex, ey) + rates[:, 2:3] * _cross(w_xy, ez)
    out = np.empty_like(C)
    out[:, :2] = _mv(einv[:, :2], omega_dot - e_dot_r)
    out[:, 2] = lin_acc[:, 2]
    return out


def _solve_task(S: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve the (N, 3, 3) systems dc/dd x = rhs; a singular one is a leg singularity."""
    try:
        return np.linalg.solve(S, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        k = int(np.argmin(np.abs(np.linalg.det(S))))
        err = SingularPoseError(
            f"singular task map dc/dd at sample {k}: the actuators cannot move the coordinates "
            "(Type I, a leg at right angles to its rail)"
        )
        err.index = k
        raise err from None


def inverse_dynamics_pose(
    mechanism: Mechanism,
    coords: np.ndarray,
    coords_dot: np.ndarray,
    coords_ddot: np.ndarray,
    tool_wrench: np.ndarray | None = None,
    check_limits: bool = True,
    reactions: bool = False,
    max_condition: float = MAX_CONDITION,
) -> InverseDynamicsResult:
    """Actuator forces along task coordinates c, c_dot, c_ddot, each (3,) or (N, 3).

    c is (alpha, beta, z) [rad, rad, m] for 2R1T, (x, y, z) [m] for 3T. q comes in closed form
    (no FK); q_dot and q_ddot solve [Jc; G] q_dot = [0; c_dot] and
    [Jc; G] q_ddot = [-drift; c_ddot - G_dot q_dot], G = dc/dq from the ``platform`` Jacobian.

    Raises:
        ValueError: Bad shapes or NaN. UnreachablePoseError: First sample out of reach or of
            the limits (index and reason; limits only with ``check_limits``).
        KinematicsError: A configuration that does not close. SingularPoseError: Type II.
    """
    ws = solver_cache(mechanism)
    C = _samples("coords", coords, 3)
    n = C.shape[0]
    Cd = _samples("coords_dot", coords_dot, 3, n)
    Cdd = _samples("coords_ddot", coords_ddot, 3, n)
    W = _wrench_samples(tool_wrench, n)
    Q = configurations_of_coordinates(mechanism, C, check_limits=check_limits)
    kin = _kinematic_pass(ws, Q, platform=True, tool=W is not None, mass=True)
    _check_closed(kin["residual"])
    Jp_inv, cond = _passive_inverse(ws, kin["Jc"], max_condition)
    G, einv = _task_rows(ws, kin, C)
    # [Jc; G] x = [b; r] by blocks: x_p = -Jc_p^-1 (b + Jc_a x_a) and S x_a = r + G_p Jc_p^-1 b,
    # S = G_a - G_p Jc_p^-1 Jc_a = dc/dd (3 x 3); one 12 x 12 inverse serves velocity,
    # acceleration and multipliers.
    P = Jp_inv @ kin["Jc"][:, :, ws.act]
    G_p = G[:, :, ws.pas]
    S = G[:, :, ws.act] - (G_p @ P)
    V = np.empty_like(Q)
    V[:, ws.act] = _solve_task(S, Cd)
    V[:, ws.pas] = -_mv(P, V[:, ws.act])
    bias = _bias_pass(ws, Q, V)
    drift = _closure_drift(ws, kin, bias)
    omega, omega_dot, lin_acc = _platform_motion(ws, full_pose(mechanism.design, C).rotation(), bias)
    jd = _mv(Jp_inv, drift)
    A = np.empty_like(Q)
    A[:, ws.act] = _solve_task(S, Cdd - _task_bias(ws, C, einv, omega, omega_dot, lin_acc) + _mv(G_p, jd))
    A[:, ws.pas] = -jd - _mv(P, A[:, ws.act])
    tau = _mv(kin["M"], A) + bias["h"]
    return _finish(ws, kin, Q, V, A, tau, W, reactions, max_condition, Jp_inv, cond)


# ---------------------------------------------------------------------------------------------
# Energy and power helpers
# ---------------------------------------------------------------------------------------------
def energies(mechanism: Mechanism, q: np.ndarray, q_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential energy [J] of states (N, 15), by Pinocchio's energy functions.

    The potential is -sum m_b g . c_b (zero at the world origin), gravity -9.81 m/s^2 along z.
    """
    ws = solver_cache(mechanism)
    Q = _samples("q", q, ws.model.nv)
    V = _samples("q_dot", q_dot, ws.model.nv, Q.shape[0])
    kinetic = np.array([pin.computeKineticEnergy(ws.model, ws.data, a, b) for a, b in zip(Q, V, strict=True)])
    potential = np.array([pin.computePotentialEnergy(ws.model, ws.data, a) for a in Q])
    return kinetic, potential


@dataclass(frozen=True)
class Envelope:
    """Force and power envelope over a trajectory.

    Attributes:
        max_abs_force: (3,) max |f_i| over the samples [N].
        rms_force: (3,) RMS of f_i [N].
        peak_power: (3,) max |f_i d_dot_i| [W].
        peak_total_power: Max |f . d_dot| [W].
        mean_power: Mean of f . d_dot [W] (net work per time).
        energy: Net actuator work, trapezoidal integral of f . d_dot dt [J] (NaN without t).
    """

    max_abs_force: np.ndarray
    rms_force: np.ndarray
    peak_power: np.ndarray
    peak_total_power: float
    mean_power: float
    energy: float

    def as_dict(self) -> dict[str, object]:
        """SI values with units in the key names, JSON-ready."""
        return {
            "max_abs_force_N": self.max_abs_force.tolist(),
            "rms_force_N": self.rms_force.tolist(),
            "peak_power_W": self.peak_power.tolist(),
            "peak_total_power_W": self.peak_total_power,
            "mean_power_W": self.mean_power,
            "energy_J": self.energy,
        }


def envelope(result: InverseDynamicsResult, t: np.ndarray | None = None) -> Envelope:
    """Max |f|, RMS f and peak power of an inverse-dynamics result (optionally its work)."""
    f, v = result.force, result.d_dot
    p = f * v
    total = p.sum(axis=1)
    energy = float("nan")
    if t is not None:
        tt = np.asarray(t, dtype=float)
        energy = float(np.sum(0.5 * (total[1:] + total[:-1]) * np.diff(tt)))
    return Envelope(
        max_abs_force=np.max(np.abs(f), axis=0),
        rms_force=np.sqrt(np.mean(f**2, axis=0)),
        peak_power=np.max(np.abs(p), axis=0),
        peak_total_power=float(np.max(np.abs(total))),
        mean_power=float(np.mean(total)),
        energy=energy,
    )
