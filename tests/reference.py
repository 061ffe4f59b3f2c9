"""Slow, obviously correct references: Newton on the FULL Pinocchio closure (15 unknowns).

The fast closed forms in puu_pin are tested against these. Nothing here uses puu_pin's
kinematics: only the Pinocchio model, its constraint Jacobian and its frame Jacobians.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from puu_pin.description.mechanism import Mechanism, closure_residual, constraint_jacobian
from puu_pin.kinematics.pose import angles_xyz

# d log6(c1Mc2) / dq = -Jc near closure: Pinocchio's Jc = J1 - 1X2 J2 is the velocity of frame
# 1 relative to frame 2, the residual measures frame 2 relative to frame 1.


def _capped(step: np.ndarray, cap: float = 0.1) -> np.ndarray:
    """Damp a Newton step to at most ``cap`` in any coordinate (rad or m)."""
    return step / max(1.0, float(np.max(np.abs(step))) / cap)


def _task(mechanism: Mechanism, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Independent coordinates of the platform at q and their Jacobian (3, nv)."""
    model, data = mechanism.model, mechanism.data
    fid = model.getFrameId("platform")
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    M = data.oMf[fid]
    Jp = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    alpha, beta, _gamma = angles_xyz(M.rotation)
    if mechanism.design.mobility == "2R1T":
        # omega = e_x alpha_dot + Rx(alpha) e_y beta_dot + R e_z gamma_dot
        E = np.column_stack([[1.0, 0, 0], [0, np.cos(alpha), np.sin(alpha)], M.rotation[:, 2]])
        rates = np.linalg.solve(E, Jp[3:])
        return np.array([alpha, beta, M.translation[2]]), np.vstack([rates[:2], Jp[2]])
    return M.translation.copy(), Jp[:3]


def closure_newton_ik(mechanism: Mechanism, coords, q0: np.ndarray | None = None, tol: float = 1e-13):
    """q closing the loops with the platform at the given independent coordinates."""
    model = mechanism.model
    q = pin.neutral(model) if q0 is None else q0.copy()
    target = np.asarray(coords, dtype=float)
    for _ in range(100):
        value, Jt = _task(mechanism, q)
        res = np.concatenate([closure_residual(mechanism, q), value - target])
        if np.max(np.abs(res)) < tol:
            return q
        K = np.vstack([-constraint_jacobian(mechanism, q), Jt])
        q = pin.integrate(model, q, _capped(-np.linalg.solve(K, res)))
    raise RuntimeError(f"reference Newton did not converge: residual {np.max(np.abs(res))}")


def closure_newton_fk(mechanism: Mechanism, d, q0: np.ndarray | None = None, tol: float = 1e-13):
    """q closing the loops with the actuators at d (Newton on the 12 closure + 3 actuator equations)."""
    model = mechanism.model
    q = pin.neutral(model) if q0 is None else q0.copy()
    S = np.zeros((3, model.nv))
    S[np.arange(3), mechanism.actuated_v] = 1.0
    for _ in range(100):
        res = np.concatenate([closure_residual(mechanism, q), q[mechanism.actuated_q] - np.asarray(d)])
        if np.max(np.abs(res)) < tol:
            return q
        K = np.vstack([-constraint_jacobian(mechanism, q), S])
        q = pin.integrate(model, q, _capped(-np.linalg.solve(K, res)))
    raise RuntimeError(f"reference Newton did not converge: residual {np.max(np.abs(res))}")


def platform_coordinates(mechanism: Mechanism, q: np.ndarray) -> np.ndarray:
    """Full pose (x, y, z, alpha, beta, gamma) of ``platform`` at q, from Pinocchio."""
    model, data = mechanism.model, mechanism.data
    pin.framesForwardKinematics(model, data, q)
    M = data.oMf[model.getFrameId("platform")]
    return np.concatenate([M.translation, angles_xyz(M.rotation)])
