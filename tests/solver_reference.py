"""Slow reference of the batched inverse dynamics' passes (``puu_pin.dynamics.solver``).

The route as it was before issue 22's fifth round: one Pinocchio call a sample for every
quantity (``getConstraintsJacobian``, ``getFrameJacobian`` of the platform and the tool, oMc1 of
each weld, ``getFrameJacobianTimeVariation`` of the platform, ``pin.rnea``), where the solver now
takes ``data.J`` and ``data.dJ`` and one placement a sample and forms the rest in batched numpy,
and runs one ``pin.rneaInParallel``. :func:`reference_pose_forces` and
:func:`reference_actuator_forces` compose these passes as ``task_space_forces`` and
``joint_space.inverse_dynamics`` did, with the unchanged parts (passive inverse, task rows,
actuator forces) of the package; tests/test_batched_dynamics.py holds the package to them.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from puu_pin.dynamics import solver, task_space
from puu_pin.dynamics.inputs import motion_samples, wrench_samples
from puu_pin.dynamics.joint_space import InverseDynamicsResult, actuator_forces
from puu_pin.dynamics.spatial import mtv, mv
from puu_pin.kinematics import IDENTITY_PRECISION, model_of
from puu_pin.kinematics.vectors import cross

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def kinematic_pass(ws: solver.SolverCache, Q: np.ndarray, platform: bool, tool: bool) -> dict:
    """Jc, residual, each weld's oMc1 ``anchor`` (N, nc, 4, 4) and frame Jacobians, from Pinocchio."""
    model, data, cms, cds = ws.model, ws.data, ws.cms, ws.cds
    n, nv, nc = Q.shape[0], model.nv, len(cms)
    Jc = np.empty((n, 6 * nc, nv))
    residual = np.empty(n)
    anchor = np.empty((n, nc, 4, 4))
    Jp = np.empty((n, 6, nv)) if platform else None
    Jt = np.empty((n, 6, nv)) if tool else None
    for k in range(n):
        pin.computeJointJacobians(model, data, Q[k])
        for cm, cd in zip(cms, cds, strict=True):
            cm.calc(model, data, cd)
        Jc[k] = pin.getConstraintsJacobian(model, data, cms, cds)
        if all(cd.c1Mc2.isIdentity(IDENTITY_PRECISION) for cd in cds):
            residual[k] = IDENTITY_PRECISION
        else:
            residual[k] = solver.weld_residual(np.array([[cd.c1Mc2.homogeneous for cd in cds]]))[0]
        for c, cd in enumerate(cds):
            anchor[k, c] = cd.oMc1.homogeneous
        if platform:
            Jp[k] = pin.getFrameJacobian(model, data, ws.platform_id, LWA)
        if tool:
            Jt[k] = pin.getFrameJacobian(model, data, ws.tool_id, LWA)
    return {"Jc": Jc, "residual": residual, "anchor": anchor, "Jp": Jp, "Jt": Jt}


def motion_pass(ws: solver.SolverCache, Q: np.ndarray, V: np.ndarray, platform: bool) -> dict:
    """World ``dJ`` (N, 6, nv) and the platform frame's ``dJp`` (LOCAL_WORLD_ALIGNED), from Pinocchio."""
    model, data = ws.model, ws.data
    n = Q.shape[0]
    dJ = np.empty((n, 6, model.nv))
    dJp = np.empty((n, 6, model.nv)) if platform else None
    for k in range(n):
        pin.computeJointJacobiansTimeVariation(model, data, Q[k], V[k])
        dJ[k] = data.dJ
        if platform:
            dJp[k] = pin.getFrameJacobianTimeVariation(model, data, ws.platform_id, LWA)
    return {"dJ": dJ, "dJp": dJp}


def rnea_pass(ws: solver.SolverCache, Q: np.ndarray, V: np.ndarray, A: np.ndarray) -> np.ndarray:
    """(N, nv) ``pin.rnea`` a sample."""
    tau = np.empty_like(A)
    for k in range(Q.shape[0]):
        tau[k] = pin.rnea(ws.model, ws.data, Q[k], V[k], A[k])
    return tau


