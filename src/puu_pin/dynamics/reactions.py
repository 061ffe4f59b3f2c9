"""Joint reaction wrenches of the closed loop: one RNEA a sample with the closure and tool wrenches.

The reaction of tree joint j is Pinocchio's ``data.f[j]`` of an RNEA run with the closure
multipliers lambda and the tool wrench applied as external forces (see
:mod:`puu_pin.dynamics.joint_space` for the frames). The external forces act on three joints
only (the welds' two ends and the tool's body); they are formed for every sample at once in
numpy from the joint placements of one forward-kinematics pass, so the only Python loops left
are the two passes of Pinocchio calls (FK, then RNEA with the forces and the read-out of
``data.f``). The route it replaced, the same spatial algebra with Pinocchio's ``SE3`` and
``Force`` objects a sample (6x slower), is the reference of the tests
(``tests/reactions_reference.py``): the same wrenches to rounding (the products summed in
another order).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from puu_pin.dynamics.solver import SolverCache
from puu_pin.kinematics.vectors import cross


# The products as Eigen forms them for 3 x 3 operands: each entry summed over k = 0, 1, 2 in
# that order, no fused multiply-add (numpy's matmul may hand stacks to BLAS, which sums and
# rounds otherwise); so the wrenches have the bits of Pinocchio's SE3 and Force algebra.
def _mv(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R @ v for (..., 3, 3) and (..., 3)."""
    return R[..., :, 0] * v[..., None, 0] + R[..., :, 1] * v[..., None, 1] + R[..., :, 2] * v[..., None, 2]


def _mtv(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R^T @ v for (..., 3, 3) and (..., 3)."""
    return R[..., 0, :] * v[..., 0, None] + R[..., 1, :] * v[..., 1, None] + R[..., 2, :] * v[..., 2, None]


def _mm(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A @ B for (..., 3, 3) operands."""
    return (
        A[..., :, 0, None] * B[..., None, 0, :]
        + A[..., :, 1, None] * B[..., None, 1, :]
        + A[..., :, 2, None] * B[..., None, 2, :]
    )


def _act(R: np.ndarray, p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(N, 6) forces f (linear; angular) moved by placements (R, p): Pinocchio's ``SE3.act(Force)``."""
    lin = _mv(R, f[:, :3])
    return np.concatenate([lin, _mv(R, f[:, 3:]) + cross(np.broadcast_to(p, lin.shape), lin)], axis=1)


def _act_inv(R: np.ndarray, p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(N, 6) forces f expressed in the frames (R, p) (N, 3, 3), (N, 3): ``SE3.actInv(Force)``."""
    return np.concatenate([_mtv(R, f[:, :3]), _mtv(R, f[:, 3:] - cross(p, f[:, :3]))], axis=1)


def external_forces(
    ws: SolverCache, placement: dict[int, np.ndarray], lam: np.ndarray, W: np.ndarray | None
) -> dict[int, np.ndarray]:
    """The closure and tool wrenches as external forces (N, 6) on their joints, LOCAL joint frames.

    Args:
        ws: The solver cache.
        placement: Joint id -> (N, 4, 4) world placements oMi of the welds' joints (and of the
            tool's joint when ``W`` is given).
        lam: (N, 6 nc) closure multipliers, LOCAL frame of each weld's frame 1 (platform side).
        W: (N, 6) tool wrenches at ``drill_tip``, world frame, or None.
    """
    model = ws.model
    forces: dict[int, np.ndarray] = {}

    def add(joint: int, value: np.ndarray) -> None:
        forces[joint] = value if joint not in forces else forces[joint] + value

    for c, cm in enumerate(ws.cms):
        lam_c = lam[:, 6 * c : 6 * c + 6]
        p1, p2 = cm.joint1_placement, cm.joint2_placement
        # lambda acts on frame 1 (platform side), its opposite on frame 2 (the leg's end).
        add(cm.joint1_id, _act(p1.rotation, p1.translation, lam_c))
        H1, H2 = placement[cm.joint1_id], placement[cm.joint2_id]
        # m = oMi * placement: (R_i R_p, R_i t_p + t_i); m2^-1 = (R2^T, -(R2^T t2)).
        R1 = _mm(H1[:, :3, :3], p1.rotation)
        t1 = _mv(H1[:, :3, :3], p1.translation) + H1[:, :3, 3]
        R2 = _mm(H2[:, :3, :3], p2.rotation)
        t2 = _mv(H2[:, :3, :3], p2.translation) + H2[:, :3, 3]
        R2t = np.swapaxes(R2, 1, 2)
        moved = _act(_mm(R2t, R1), _mv(R2t, t1) + -_mv(R2t, t2), lam_c)
        add(cm.joint2_id, -_act(p2.rotation, p2.translation, moved))
    if W is not None:
        frame = model.frames[ws.tool_id]
        H = placement[frame.parentJoint]
        R, p = H[:, :3, :3], H[:, :3, 3]
        tip = _mv(R, frame.placement.translation) + p
        w_world = np.concatenate([W[:, :3], W[:, 3:] + cross(tip, W[:, :3])], axis=1)
        add(frame.parentJoint, _act_inv(R, p, w_world))
    return forces


def joint_reactions(
    ws: SolverCache, Q: np.ndarray, V: np.ndarray, A: np.ndarray, lam: np.ndarray, W: np.ndarray | None
) -> np.ndarray:
    """(N, nv, 6) joint reaction wrenches [N; N m], LOCAL joint frames, in the order of v.

    Args:
        ws: The solver cache (its model's gravity is used).
        Q: (N, nq) closed configurations.
        V: (N, nv) their rates [m/s, rad/s].
        A: (N, nv) their accelerations [m/s^2, rad/s^2].
        lam: (N, 6 nc) closure multipliers (:class:`~puu_pin.dynamics.joint_space.InverseDynamicsResult`'s
            ``closure_wrench`` flattened).
        W: (N, 6) tool wrenches at ``drill_tip``, world frame, or None.
    """
    model, data = ws.model, ws.data
    n = Q.shape[0]
    joints = {*ws.joints1, *ws.joints2}
    if W is not None:
        joints.add(model.frames[ws.tool_id].parentJoint)
    order = sorted(joints)
    H = np.empty((len(order), n, 4, 4))
    fk, oMi = pin.forwardKinematics, data.oMi
    for k in range(n):
        fk(model, data, Q[k])
        for s, j in enumerate(order):
            H[s, k] = oMi[j].homogeneous
    forces = external_forces(ws, dict(zip(order, H, strict=True)), lam, W)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    out = np.empty((n, model.nv, 6))
    # data.f[j] for j = 1 .. njoints - 1 goes to the row of the joint's v index.
    rows = np.array([model.joints[j].idx_v for j in range(1, model.njoints)])
    loaded = [(j, forces[j]) for j in sorted(forces)]
    rnea, Force, f = pin.rnea, pin.Force, data.f
    for k in range(n):
        for j, value in loaded:
            fext[j] = Force(value[k])
        rnea(model, data, Q[k], V[k], A[k], fext)
        out[k, rows] = [x.vector for x in f.tolist()[1:]]
    return out


__all__ = ["external_forces", "joint_reactions"]
