"""Inverse dynamics of the closed loop in joint space: RNEA on the tree plus closure multipliers.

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
``Jc_p q_ddot_p = -drift - Jc_a d_ddot`` (see :mod:`puu_pin.kinematics.manifold`). The task-space
form, for coordinates instead of actuator displacements, is :mod:`puu_pin.dynamics.task_space`.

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

Input through :func:`inverse_dynamics` (actuator space) is checked: shapes, NaN, reach and
limits (first bad sample index and the reason), closure residual of every configuration
(< 1e-10) and Type II conditioning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike
from scipy.linalg import lapack

from puu_pin.description import Mechanism
from puu_pin.dynamics.blocks import closed_blocks
from puu_pin.dynamics.inputs import motion_samples, wrench_samples
from puu_pin.dynamics.reactions import joint_reactions
from puu_pin.dynamics.solver import (
    LWA,
    MAX_CONDITION,
    SolverCache,
    closure_drift,
    motion_pass,
    rnea_pass,
    solver_cache,
)
from puu_pin.dynamics.spatial import mtv, mv
from puu_pin.exceptions import InvalidValueError, SingularPoseError
from puu_pin.kinematics import Pose, model_of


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


def actuator_forces(
    ws: SolverCache,
    kin: dict,
    states: tuple[np.ndarray, np.ndarray, np.ndarray],
    tau: np.ndarray,
    W: np.ndarray | None,
    reactions: bool,
    passive: tuple[np.ndarray, np.ndarray],
) -> InverseDynamicsResult:
    """Solve [S^T, Jc^T] [f; lambda] = tau - J_tool^T w for every sample, and gather the result.

    Args:
        ws: The solver cache.
        kin: The :func:`~puu_pin.dynamics.solver.kinematic_pass` of the configurations (with the
            tool Jacobian when ``W`` is given).
        states: (Q, V, A), each (N, 15).
        tau: (N, 15) rnea(q, q_dot, q_ddot).
        W: (N, 6) tool wrenches at ``drill_tip``, world frame, or None.
        reactions: Also compute every joint's reaction wrench.
        passive: (Jc_p^-1, condition) from :func:`~puu_pin.dynamics.solver.passive_inverse`.
    """
    Q, V, A = states
    Jc = kin["Jc"]
    Jp_inv, cond = passive
    n = Q.shape[0]
    twist = np.zeros((n, 6))
    wrench = np.zeros((n, 6)) if W is None else W
    if W is not None:
        tau = tau - mtv(kin["Jt"], W)
        twist = mv(kin["Jt"], V)
    lam = mtv(Jp_inv, tau[:, ws.pas])  # Jc_p^-T tau_p
    f = tau[:, ws.act] - mtv(Jc[:, :, ws.act], lam)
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
        joint_reactions=joint_reactions(ws, Q, V, A, lam, W) if reactions else None,
        joint_names=ws.joint_names,
    )


def concatenate(
    parts: list[InverseDynamicsResult], states: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> InverseDynamicsResult:
    """One result of consecutive blocks' results (the blocks of :mod:`puu_pin.dynamics.blocks`).

    ``states`` are the whole (Q, V, A), which the blocks' q, q_dot, q_ddot are views of: the
    result holds them instead of joined copies.
    """
    if len(parts) == 1:
        return parts[0]
    joined = {
        f.name: np.concatenate([getattr(part, f.name) for part in parts])
        for f in fields(InverseDynamicsResult)
        if f.name not in ("q", "q_dot", "q_ddot", "joint_reactions", "joint_names")
    }
    first = parts[0]
    return InverseDynamicsResult(
        **joined,
        q=states[0],
        q_dot=states[1],
        q_ddot=states[2],
        joint_reactions=(
            None if first.joint_reactions is None else np.concatenate([p.joint_reactions for p in parts])
        ),
        joint_names=first.joint_names,
    )


def inverse_dynamics_state(
    mechanism: Mechanism,
    q: ArrayLike,
    q_dot: ArrayLike,
    q_ddot: ArrayLike,
    tool_wrench: ArrayLike | None = None,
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
        max_condition: Type II threshold (see :data:`~puu_pin.dynamics.solver.MAX_CONDITION`).

    Raises:
        ValueError: Bad shapes or NaN. KinematicsError: A configuration does not close.
        SingularPoseError: Type II singular sample (its index in the message and ``.index``).
    """
    ws = solver_cache(mechanism)
    Q, V, A = motion_samples(("q", "q_dot", "q_ddot"), (q, q_dot, q_ddot), ws.model.nv)
    W = wrench_samples(tool_wrench, Q.shape[0])

    def block(rows: slice, kin: dict, passive: tuple[np.ndarray, np.ndarray]) -> InverseDynamicsResult:
        q, v, a = Q[rows], V[rows], A[rows]
        w = None if W is None else W[rows]
        return actuator_forces(ws, kin, (q, v, a), rnea_pass(ws, q, v, a), w, reactions, passive)

    return concatenate(closed_blocks(ws, Q, False, W is not None, max_condition, block), (Q, V, A))


_gesv, _gecon, _lange = lapack.dgesv, lapack.dgecon, lapack.dlange


