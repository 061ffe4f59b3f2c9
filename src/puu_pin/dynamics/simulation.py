"""Forward dynamics of the closed loop: pin.constraintDynamics with Baumgarte stabilization.

Each step solves the KKT system of the tree with the two 6D welds exactly
(``ProximalSettings`` with mu = 0, one iteration; see docs/pinocchio4.md) for the
accelerations, with the closure acceleration target set by Baumgarte's corrector,

    Jc q_ddot + drift = -Kd (Jc q_dot) - Kp log6(c1Mc2),

and integrates (q, q_dot) on the tree with classical RK4 (``pin.integrate`` for the
configuration). RK4's local error at 1 kHz is far below the 1e-8 target; the corrector only
removes what accumulates. The actuator force and the tool wrench are held over each step
(zero-order hold, as a digital controller would apply them); the generalized tool force
J_tool(q)^T w is re-evaluated at every RK4 stage.

:class:`ComputedTorque` is the paper's "future work": a computed-torque tracking controller in
actuator space, f = ID(q, q_dot, q_ddot_cmd), with q_ddot_cmd the closure acceleration of
d_ddot_cmd = d_ddot_ref + Kd (d_dot_ref - d_dot) + Kp (d_ref - d).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pinocchio as pin

from puu_pin.description import TOOL_FRAME, Mechanism
from puu_pin.dynamics.joint_space import inverse_dynamics_sample
from puu_pin.dynamics.solver import solver_cache
from puu_pin.dynamics.task_space import inverse_dynamics_pose
from puu_pin.dynamics.trajectory import Trajectory
from puu_pin.exceptions import UnreachablePoseError
from puu_pin.kinematics import acceleration as _closure_acceleration
from puu_pin.kinematics import model_of
from puu_pin.kinematics import velocity as _closure_velocity
from puu_pin.kinematics.manifold import closure_error

BAUMGARTE_KP = 400.0
"""Default position gain of the closure corrector [1/s^2] (critically damped with KD)."""

BAUMGARTE_KD = 40.0
"""Default velocity gain of the closure corrector [1/s]."""

ForceLike = np.ndarray | Callable[[float, np.ndarray, np.ndarray], np.ndarray]


@dataclass
class SimulationResult:
    """States of a simulation at the sample times.

    Attributes:
        t: (N,) times [s].
        q: (N, 15) tree configurations.
        q_dot: (N, 15) velocities.
        force: (N, 3) actuator forces applied over [t_k, t_k+1] [N] (last row repeats).
        tool_wrench: (N, 6) tool wrench held over each step (world, at ``drill_tip``).
        mechanism: The mechanism simulated.
    """

    t: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    force: np.ndarray
    tool_wrench: np.ndarray
    mechanism: Mechanism = field(default=None, repr=False)  # type: ignore[assignment]

    @cached_property
    def closure_error(self) -> np.ndarray:
        """(N,) max |log6| of the welds [m or rad] at each sample (computed on first use)."""
        return np.array([closure_error(self.mechanism, q) for q in self.q])

    @property
    def d(self) -> np.ndarray:
        """(N, 3) actuator displacements [m]."""
        return self.q[:, self._act]

    @property
    def d_dot(self) -> np.ndarray:
        """(N, 3) actuator rates [m/s]."""
        return self.q_dot[:, self._act]

    _act: np.ndarray = None  # type: ignore[assignment]


class _Stepper:
    """constraintDynamics with its own constraint models (Baumgarte gains set on copies)."""

    def __init__(self, mechanism: Mechanism, kp: float, kd: float) -> None:
        model = mechanism.model
        self.model = model
        self.data = model.createData()
        self.cms = pin.StdVec_RigidConstraintModel()
        self.cds = pin.StdVec_RigidConstraintData()
        for cm in mechanism.constraint_models:
            copy = pin.RigidConstraintModel(cm)
            gains = copy.m_baumgarte_parameters
            gains.Kp = float(kp)
            gains.Kd = float(kd)
            copy.setBaumgarteCorrectorParameters(gains)
            self.cms.append(copy)
            self.cds.append(copy.createData())
        pin.initConstraintDynamics(model, self.data, self.cms, self.cds)
        self.settings = pin.ProximalSettings(1e-14, 0.0, 1)
        self.act = np.asarray(mechanism.actuated_v)
        self.tool_id = mechanism.frame_id(TOOL_FRAME)
        self.tau = np.zeros(model.nv)

    def acceleration(self, q: np.ndarray, v: np.ndarray, f: np.ndarray, w: np.ndarray | None) -> np.ndarray:
        tau = self.tau
        tau[:] = 0.0
        tau[self.act] = f
        if w is not None:
            pin.computeJointJacobians(self.model, self.data, q)
            tau += pin.getFrameJacobian(self.model, self.data, self.tool_id, pin.LOCAL_WORLD_ALIGNED).T.dot(w)
        return pin.constraintDynamics(self.model, self.data, q, v, tau, self.cms, self.cds, self.settings)

    def step(self, q, v, f, w, dt: float, method: str) -> tuple[np.ndarray, np.ndarray]:
        model = self.model
        if method == "euler":  # semi-implicit Euler
            v_next = v + dt * self.acceleration(q, v, f, w)
            return pin.integrate(model, q, dt * v_next), v_next
        a1 = self.acceleration(q, v, f, w)
        v2 = v + 0.5 * dt * a1
        a2 = self.acceleration(pin.integrate(model, q, 0.5 * dt * v), v2, f, w)
        v3 = v + 0.5 * dt * a2
        a3 = self.acceleration(pin.integrate(model, q, 0.5 * dt * v2), v3, f, w)
        v4 = v + dt * a3
        a4 = self.acceleration(pin.integrate(model, q, dt * v3), v4, f, w)
        q_next = pin.integrate(model, q, dt / 6.0 * (v + 2 * v2 + 2 * v3 + v4))
        return q_next, v + dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)


def _schedule(name: str, value, n: int, width: int):
    """A callable (k, t, q, v) -> (width,) from a callable, a (width,) or an (N, width) array."""
    if value is None:
        return None
    if callable(value):

        def call(k: int, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
            out = np.asarray(value(t, q, v), dtype=float)
            if out.shape != (width,):
                shape = f"must return shape ({width},); got {out.shape}"
                raise ValueError(f"{name}(t, q, q_dot) {shape} at t = {t:.6g} s")
            # a finite square norm implies finite entries (the exact test only when it is not)
            if not math.isfinite(out.dot(out)) and not np.isfinite(out).all():
                raise ValueError(f"{name}(t, q, q_dot) returned a non-finite value at t = {t:.6g} s: {out}")
            return out

        return call
    a = np.asarray(value, dtype=float)
    if a.shape == (width,):
        a = np.broadcast_to(a, (n, width))
    if a.shape != (n, width):
        raise ValueError(f"{name} must be a callable, ({width},) or ({n}, {width}); got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        k = int(np.argwhere(~np.isfinite(a))[0, 0])
        raise ValueError(f"{name} must be finite; not at sample {k}")
    return lambda k, t, q, v: a[k]


def _check_stroke(mechanism: Mechanism, d: np.ndarray, t: float, k: int) -> None:
    """Stop a simulation whose actuators left the stroke: past it the rails end, the model does not.

    Raises:
        UnreachablePoseError: Naming the leg, the overshoot (margin, m), the time and the sample.
    """
    stroke = mechanism.design.stroke
    # Python floats first (a step's check, 1 us against 10 with numpy): |x| <= stroke at every
    # leg is exactly |x| - stroke <= 0 (a difference of doubles is 0 only when they are equal);
    # a NaN fails it and takes numpy's route below, which does not raise for it either.
    d0, d1, d2 = d.tolist()
    if abs(d0) <= stroke and abs(d1) <= stroke and abs(d2) <= stroke:
        return
    over = np.abs(d) - stroke
    if over.max() > 0:
        leg = int(np.argmax(over))
        detail = f"the motion left the stroke at t = {t:.6g} s, d = {d[leg]:.6g} m"
        raise UnreachablePoseError(leg + 1, "stroke exceeded", -float(over[leg]), k, detail)


def simulate(
    mechanism: Mechanism,
    t: np.ndarray,
    d0: np.ndarray,
    d_dot0: np.ndarray,
    force: ForceLike,
    tool_wrench: ForceLike | None = None,
    kp: float = BAUMGARTE_KP,
    kd: float = BAUMGARTE_KD,
    method: str = "rk4",
    check_stroke: bool = True,
) -> SimulationResult:
    """Integrate the closed-loop dynamics over the sample times t.

    Args:
        mechanism: The Pinocchio model (``robot.mechanism``), or the Robot.
        t: (N,) increasing times [s]; one step per interval.
        d0: (3,) initial actuator displacements [m] (the closed configuration is solved).
        d_dot0: (3,) initial actuator rates [m/s] (the closure velocity is solved).
        force: Actuator forces [N]: a callable ``(t, q, q_dot) -> (3,)`` evaluated at the start
            of each step, a (3,) constant, or an (N, 3) array (row k over [t_k, t_k+1]).
        tool_wrench: Wrench on the tool at ``drill_tip``, world frame (force; torque), in the
            same forms with 6 components; None for none.
        kp: Baumgarte position gain [1/s^2].
        kd: Baumgarte velocity gain [1/s].
        method: ``"rk4"`` (default) or ``"euler"`` (semi-implicit).
        check_stroke: Stop with :class:`UnreachablePoseError` when an actuator leaves the stroke
            (default); False integrates on past the rails' ends (to study a divergence).

    Raises:
        ValueError: Bad t, shapes, NaN, unknown method; a state that becomes non-finite; a force
            callable that returns another shape or a non-finite value (naming the time).
        UnreachablePoseError: The motion leaves the stroke (naming the time, the leg and the
            sample): the integration stops there rather than run past the rails' ends.
    """
    mechanism = getattr(mechanism, "mechanism", mechanism)  # a Robot works too
    if method not in ("rk4", "euler"):
        raise ValueError(f"method must be 'rk4' or 'euler'; got {method!r}")
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or tt.size < 2 or not np.all(np.isfinite(tt)) or np.any(np.diff(tt) <= 0):
        raise ValueError("t must be a finite, strictly increasing 1-D array of at least 2 times")
    n = tt.size
    forces = _schedule("force", force, n, 3)
    wrenches = _schedule("tool_wrench", tool_wrench, n, 6)
    q = model_of(mechanism).configuration(np.asarray(d0, dtype=float))  # as built: its closure
    v = _closure_velocity(mechanism, q, np.asarray(d_dot0, dtype=float))
    stepper = _Stepper(mechanism, kp, kd)
    nq, nv = mechanism.model.nq, mechanism.model.nv
    Q, V = np.empty((n, nq)), np.empty((n, nv))
    F, W = np.empty((n, 3)), np.zeros((n, 6))
    for k in range(n):
        Q[k], V[k] = q, v
        F[k] = forces(k, tt[k], q, v)
        w = wrenches(k, tt[k], q, v) if wrenches is not None else None
        if w is not None:
            W[k] = w
        if k + 1 < n:
            q, v = stepper.step(q, v, F[k], w, tt[k + 1] - tt[k], method)
            if not (math.isfinite(q.dot(q) + v.dot(v)) or (np.isfinite(q).all() and np.isfinite(v).all())):
                raise ValueError(f"the simulation diverged in the step after t = {tt[k]:.6g} s (sample {k})")
            if check_stroke:
                _check_stroke(mechanism, q[stepper.act], tt[k + 1], k + 1)
    result = SimulationResult(tt, Q, V, F, W, mechanism)
    result._act = stepper.act
    return result


class ComputedTorque:
    """Computed-torque tracking of a task-space trajectory, in actuator space.

    The reference (d, d_dot, d_ddot) and feed-forward forces come from
    :func:`puu_pin.dynamics.task_space.inverse_dynamics_pose` along the trajectory. At a state (q, q_dot)
    the controller commands d_ddot_cmd = d_ddot_ref + kd (d_dot_ref - d_dot) + kp (d_ref - d),
    turns it into the closure acceleration q_ddot_cmd and returns f = ID(q, q_dot, q_ddot_cmd)
    with the modelled tool wrench: with a perfect model the error obeys e'' + kd e' + kp e = 0.

    Args:
        mechanism: The Pinocchio model, or the Robot.
        trajectory: The reference; the controller uses the sample at or before the query time.
        kp: Position gain [1/s^2].
        kd: Velocity gain [1/s].
        tool_wrench: (N, 6) modelled tool wrench along the trajectory, or None.
    """

    def __init__(
        self,
        mechanism: Mechanism,
        trajectory: Trajectory,
        kp: float = 2500.0,
        kd: float = 100.0,
        tool_wrench: np.ndarray | None = None,
    ) -> None:
        mechanism = getattr(mechanism, "mechanism", mechanism)  # a Robot works too
        self.mechanism = mechanism
        self.trajectory = trajectory
        self.kp, self.kd = float(kp), float(kd)
        self.reference = inverse_dynamics_pose(
            mechanism, trajectory.coords, trajectory.coords_dot, trajectory.coords_ddot, tool_wrench
        )
        self.tool_wrench = None if tool_wrench is None else self.reference.tool_wrench
        self._ws = solver_cache(mechanism)

    def index(self, t: float) -> int:
        """Index of the reference sample at or before t (rounded to 1e-9 s)."""
        k = int(np.searchsorted(self.trajectory.t, t + 1e-9, side="right")) - 1
        return min(max(k, 0), len(self.trajectory) - 1)

    def wrench(self, t: float, q: np.ndarray, q_dot: np.ndarray) -> np.ndarray:
        """The modelled tool wrench at t (for simulate's ``tool_wrench``)."""
        if self.tool_wrench is None:
            return np.zeros(6)
        return self.tool_wrench[self.index(t)]

    def __call__(self, t: float, q: np.ndarray, q_dot: np.ndarray) -> np.ndarray:
        k = self.index(t)
        ref = self.reference
        act = self._ws.act
        d_ddot = ref.d_ddot[k] + self.kd * (ref.d_dot[k] - q_dot[act]) + self.kp * (ref.d[k] - q[act])
        q_ddot = _closure_acceleration(self.mechanism, q, q_dot, d_ddot)
        w = None if self.tool_wrench is None else self.tool_wrench[k]
        return inverse_dynamics_sample(self._ws, q, q_dot, q_ddot, tool_wrench=w)
