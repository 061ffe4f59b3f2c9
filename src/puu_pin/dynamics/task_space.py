"""Inverse dynamics of the closed loop along task coordinates: no FK, q in closed form.

For task coordinates c, (alpha, beta, z) [rad, rad, m] for 2R1T or (x, y, z) [m] for 3T, the
actuator rows S of the joint-space form (:mod:`puu_pin.dynamics.joint_space`) are replaced by
``G = dc/dq`` built from the ``platform`` frame Jacobian, and the bias ``G_dot q_dot`` from its
acceleration: q_dot and q_ddot solve

    [Jc; G] q_dot = [0; c_dot],      [Jc; G] q_ddot = [-drift; c_ddot - G_dot q_dot].

Input is checked: shapes, NaN, reach and limits (first bad sample index and the reason),
closure residual of every configuration (< 1e-10) and Type II conditioning.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from puu_pin.description import Mechanism
from puu_pin.dynamics.blocks import closed_blocks
from puu_pin.dynamics.inputs import motion_samples, samples, wrench_samples
from puu_pin.dynamics.joint_space import InverseDynamicsResult, actuator_forces, concatenate
from puu_pin.dynamics.solver import (
    MAX_CONDITION,
    SolverCache,
    closure_drift,
    motion_pass,
    platform_motion,
    rnea_pass,
    solver_cache,
)
from puu_pin.dynamics.spatial import mv
from puu_pin.dynamics.trajectory import Trajectory
from puu_pin.exceptions import SingularPoseError
from puu_pin.kinematics import model_of
from puu_pin.kinematics.vectors import cross


def configurations_of_coordinates(
    mechanism: Mechanism, coords: ArrayLike, check_limits: bool = True
) -> np.ndarray:
    """Closed configurations (N, 15) of task coordinates (N, 3): the mechanism's kinematic model's.

    Closed form for a nominal design (no FK); the as-built closure for a design with deviations.

    Raises:
        UnreachablePoseError: For the first sample out of reach (or limits), with its index.
    """
    return model_of(mechanism).coordinate_configurations(samples("coords", coords, 3), check_limits)


def _task_rows(ws: SolverCache, kin: dict, C: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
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
    rates = mv(einv, omega)  # alpha_dot, beta_dot, gamma_dot
    ex = np.broadcast_to([1.0, 0.0, 0.0], C.shape)
    ey = np.stack([0 * ca, ca, sa], axis=-1)  # Rx e_y
    ez = np.stack([sb, -sa * cb, ca * cb], axis=-1)  # Rx Ry e_z
    w_xy = rates[:, :1] * ex + rates[:, 1:2] * ey
    e_dot_r = rates[:, 1:2] * cross(rates[:, :1] * ex, ey) + rates[:, 2:3] * cross(w_xy, ez)
    out = np.empty_like(C)
    out[:, :2] = mv(einv[:, :2], omega_dot - e_dot_r)
    out[:, 2] = lin_acc[:, 2]
    return out


def _task_inverse(S: np.ndarray, offset: int = 0) -> np.ndarray:
    """(N, 3, 3) inverses of the task maps dc/dd (one LU each serves q_dot and q_ddot).

    A singular one is a leg singularity: the error names the sample of smallest |det|
    (``offset`` added: the first of its block).
    """
    try:
        return np.linalg.inv(S)
    except np.linalg.LinAlgError:
        k = offset + int(np.argmin(np.abs(np.linalg.det(S))))
        err = SingularPoseError(
            f"singular task map dc/dd at sample {k}: the actuators cannot move the coordinates "
            "(Type I, a leg at right angles to its rail)"
        )
        err.index = k
        raise err from None


def inverse_dynamics_pose(
    mechanism: Mechanism,
    coords: ArrayLike | Trajectory,
    coords_dot: ArrayLike | None = None,
    coords_ddot: ArrayLike | None = None,
    tool_wrench: ArrayLike | None = None,
    check_limits: bool = True,
    reactions: bool = False,
    max_condition: float = MAX_CONDITION,
) -> InverseDynamicsResult:
    """Actuator forces along task coordinates c, c_dot, c_ddot, each (3,) or (N, 3), or a Trajectory.

    c is (alpha, beta, z) [rad, rad, m] for 2R1T, (x, y, z) [m] for 3T. q comes in closed form
    (no FK); q_dot and q_ddot solve [Jc; G] q_dot = [0; c_dot] and
    [Jc; G] q_ddot = [-drift; c_ddot - G_dot q_dot], G = dc/dq from the ``platform`` Jacobian.

    Args:
        mechanism: The Pinocchio model.
        coords: Task coordinates c, or a :class:`~puu_pin.dynamics.trajectory.Trajectory`
            whose coordinates, rates and accelerations are used (then leave the next two None).
        coords_dot: c_dot [rad/s, m/s].
        coords_ddot: c_ddot [rad/s^2, m/s^2].
        tool_wrench: (6,) or (N, 6) wrench (force [N]; torque [N m]) on the robot at
            ``drill_tip``, world frame; None for no tool load.
        check_limits: Check the stroke and U-joint limits (reach is always checked).
        reactions: Also compute every joint's reaction wrench.
        max_condition: Type II threshold (see :data:`~puu_pin.dynamics.solver.MAX_CONDITION`).

    Raises:
        ValueError: Bad shapes or NaN. UnreachablePoseError: First sample out of reach or of
            the limits (index and reason; limits only with ``check_limits``).
        KinematicsError: A configuration that does not close. SingularPoseError: Type II.
    """
    if isinstance(coords, Trajectory):
        coords, coords_dot, coords_ddot = coords.coords, coords.coords_dot, coords.coords_ddot
    C, Cd, Cdd = motion_samples(("coords", "coords_dot", "coords_ddot"), (coords, coords_dot, coords_ddot), 3)
    model = model_of(mechanism)
    Q = model.coordinate_configurations(C, check_limits)
    return task_space_forces(mechanism, (C, Cd, Cdd), Q, tool_wrench, reactions, max_condition)


def task_space_forces(
    mechanism: Mechanism,
    motion: tuple[np.ndarray, np.ndarray, np.ndarray],
    Q: np.ndarray,
    tool_wrench: ArrayLike | None = None,
    reactions: bool = False,
    max_condition: float = MAX_CONDITION,
) -> InverseDynamicsResult:
    """The forces of :func:`inverse_dynamics_pose` for given closed configurations.

    Args:
        mechanism: The Pinocchio model.
        motion: (c, c_dot, c_ddot), each (N, 3), checked.
        Q: (N, nq) closed configurations at c (checked to 1e-10 here).
        tool_wrench: As :func:`inverse_dynamics_pose`.
        reactions: Also compute every joint's reaction wrench.
        max_condition: Type II threshold.
    """
    C, Cd, Cdd = motion
    ws = solver_cache(mechanism)
    W = wrench_samples(tool_wrench, C.shape[0])

    def block(rows: slice, kin: dict, passive: tuple[np.ndarray, np.ndarray]) -> InverseDynamicsResult:
        w = None if W is None else W[rows]
        block_motion = (C[rows], Cd[rows], Cdd[rows])
        states = (Q[rows], V[rows], A[rows])
        return _task_block(ws, block_motion, states, w, kin, passive, reactions, rows.start)

    V, A = np.empty_like(Q), np.empty_like(Q)  # the blocks fill their rows
    return concatenate(closed_blocks(ws, Q, True, W is not None, max_condition, block), (Q, V, A))


def _task_block(
    ws: SolverCache,
    motion: tuple[np.ndarray, np.ndarray, np.ndarray],
    states: tuple[np.ndarray, np.ndarray, np.ndarray],
    W: np.ndarray | None,
    kin: dict,
    passive: tuple[np.ndarray, np.ndarray],
    reactions: bool,
    offset: int,
) -> InverseDynamicsResult:
    """The forces of one block of :func:`task_space_forces` (its first sample is ``offset``).

    ``states`` are the block's rows of Q and of the V, A it fills.
    """
    C, Cd, Cdd = motion
    Q, V, A = states
    Jp_inv = passive[0]
    G, einv = _task_rows(ws, kin, C)
    # [Jc; G] x = [b; r] by blocks: x_p = -Jc_p^-1 (b + Jc_a x_a) and S x_a = r + G_p Jc_p^-1 b,
    # S = G_a - G_p Jc_p^-1 Jc_a = dc/dd (3 x 3); one 12 x 12 inverse serves velocity,
    # acceleration and multipliers.
    P = Jp_inv @ kin["Jc"][:, :, ws.act]
    G_p = G[:, :, ws.pas]
    S = G[:, :, ws.act] - (G_p @ P)
    S_inv = _task_inverse(S, offset)
    V[:, ws.act] = mv(S_inv, Cd)
    V[:, ws.pas] = -mv(P, V[:, ws.act])
    rates = motion_pass(ws, Q, V)
    drift = closure_drift(ws, kin, V, rates)
    omega, omega_dot, lin_acc = platform_motion(ws, kin, V, rates)
    jd = mv(Jp_inv, drift)
    bias = _task_bias(ws, C, einv, omega, omega_dot, lin_acc)
    A[:, ws.act] = mv(S_inv, Cdd - bias + mv(G_p, jd))
    A[:, ws.pas] = -jd - mv(P, A[:, ws.act])
    tau = rnea_pass(ws, Q, V, A)
    return actuator_forces(ws, kin, (Q, V, A), tau, W, reactions, passive)
