"""A crocoddyl differential action model of the closed loop: slider forces in, tree accelerations out.

crocoddyl 3.2 (the PyPI wheel) has no loop-closure contact model. This one computes the forward
dynamics of the tree with the two 6D welds enforced by ``pin.constraintDynamics`` (exact KKT
solve: ``ProximalSettings`` with mu = 0), the three slider forces [N] as the only controls, and
its analytical derivatives by ``pin.computeConstraintDynamicsDerivatives``. A Baumgarte corrector
on the welds, ``Jc a + drift = -kd Jc v - kp log6(c1Mc2)``, keeps the integrated closure error
from growing; its gains enter both the dynamics and their derivatives.

Needs crocoddyl (``pip install crocoddyl``); ``import puu_pin`` never imports this module.
"""

from __future__ import annotations

from dataclasses import dataclass

import crocoddyl
import numpy as np
import pinocchio as pin

from puu_pin.description import Mechanism, closure_residual
from puu_pin.dynamics import inverse_dynamics

BAUMGARTE_KP = 100.0
"""Default position gain of the weld corrector [1/s^2] (critically damped with the KD below)."""

BAUMGARTE_KD = 20.0
"""Default velocity gain of the weld corrector [1/s]."""


@dataclass(frozen=True)
class TipCost:
    """The cost of one node: 1/2 (w_tip |p - target|^2 + w_force |u - u_ref|^2 + w_speed |v|^2).

    Attributes:
        frame: Id of the tool frame whose origin p [m] is driven to ``target`` (world frame).
        target: (3,) target of p [m].
        tip_weight: w_tip [1/m^2].
        force_reference: (3,) slider forces the control cost is centred on [N].
        force_weight: w_force [1/N^2] (unused at a terminal node, which has no control).
        speed_weight: w_speed on every joint velocity [s^2/m^2 or s^2/rad^2].
    """

    frame: int
    target: np.ndarray
    tip_weight: float
    force_reference: np.ndarray
    force_weight: float
    speed_weight: float


