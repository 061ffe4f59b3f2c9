"""The closed loop of a drilling run, one control step at a time (the model: ``drilling/simulate.py``).

:func:`run_loop` integrates the robot (:func:`puu_pin.dynamics.simulate`, semi-implicit Euler)
with a controller that, at every step, finds the tip under its own load, the process forces
there, the sensor's reading and the detector's verdict, the commanded feed and the servo's
actuator forces, and records them.

Speed without other numbers: the controller runs 500-1000 times a simulated second, so its
per-step Python is kept short, with the same floating-point operations in the same order as the
route it replaced (``tests/drilling_reference.py``, which the tests hold it to):

- the process forces are summed over the few layers under the drill point with Python floats
  (:func:`engagement`) rather than numpy on slices of one or two elements;
- the fixed-point iteration of the tip under its load stops as soon as an iteration gives back
  the thrust and torque it started from: the wrench, and so every later iteration, would repeat
  those very numbers (in air, in the marrow, at rest, the first iteration already does).
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from puu_pin.description import Mechanism
from puu_pin.drilling.detectors import Detector
from puu_pin.dynamics import inverse_dynamics_sample, solver_cache
from puu_pin.dynamics import simulate as simulate_dynamics
from puu_pin.kinematics.manifold import checked_acceleration, pass_acceleration, rate_pass

FIXED_POINT_ITERATIONS = 3
"""Iterations of the tip under its own load, w = W(s(rigid + C w)) (C dW/ds ~ 0.01: 3 suffice)."""


@dataclass(frozen=True)
class LoopSetup:
    """What the loop needs (SI, robot frame), prepared and checked by :func:`puu_pin.drilling.simulate`.

    Attributes:
        mechanism: The Pinocchio mechanism (``robot.mechanism``).
        compliance: (6, 6) tip compliance C at the entry pose.
        entry: (3,) entry point [m]; direction: (3,) unit feed direction u.
        d_start: (3,) actuator displacements with the tip at the start point [m] (a vertical
            translation s moves every slider by -s).
        t: (N,) control times [s], constant step.
        feed, accel, deceleration: Commanded feed [m/s], its ramp-up and stop [m/s^2].
        latency: From the alarm to the stop [s].
        standoff: Start point before the entry [m].
        s_end: Depth where the feed stops without an alarm [m].
        arm: Depth from which the detector listens [m].
        point: Height of the drill point [m].
        edges: (M + 1,) layer edges along the line [m].
        f_nom, q_nom: (M,) thrust [N] and torque [N m] of each layer at full engagement and ``feed``.
        b_f, b_q: (M,) their feed exponents (force ~ speed ** b).
        noise_sd: Thrust sensor noise [N]; seed: its generator's seed.
        detector: The breakthrough detector (reset).
        kp, kd: Servo gains [1/s^2], [1/s]; force_limit: actuator saturation [N].
    """

    mechanism: Mechanism
    compliance: np.ndarray
    entry: np.ndarray
    direction: np.ndarray
    d_start: np.ndarray
    t: np.ndarray
    feed: float
    accel: float
    deceleration: float
    latency: float
    standoff: float
    s_end: float
    arm: float
    point: float
    edges: np.ndarray
    f_nom: np.ndarray
    q_nom: np.ndarray
    b_f: np.ndarray
    b_q: np.ndarray
    noise_sd: float
    seed: int
    detector: Detector
    kp: float
    kd: float
    force_limit: float


@dataclass
class LoopRecord:
    """The loop's record, one row per control step (SI, robot frame).

    Attributes:
        depth, thrust, torque, measured: (N,) tip depth [m], process thrust [N] and torque [N m],
            the sensor's thrust [N].
        feed_command, depth_command: (N,) commanded feed [m/s] and tip depth [m].
        tip, tip_rigid: (N, 3) tip with and without the compliance [m].
        actuator_forces, d: (N, 3) [N] and [m].
        detected_time, stop_time: Of the alarm and of the stop it commands [s] (None: never).
    """

    depth: np.ndarray
    thrust: np.ndarray
    torque: np.ndarray
    measured: np.ndarray
    feed_command: np.ndarray
    depth_command: np.ndarray
    tip: np.ndarray
    tip_rigid: np.ndarray
    actuator_forces: np.ndarray
    d: np.ndarray
    detected_time: float | None
    stop_time: float | None


def engagement(
    edges: np.ndarray,
    point: float,
    feed: float,
    f_nom: np.ndarray,
    q_nom: np.ndarray,
    b_f: np.ndarray,
    b_q: np.ndarray,
) -> Callable[[float, float], tuple[float, float]]:
    """``process(s_tip, v_tip) -> (thrust [N], torque [N m])`` under the point [s - point, s].

    Each layer's full-engagement force times its share of the point's height (the lips cut over
    the point, :meth:`BoneLine.engaged`), at the tip's own feed speed v_tip [m/s] (force ~
    (v / feed) ** b; none when the tip does not advance).
    """
    e = edges.tolist()
    f, q, bf, bq = f_nom.tolist(), q_nom.tolist(), b_f.tolist(), b_q.tolist()
    last = len(e) - 1

    def process(s_tip: float, v_tip: float) -> tuple[float, float]:
        ratio = max(v_tip, 0.0) / feed
        if ratio <= 0:
            return 0.0, 0.0
        back = s_tip - point
        lo = max(bisect_right(e, back) - 1, 0)
        hi = min(bisect_left(e, s_tip), last)
        thrust = torque = 0.0
        for i in range(lo, hi):
            share = max(min(e[i + 1], s_tip) - max(e[i], back), 0.0) / point
            thrust += share * (f[i] * ratio ** bf[i])
            torque += share * (q[i] * ratio ** bq[i])
        return thrust, torque

    return process


def run_loop(setup: LoopSetup) -> LoopRecord:
    """Simulate the run in closed loop over ``setup.t`` and record it.

    Raises:
        UnreachablePoseError: The feed leaves the stroke.
        SingularPoseError: A Type II singularity on the way.
    """
    s = setup
    mech = s.mechanism
    ws = solver_cache(mech)
    model, data = mech.model, mech.data  # rate_pass's data: the step's one pass over the tree
    tool = mech.frame_id("drill_tip")
    act, act_q = np.asarray(mech.actuated_v), np.asarray(mech.actuated_q)
    C, e, u, d_start = s.compliance, s.entry, s.direction, s.d_start
    u0, u1, u2 = u.tolist()
    start = d_start.tolist()
    n = s.t.size
    dt = float(s.t[1] - s.t[0])
    feed, accel, deceleration, latency, standoff = s.feed, s.accel, s.deceleration, s.latency, s.standoff
    s_end, arm, noise_sd, detector = s.s_end, s.arm, s.noise_sd, s.detector
    kp, kd, limit = s.kp, s.kd, s.force_limit
    process = engagement(s.edges, s.point, feed, s.f_nom, s.q_nom, s.b_f, s.b_q)
    # the sensor's noise drawn at once: the Generator fills an array with the draws one call each
    # would give, in order (one a step: the controller runs once at every control time)
    normals = np.random.default_rng(s.seed).standard_normal(n).tolist()
    depth, thrust_r, torque_r, measured_r, cmd_r, s_cmd_r = (np.zeros(n) for _ in range(6))
    tips, rigid = np.zeros((n, 3)), np.zeros((n, 3))
    # the controller's state between steps: commanded distance and speed, alarm and stop times,
    # the tool wrench and the (thrust, torque) it was made of (None before the first step)
    s_cmd, v_cmd, alarm, stop, w, made_of, k = 0.0, 0.0, None, None, np.zeros(6), None, 0
    Cx = C[:3]  # the tip's share of the compliance: C @ w's first three rows

    def controller(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        nonlocal s_cmd, v_cmd, alarm, stop, w, made_of, k
        # ndarray.dot, not @: on these small arrays matmul's dispatch costs 3x the product
        # one Jacobian time variation at (q, v) serves the tip (its forward kinematics), the
        # closure acceleration and the Jacobians the inverse dynamics needs (the same bits as
        # forwardKinematics, computeJointJacobians and the constraints' Jacobian each would give)
        closed = rate_pass(mech, q, v)
        p_rigid = pin.updateFramePlacement(model, data, tool).translation.copy()
        v_tip = float(pin.getFrameVelocity(model, data, tool, pin.LOCAL_WORLD_ALIGNED).linear.dot(u))
        w_k, made = w, made_of
        for _ in range(FIXED_POINT_ITERATIONS):
            tip = p_rigid + Cx.dot(w_k)
            s_tip = float((tip - e).dot(u))
            thrust, torque = process(s_tip, v_tip)
            if (thrust, torque) == made:
                break  # w would be rebuilt from the same numbers: the rest repeats this iteration
            made = (thrust, torque)
            w_k = np.array(
                [-thrust * u0, -thrust * u1, -thrust * u2, -torque * u0, -torque * u1, -torque * u2]
            )
        else:
            tip = p_rigid + Cx.dot(w_k)
            s_tip = float((tip - e).dot(u))
        measured = thrust + noise_sd * normals[k]
        if alarm is None and s_tip >= arm and detector.update(t, measured):
            alarm, stop = t, t + latency
        # the commanded feed (distance s from the start point, speed, acceleration)
        stopping = (stop is not None and t >= stop) or (
            s_cmd - standoff >= s_end - v_cmd**2 / (2 * deceleration)
        )
        a_cmd = -deceleration if stopping else (accel if v_cmd < feed else 0.0)
        if stopping and v_cmd <= deceleration * dt:
            a_cmd, v_next = -v_cmd / dt, 0.0
        else:
            v_next = min(max(v_cmd + a_cmd * dt, 0.0), feed)
        # the servo on Python floats: numpy's elementwise operations in the same order, the same bits
        va, qa = v.take(act).tolist(), q.take(act_q).tolist()
        d_ddot = np.array(
            [-a_cmd + kd * (-v_cmd - va[i]) + kp * (start[i] - s_cmd - qa[i]) for i in (0, 1, 2)]
        )
        fast = pass_acceleration(mech, v, d_ddot) if closed else None
        # the load fed forward is the process wrench: a low-passed sensor's, without its noise
        if fast is None:  # not clearly closed, or near Type II: the checked route answers or raises
            q_ddot = checked_acceleration(mech, q, v, d_ddot)
            force = inverse_dynamics_sample(ws, q, v, q_ddot, tool_wrench=w_k)
        else:
            q_ddot, Jc = fast
            j_tool = pin.getFrameJacobian(model, data, tool, pin.LOCAL_WORLD_ALIGNED)
            force = inverse_dynamics_sample(ws, q, v, q_ddot, tool_wrench=w_k, jacobians=(Jc, j_tool))
        force = np.minimum(np.maximum(force, -limit), limit)
        depth[k], thrust_r[k], torque_r[k], measured_r[k] = s_tip, thrust, torque, measured
        cmd_r[k], s_cmd_r[k] = v_cmd, s_cmd - standoff
        tips[k], rigid[k] = tip, p_rigid
        s_cmd, v_cmd, w, made_of, k = s_cmd + v_cmd * dt, v_next, w_k, made, k + 1
        return force

    sim = simulate_dynamics(
        mech, s.t, d_start, np.zeros(3), controller, tool_wrench=lambda tk, q, v: w, method="euler"
    )
    return LoopRecord(
        depth,
        thrust_r,
        torque_r,
        measured_r,
        cmd_r,
        s_cmd_r,
        tips,
        rigid,
        sim.force,
        sim.d,
        alarm,
        stop,
    )