def inverse_dynamics_sample(
    ws: SolverCache,
    q: np.ndarray,
    q_dot: np.ndarray,
    q_ddot: np.ndarray,
    tool_wrench: np.ndarray | None = None,
    max_condition: float = MAX_CONDITION,
    jacobians: tuple[np.ndarray, np.ndarray | None] | None = None,
) -> np.ndarray:
    """Fast path for one state: f (3,) [N].

    No input checks beyond the Type II condition and finite forces (use
    :func:`inverse_dynamics_state` for checked input); the closure is not verified either, so a
    simulation can call it on its slightly drifted states. ``ws`` is the
    :func:`~puu_pin.dynamics.solver.solver_cache` of the mechanism; ``tool_wrench`` (6,) as in
    :func:`inverse_dynamics_state`.

    Args:
        ws: The solver cache.
        q: (nq,) configuration.
        q_dot: (nv,) velocity [m/s, rad/s].
        q_ddot: (nv,) acceleration [m/s^2, rad/s^2].
        tool_wrench: (6,) at ``drill_tip``, world frame, or None.
        max_condition: Type II threshold.
        jacobians: (Jc (12, nv), J_tool (6, nv) or None) at this q, when the caller has them from
            its own pass (Pinocchio's ``getConstraintsJacobian`` and the tool frame's
            LOCAL_WORLD_ALIGNED ``getFrameJacobian`` after ``computeJointJacobians(q)`` or
            :func:`~puu_pin.kinematics.manifold.rate_pass`, which give the same bits): this
            function then skips its own Jacobian pass. J_tool may be None without a tool wrench.

    Raises:
        SingularPoseError: A Type II pose (condition above ``max_condition``).
        InvalidValueError: A NaN or infinite entry in the state or the wrench (one test of the
            joint torques, which every input reaches, instead of one of each input).
    """
    model, data = ws.model, ws.data
    tau = pin.rnea(model, data, q, q_dot, q_ddot)
    if jacobians is None:
        pin.computeJointJacobians(model, data, q)
        ws.cms[0].calc(model, data, ws.cds[0])
        ws.cms[1].calc(model, data, ws.cds[1])
        Jc = pin.getConstraintsJacobian(model, data, ws.cms, ws.cds)
        if tool_wrench is not None:
            tau = tau - pin.getFrameJacobian(model, data, ws.tool_id, LWA).T @ tool_wrench
    else:
        Jc, j_tool = jacobians
        if tool_wrench is not None:
            tau = tau - j_tool.T @ tool_wrench
    if not math.isfinite(tau.sum()):  # before the Type II test, which NaN would fail too
        raise InvalidValueError(
            "inverse_dynamics_sample's state (q, q_dot, q_ddot, tool_wrench)",
            "with a non-finite entry (the joint torques are not finite)",
            "finite entries in every input",
        )
    # (D Jc_p)^T y = tau_p, lambda = D y: one LAPACK gesv gives y and the LU for the condition
    # estimate (1-norm of (D Jc_p)^T, i.e. the inf-norm condition of D Jc_p).
    jpt = (Jc[:, ws.pas] * ws.row_scale[:, None]).T
    lu, _, y, _ = _gesv(jpt, tau[ws.pas])
    rcond = _gecon(lu, _lange("1", jpt))[0]
    if not rcond * max_condition >= 1.0:
        raise SingularPoseError(f"Type II singularity: condition {1.0 / rcond if rcond else np.inf:.3g}")
    return tau[ws.act] - Jc[:, ws.act].T @ (y * ws.row_scale)


def inverse_dynamics(
    mechanism: Mechanism,
    d: ArrayLike,
    d_dot: ArrayLike,
    d_ddot: ArrayLike,
    tool_wrench: ArrayLike | None = None,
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
        max_condition: Type II threshold (see :data:`~puu_pin.dynamics.solver.MAX_CONDITION`).

    Raises:
        ValueError: Bad shapes or NaN (naming the sample). UnreachablePoseError,
            KinematicsError: From the FK (index of the first failing sample) or a configuration
            that does not close. SingularPoseError: Type II singular sample.
    """
    ws = solver_cache(mechanism)
    D, Dd, Ddd = motion_samples(("d", "d_dot", "d_ddot"), (d, d_dot, d_ddot), 3)
    W = wrench_samples(tool_wrench, D.shape[0])
    model = model_of(mechanism)  # the closed forms, or the as-built closure
    if D.shape[0] == 1:  # the kinematics layer's scalar path is ~10x faster than a batch of one
        Q = model.configuration(D[0], seed=seed, verify=False)[None, :]
    else:
        Q = model.configuration(D, seed=seed, verify=False)

    def block(rows: slice, kin: dict, passive: tuple[np.ndarray, np.ndarray]) -> InverseDynamicsResult:
        w = None if W is None else W[rows]
        states = (Q[rows], V[rows], A[rows])
        return _actuator_block(ws, states, (Dd[rows], Ddd[rows]), w, kin, passive, reactions)

    V, A = np.empty_like(Q), np.empty_like(Q)  # the blocks fill their rows
    return concatenate(closed_blocks(ws, Q, False, W is not None, max_condition, block), (Q, V, A))


def _actuator_block(
    ws: SolverCache,
    states: tuple[np.ndarray, np.ndarray, np.ndarray],
    rates: tuple[np.ndarray, np.ndarray],
    W: np.ndarray | None,
    kin: dict,
    passive: tuple[np.ndarray, np.ndarray],
    reactions: bool,
) -> InverseDynamicsResult:
    """The forces of one block of :func:`inverse_dynamics`: q_dot, q_ddot on the closure, then RNEA.

    ``states`` are the block's rows of Q and of the V, A it fills.
    """
    Q, V, A = states
    Dd, Ddd = rates
    Jp_inv = passive[0]
    Jc_a = kin["Jc"][:, :, ws.act]
    V[:, ws.act] = Dd
    V[:, ws.pas] = -mv(Jp_inv, mv(Jc_a, Dd))
    drift = closure_drift(ws, kin, V, motion_pass(ws, Q, V))
    A[:, ws.act] = Ddd
    A[:, ws.pas] = -mv(Jp_inv, drift + mv(Jc_a, Ddd))
    tau = rnea_pass(ws, Q, V, A)
    return actuator_forces(ws, kin, (Q, V, A), tau, W, reactions, passive)