def closure_drift(ws: solver.SolverCache, kin: dict, V: np.ndarray, motion: dict) -> np.ndarray:
    """(N, 6 nc) oMc1^-1 of (dJ1 - dJ2) q_dot for each weld, from its own oMc1."""
    out = np.empty((V.shape[0], 6 * len(ws.weld_signs)))
    for c, signs in enumerate(ws.weld_signs):
        rel = mv(motion["dJ"], V * signs)
        H = kin["anchor"][:, c]
        R, p = H[:, :3, :3], H[:, :3, 3]
        out[:, 6 * c : 6 * c + 3] = mtv(R, rel[:, :3] - cross(p, rel[:, 3:]))
        out[:, 6 * c + 3 : 6 * c + 6] = mtv(R, rel[:, 3:])
    return out


def platform_motion(kin: dict, V: np.ndarray, motion: dict):
    """Platform (omega, omega_dot, classical linear acceleration) from Jp and dJp."""
    bias = mv(motion["dJp"], V)
    return mv(kin["Jp"][:, 3:], V), bias[:, 3:], bias[:, :3]


def reference_pose_forces(mechanism, C, Cd, Cdd, tool_wrench=None, reactions=False) -> InverseDynamicsResult:
    """``inverse_dynamics_pose`` through the reference passes."""
    C, Cd, Cdd = motion_samples(("coords", "coords_dot", "coords_ddot"), (C, Cd, Cdd), 3)
    Q = model_of(mechanism).coordinate_configurations(C, True)
    ws = solver.solver_cache(mechanism)
    W = wrench_samples(tool_wrench, C.shape[0])
    kin = kinematic_pass(ws, Q, True, W is not None)
    solver.check_closed(kin["residual"])
    Jp_inv, cond = solver.passive_inverse(ws, kin["Jc"], solver.MAX_CONDITION)
    G, einv = task_space._task_rows(ws, kin, C)
    P = Jp_inv @ kin["Jc"][:, :, ws.act]
    G_p = G[:, :, ws.pas]
    S = G[:, :, ws.act] - (G_p @ P)
    V = np.empty_like(Q)
    S_inv = task_space._task_inverse(S)
    V[:, ws.act] = mv(S_inv, Cd)
    V[:, ws.pas] = -mv(P, V[:, ws.act])
    rates = motion_pass(ws, Q, V, platform=True)
    drift = closure_drift(ws, kin, V, rates)
    omega, omega_dot, lin_acc = platform_motion(kin, V, rates)
    jd = mv(Jp_inv, drift)
    A = np.empty_like(Q)
    bias = task_space._task_bias(ws, C, einv, omega, omega_dot, lin_acc)
    A[:, ws.act] = mv(S_inv, Cdd - bias + mv(G_p, jd))
    A[:, ws.pas] = -jd - mv(P, A[:, ws.act])
    tau = rnea_pass(ws, Q, V, A)
    return actuator_forces(ws, kin, (Q, V, A), tau, W, reactions, (Jp_inv, cond))


def reference_actuator_forces(
    mechanism, D, Dd, Ddd, tool_wrench=None, reactions=False
) -> InverseDynamicsResult:
    """``joint_space.inverse_dynamics`` (actuator coordinates) through the reference passes."""
    D, Dd, Ddd = motion_samples(("d", "d_dot", "d_ddot"), (D, Dd, Ddd), 3)
    ws = solver.solver_cache(mechanism)
    W = wrench_samples(tool_wrench, D.shape[0])
    Q = model_of(mechanism).configuration(D, verify=False)
    kin = kinematic_pass(ws, Q, False, W is not None)
    solver.check_closed(kin["residual"])
    Jp_inv, cond = solver.passive_inverse(ws, kin["Jc"], solver.MAX_CONDITION)
    Jc_a = kin["Jc"][:, :, ws.act]
    V = np.empty_like(Q)
    V[:, ws.act] = Dd
    V[:, ws.pas] = -mv(Jp_inv, mv(Jc_a, Dd))
    drift = closure_drift(ws, kin, V, motion_pass(ws, Q, V, platform=False))
    A = np.empty_like(Q)
    A[:, ws.act] = Ddd
    A[:, ws.pas] = -mv(Jp_inv, drift + mv(Jc_a, Ddd))
    tau = rnea_pass(ws, Q, V, A)
    return actuator_forces(ws, kin, (Q, V, A), tau, W, reactions, (Jp_inv, cond))
