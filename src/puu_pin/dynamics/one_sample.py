"""One inverse-dynamics sample from actuator states: the fast path of ``Robot.inverse_dynamics``.

The same result as :func:`puu_pin.dynamics.joint_space.inverse_dynamics` for one sample
(d, d_dot, d_ddot), by another route: the kinematics layer's closed-form motion of the nominal
legs (:func:`puu_pin.kinematics.compiled_motion.leg_motion`, one compiled call) gives the closed
q, q_dot, q_ddot, G = dq/dd (nv x 3) and the tool tip's twist per actuator rate; then one
``pin.rnea`` gives tau, and the power balance the forces,

    f = G^T (tau - J_tool^T w) = G^T tau - (J_tool G)^T w,

which is the multiplier route's f = tau_a - Jc_a^T Jc_p^-T tau_p (the actuated rows of G are the
identity and its passive rows -Jc_p^-1 Jc_a, so G^T tau is that expression). No Pinocchio
Jacobian is needed. Everything constant (the parameters, the tool offset, work arrays and their
views) is built once per mechanism, and a call makes no Python call it can do without (each costs
0.3-1 us, as much as the arithmetic).

It answers only what it can answer exactly as the batched route does. For anything else (arrays
of another shape or type, an as-built design, a pose the FK kernel leaves to the Python route, a
non-finite rate, a weld not clearly closed, a Type II pose or one within a relative 1e-4 of the
threshold) :func:`sample_forces` returns None and the caller runs the batched route, which gives
the result or the typed error. The kernel's Type II figure is the batched route's (the 1-norm
condition of the scaled passive closure block, see the kinematics kernel's docstring). The
kernel checks the welds as ``c1Mc2.isIdentity(IDENTITY_PRECISION)`` does, on the legs' own
frames, which implies the batched route's weld residual below its tolerance (see
:func:`puu_pin.kinematics.manifold.clearly_closed`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from puu_pin.description import Mechanism
from puu_pin.dynamics.solver import MAX_CONDITION, SolverCache, solver_cache
from puu_pin.kinematics import IDENTITY_PRECISION, compiled_pose_kernel

FLOAT = np.dtype(float)


@dataclass
class _Workspace:
    """The constant parts of the one-sample path of one mechanism."""

    ws: SolverCache
    kernel: Any  # kinematics.compiled_motion.leg_motion (numba, imported on first use)
    p: np.ndarray  # compiled_motion.motion_parameters
    max_condition: float
    # the work array, overwritten by every call (as the solver's Pinocchio data is), and views
    W: np.ndarray  # the kernel's output: G^T, q_dot, q_ddot, the tool map, the condition, q
    q: np.ndarray
    Gt: np.ndarray  # G^T (3, nv)
    v: np.ndarray  # q_dot
    a: np.ndarray  # q_ddot
    tool: np.ndarray  # (3, 6): row k the tool tip's world twist per unit d_dot_k


def tool_offset(mechanism: Mechanism) -> np.ndarray:
    """``drill_tip``'s origin from leg 1's distal U-joint centre, in that leg's end frame [m].

    A constant of the tree (the platform rides on leg 1's end); read from the model's placements.
    """
    model = mechanism.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    tip = data.oMf[model.getFrameId("drill_tip")]
    return data.oMi[model.getJointId("distal_1b")].actInv(tip).translation.copy()


def _workspace(mechanism: Mechanism, max_condition: float = MAX_CONDITION) -> _Workspace:
    """The mechanism's workspace (built on first use), its Type II threshold set to ``max_condition``."""
    cached = mechanism.__dict__.get("_one_sample_workspace")
    if cached is None:
        # lazy: numba (about 0.3 s to import) stays out of ``import puu_pin.dynamics``
        from puu_pin.kinematics import compiled_motion

        ws = solver_cache(mechanism)
        _solve, p, tol, iterations, angle_step = compiled_pose_kernel(mechanism.design)
        nv = ws.model.nv
        W = np.zeros(compiled_motion.W_SIZE)
        g, v, a, t = (
            compiled_motion.G_ROWS,
            compiled_motion.V_ROW,
            compiled_motion.A_ROW,
            compiled_motion.TOOL_ROWS,
        )
        settings = (tol, iterations, angle_step, max_condition, IDENTITY_PRECISION)
        cached = _Workspace(
            ws=ws,
            kernel=compiled_motion.leg_motion,
            p=compiled_motion.motion_parameters(p, tool_offset(mechanism), settings, mechanism.leg_q),
            max_condition=max_condition,
            W=W,
            q=W[compiled_motion.Q : compiled_motion.Q + nv],
            Gt=W[g : g + 3 * nv].reshape(3, nv),
            v=W[v : v + nv],
            a=W[a : a + nv],
            tool=W[t : t + 18].reshape(3, 6),
        )
        mechanism.__dict__["_one_sample_workspace"] = cached
    elif cached.max_condition != max_condition:
        from puu_pin.kinematics import compiled_motion

        cached.p[compiled_motion.P_SETTINGS + 3] = cached.max_condition = max_condition
    return cached


def sample_forces(
    mechanism: Mechanism,
    d: np.ndarray,
    d_dot: np.ndarray,
    d_ddot: np.ndarray,
    tool_wrench: np.ndarray | None = None,
    max_condition: float = MAX_CONDITION,
) -> np.ndarray | None:
    """Actuator forces f (3,) [N] for one sample d [m], d_dot [m/s], d_ddot [m/s^2], each (3,).

    Args:
        mechanism: The Pinocchio model.
        d: (3,) float array of actuator displacements [m].
        d_dot: (3,) actuator rates [m/s].
        d_ddot: (3,) actuator accelerations [m/s^2].
        tool_wrench: None or a (6,) float array (force [N]; torque [N m]) on the robot at
            ``drill_tip``, world frame.
        max_condition: Type II threshold, as in the batched route.

    Returns:
        f, equal to ``inverse_dynamics(...).force[0]`` to rounding; None where the batched route
        must answer (see the module docstring).
    """
    # the checks of _is_vector, written out: a call costs as much as the test
    if (
        not (
            type(d) is np.ndarray
            and type(d_dot) is np.ndarray
            and type(d_ddot) is np.ndarray
            and d.shape == d_dot.shape == d_ddot.shape == (3,)
            and d.dtype == d_dot.dtype == d_ddot.dtype == FLOAT
        )
        or mechanism.design.as_built
    ):
        return None  # the kernel holds the nominal closed form; the batched route takes the rest
    w = mechanism.__dict__.get("_one_sample_workspace")
    if w is None or w.max_condition != max_condition:
        w = _workspace(mechanism, max_condition)
    if tool_wrench is not None and not (_is_vector(tool_wrench, 6) and np.isfinite(tool_wrench).all()):
        return None
    if w.kernel(w.p, d, d_dot, d_ddot, w.W):
        return None  # not OK (0): the pose, a rate, a weld or the Type II test needs the batched route
    model, data = w.ws.model, w.ws.data
    tau = pin.rnea(model, data, w.q, w.v, w.a)
    f = w.Gt.dot(tau)  # .dot: half the call cost of @ on these sizes
    if tool_wrench is not None:
        f -= w.tool @ tool_wrench
    return f


def _is_vector(a, n: int) -> bool:
    return type(a) is np.ndarray and a.shape == (n,) and a.dtype == FLOAT