class ClosedLoopDynamics(crocoddyl.DifferentialActionModelAbstract):
    """Differential action model: x = (q, v) of the tree (nx = 30), u = slider forces (nu = 3) [N].

    The cost is computed here with Pinocchio's Python bindings, not with crocoddyl's residual
    models: with pin 4.1 the crocoddyl 3.2.1 wheel segfaults in ``ResidualModelFrameTranslation``
    (measured; see docs/interop.md), while its ``StateMultibody`` works.

    Args:
        mechanism: The Pinocchio objects of a design (``puu_pin.load(...).mechanism``).
        cost: The node's cost.
        kp: Baumgarte position gain [1/s^2].
        kd: Baumgarte velocity gain [1/s].
    """

    def __init__(
        self, mechanism: Mechanism, cost: TipCost, kp: float = BAUMGARTE_KP, kd: float = BAUMGARTE_KD
    ) -> None:
        state = crocoddyl.StateMultibody(mechanism.model)
        super().__init__(state, len(mechanism.actuated_v), 0)
        self.mechanism = mechanism
        self.cost = cost
        self.constraint_models = pin.StdVec_RigidConstraintModel()
        for constraint in mechanism.constraint_models:
            copy = pin.RigidConstraintModel(constraint)
            gains = copy.m_baumgarte_parameters
            gains.Kp, gains.Kd = float(kp), float(kd)
            copy.setBaumgarteCorrectorParameters(gains)
            self.constraint_models.append(copy)
        # Columns of the slider forces in the generalized force, tau = S^T u.
        self.selection = np.zeros((mechanism.model.nv, self.nu))
        self.selection[np.asarray(mechanism.actuated_v), np.arange(self.nu)] = 1.0

    def _split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nq = self.mechanism.model.nq
        return x[:nq], x[nq:]

    def calc(self, data: ClosedLoopData, x: np.ndarray, u: np.ndarray | None = None) -> None:
        """Accelerations ``data.xout`` [m/s^2, rad/s^2] and cost; a terminal node (no u) applies no force."""
        model, cost = self.mechanism.model, self.cost
        q, v = self._split(x)
        force = np.zeros(self.nu) if u is None else np.asarray(u)
        data.xout[:] = pin.constraintDynamics(
            model,
            data.pinocchio,
            q,
            v,
            self.selection @ force,
            self.constraint_models,
            data.constraints,
            data.settings,
        )
        pin.updateFramePlacements(model, data.pinocchio)
        error = data.pinocchio.oMf[cost.frame].translation - cost.target
        total = cost.tip_weight * (error @ error) + cost.speed_weight * (v @ v)
        if u is not None:
            slack = force - cost.force_reference
            total += cost.force_weight * (slack @ slack)
        data.cost = 0.5 * float(total)

    def calcDiff(self, data: ClosedLoopData, x: np.ndarray, u: np.ndarray | None = None) -> None:  # noqa: N802
        """Derivatives of the accelerations (``Fx``, ``Fu``) and of the cost (Gauss-Newton Hessian).

        Uses the Pinocchio data of the last :meth:`calc`, at the same (x, u), as crocoddyl does.
        """
        model, cost = self.mechanism.model, self.cost
        nv = model.nv
        q, v = self._split(x)
        pin.computeConstraintDynamicsDerivatives(
            model, data.pinocchio, self.constraint_models, data.constraints, data.settings
        )
        data.Fx[:, :nv] = data.pinocchio.ddq_dq
        data.Fx[:, nv:] = data.pinocchio.ddq_dv
        data.Fu[:] = data.pinocchio.ddq_dtau @ self.selection
        pin.computeJointJacobians(model, data.pinocchio, q)
        pin.updateFramePlacements(model, data.pinocchio)
        jacobian = pin.getFrameJacobian(model, data.pinocchio, cost.frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        error = data.pinocchio.oMf[cost.frame].translation - cost.target
        data.Lx[:] = np.r_[cost.tip_weight * jacobian.T @ error, cost.speed_weight * v]
        lxx = np.zeros((2 * nv, 2 * nv))
        lxx[:nv, :nv] = cost.tip_weight * jacobian.T @ jacobian
        lxx[nv:, nv:] = cost.speed_weight * np.eye(nv)
        data.Lxx[:] = lxx
        if u is not None:
            data.Lu[:] = cost.force_weight * (np.asarray(u) - cost.force_reference)
            data.Luu[:] = cost.force_weight * np.eye(self.nu)
            data.Lxu[:] = 0.0

    def createData(self) -> ClosedLoopData:  # noqa: N802
        """A data of this model."""
        return ClosedLoopData(self)


class ClosedLoopData(crocoddyl.DifferentialActionDataAbstract):
    """Data of :class:`ClosedLoopDynamics`: its Pinocchio data and weld datas."""

    def __init__(self, model: ClosedLoopDynamics) -> None:
        super().__init__(model)
        pinocchio_model = model.mechanism.model
        self.pinocchio = pinocchio_model.createData()
        self.constraints = pin.StdVec_RigidConstraintData()
        for constraint in model.constraint_models:
            self.constraints.append(constraint.createData())
        pin.initConstraintDynamics(pinocchio_model, self.pinocchio, model.constraint_models, self.constraints)
        # mu = 0 and one iteration: the exact KKT solve (the welds are independent constraints).
        self.settings = pin.ProximalSettings(1e-14, 0.0, 1)


@dataclass
class FeedSolution:
    """An optimal drilling feed.

    Attributes:
        xs: (T + 1, 30) states (q, v) at the nodes.
        us: (T, 3) slider forces [N] over each interval.
        converged: Whether FDDP met its stopping criterion.
        iterations: FDDP iterations.
        closure_residual: Largest |log6| of the welds over the nodes [m or rad].
        line_distance: Distance of the final drill tip from the planned line [m].
        depth: Final tip displacement along the line [m].
    """

    xs: np.ndarray
    us: np.ndarray
    converged: bool
    iterations: int
    closure_residual: float
    line_distance: float
    depth: float


def solve_feed(
    mechanism: Mechanism,
    depth: float = 0.005,
    start: np.ndarray | None = None,
    duration: float = 0.5,
    nodes: int = 50,
    max_iterations: int = 100,
) -> FeedSolution:
    """Optimal control of the drilling feed: the drill tip ``depth`` down its axis, from rest.

    The planned line is the drill axis (``drill_tip`` frame z) at the start configuration.
    Running costs: slider forces about the static (gravity) forces at the start, joint
    velocities and the tip's distance to the target; terminal cost: the tip at the target and
    the robot at rest. Runge-Kutta 4 integration over ``nodes`` intervals of ``duration / nodes``
    seconds (explicit Euler let the welds drift by 5e-7 over the 0.5 s feed from a tilted start;
    RK4 by 8e-11); solved by FDDP from rest at ``start``.

    Args:
        mechanism: The Pinocchio objects of a design.
        depth: Feed along the drill axis [m], positive into the bone.
        start: A closed configuration q (nq,) to start from at rest; default home.
        duration: Time of the feed [s].
        nodes: Number of intervals.
        max_iterations: FDDP iteration limit.

    Returns:
        The solution, with its closure residual and distance from the line measured.
    """
    model = mechanism.model
    data = model.createData()
    tip = mechanism.frame_id("drill_tip")
    q0 = pin.neutral(model) if start is None else np.asarray(start, dtype=float)
    pin.framesForwardKinematics(model, data, q0)
    origin = data.oMf[tip].translation.copy()
    axis = data.oMf[tip].rotation[:, 2].copy()  # the drill points along its frame's z
    target = origin + depth * axis

    static = static_forces(mechanism, q0)

    def cost(terminal: bool) -> TipCost:
        if terminal:
            return TipCost(tip, target, 1e8, static, 0.0, 1e4)
        return TipCost(tip, target, 1e2, static, 1e-4, 1e-2)

    dt = duration / nodes
    running = crocoddyl.IntegratedActionModelRK(
        ClosedLoopDynamics(mechanism, cost(False)), crocoddyl.RKType.four, dt
    )
    terminal = crocoddyl.IntegratedActionModelEuler(ClosedLoopDynamics(mechanism, cost(True)), 0.0)
    x0 = np.r_[q0, np.zeros(model.nv)]
    problem = crocoddyl.ShootingProblem(x0, [running] * nodes, terminal)
    solver = crocoddyl.SolverFDDP(problem)
    converged = solver.solve([x0] * (nodes + 1), [static] * nodes, max_iterations)
    xs, us = np.array(solver.xs), np.array(solver.us)

    worst = max(float(np.max(np.abs(closure_residual(mechanism, x[: model.nq])))) for x in xs)
    pin.framesForwardKinematics(model, data, xs[-1][: model.nq])
    offset = data.oMf[tip].translation - origin
    along = float(offset @ axis)
    return FeedSolution(
        xs=xs,
        us=us,
        converged=bool(converged),
        iterations=int(solver.iter),
        closure_residual=worst,
        line_distance=float(np.linalg.norm(offset - along * axis)),
        depth=along,
    )


def static_forces(mechanism: Mechanism, q: np.ndarray | None = None) -> np.ndarray:
    """Slider forces [N] that hold a closed configuration (default home) at rest against gravity.

    puu_pin's inverse dynamics at zero rate and acceleration, for the sliders' displacements in q.
    """
    q = pin.neutral(mechanism.model) if q is None else np.asarray(q, dtype=float)
    zero = np.zeros(len(mechanism.actuated_q))
    return inverse_dynamics(mechanism, q[mechanism.actuated_q], zero, zero).force[0]
