"""Slow reference of the joint reactions (``puu_pin.dynamics.reactions.joint_reactions``).

:func:`reference_reactions` is the route as first written (before issue 22's third round):
Pinocchio's ``SE3`` and ``Force`` objects a sample for the closure and tool wrenches, then one
RNEA with them. tests/test_reactions.py holds the batched route to it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from puu_pin.dynamics import SolverCache


def reference_reactions(ws: SolverCache, Q, V, A, lam, W) -> np.ndarray:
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
