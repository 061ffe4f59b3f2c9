"""One inverse-dynamics sample from actuator states: the fast path of ``Robot.inverse_dynamics``.

The same mathematics as :func:`puu_pin.dynamics.joint_space.inverse_dynamics` for one sample
(d, d_dot, d_ddot): the closed q from the kinematics layer's compiled FK kernel, Pinocchio's
closure Jacobian, Jacobian time variation and RNEA on the solver's own data, and the small
linear algebra in the compiled kernels of :mod:`puu_pin.dynamics.compiled_joint_space`. The
passive block is inverted once and serves q_dot, q_ddot and the multipliers. Everything
constant (the closure models and datas as Python objects, the packed indices, the FK kernel
and its parameters, work arrays) is built once per mechanism, and a call makes no Python call
it can do without (each costs 0.3-1 us, as much as the arithmetic).

It answers only what it can answer exactly as the batched route does. For anything else (arrays
of another shape or type, a pose that fails, a non-finite rate, a weld not clearly closed, a
Type II pose) :func:`sample_forces` returns None and the caller runs the batched route, which
gives the result or the typed error. The welds are checked with
``c1Mc2.isIdentity(IDENTITY_PRECISION)``, which implies the batched route's weld residual below
its tolerance (see :func:`puu_pin.kinematics.manifold.clearly_closed`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from puu_pin.description import Mechanism
from puu_pin.dynamics.solver import LWA, MAX_CONDITION, SolverCache, solver_cache
from puu_pin.kinematics import IDENTITY_PRECISION, compiled_pose_kernel

FLOAT = np.dtype(float)


@dataclass
class _Workspace:
    """The constant parts of the one-sample path of one mechanism."""

    ws: SolverCache
    kernels: Any  # the module compiled_joint_space (numba, imported on first use)
    fk: tuple  # compiled_pose_kernel(design): (kernel, p, tol, iterations, angle_step)
    closures: tuple  # ((cm, cd), (cm, cd)) as Python objects
    ci: np.ndarray  # SolverCache.ci
    leg_q: np.ndarray
    # work arrays, overwritten by every call (as the solver's Pinocchio data is)
    pose: np.ndarray
    q: np.ndarray
    W: np.ndarray  # the kernels' work array: Jc_p^-1, q_dot, q_ddot, the row scaling
    v: np.ndarray  # its row q_dot
    a: np.ndarray  # its row q_ddot


def _workspace(mechanism: Mechanism) -> _Workspace:
    cached = mechanism.__dict__.get("_one_sample_workspace")
    if cached is None:
        # lazy: numba (about 0.3 s to import) stays out of ``import puu_pin.dynamics``
        from puu_pin.dynamics import compiled_joint_space as kernels

        ws = solver_cache(mechanism)
        nv, nr = ws.model.nv, ws.pas.size
        W = np.zeros((nr + 3, nv))
        W[nr + 2, :nr] = ws.row_scale
        cached = _Workspace(
            ws=ws,
            kernels=kernels,
            fk=compiled_pose_kernel(mechanism.design),
            closures=tuple((ws.cms[k], ws.cds[k]) for k in range(len(ws.cms))),
            ci=ws.ci,
            leg_q=np.ascontiguousarray(mechanism.leg_q, dtype=np.int64),
            pose=np.empty(6),
            q=np.empty(ws.model.nq),
            W=W,
            v=W[nr],
            a=W[nr + 1],
        )
        mechanism.__dict__["_one_sample_workspace"] = cached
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
        return None  # the kernels hold the nominal closed form; the batched route takes the rest
    w = mechanism.__dict__.get("_one_sample_workspace") or _workspace(mechanism)
    if tool_wrench is not None and not (_is_vector(tool_wrench, 6) and np.isfinite(tool_wrench).all()):
        return None
    ws, kernels = w.ws, w.kernels
    model, data = ws.model, ws.data
    q, W, ci = w.q, w.W, w.ci
    solve_pose, p, tol, iterations, angle_step = w.fk
    if solve_pose(p, d, w.leg_q, w.pose, q, tol, iterations, angle_step):
        return None  # not OK (0): the pose needs the Python route
    (cm0, cd0), (cm1, cd1) = w.closures
    pin.computeJointJacobians(model, data, q)
    cm0.calc(model, data, cd0)
    cm1.calc(model, data, cd1)
    if not (cd0.c1Mc2.isIdentity(IDENTITY_PRECISION) and cd1.c1Mc2.isIdentity(IDENTITY_PRECISION)):
        return None
    Jc = pin.getConstraintsJacobian(model, data, ws.cms, ws.cds)
    if tool_wrench is not None:
        Jt = pin.getFrameJacobian(model, data, ws.tool_id, LWA)
    if kernels.velocity_kernel(Jc, d_dot, d_ddot, ci, max_condition, W):
        return None  # not OK (0): a non-finite rate or a Type II pose
    v = w.v
    pin.computeJointJacobiansTimeVariation(model, data, q, v)
    kernels.acceleration_kernel(data.dJ, cd0.oMc1.homogeneous, cd1.oMc1.homogeneous, Jc, d_ddot, ci, W)
    tau = pin.rnea(model, data, q, v, w.a)
    if tool_wrench is not None:
        tau = tau - Jt.T @ tool_wrench
    return kernels.forces_kernel(tau, Jc, ci, W)


def _is_vector(a, n: int) -> bool:
    return type(a) is np.ndarray and a.shape == (n,) and a.dtype == FLOAT
