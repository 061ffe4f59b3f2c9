"""Slow references of the drilling run's fast routes, as they were written first (before issue 22).

- :func:`reference_loop`: the controller of ``puu_pin.drilling.simulate`` (numpy on the process's
  layer slices, three fixed-point iterations every step, a dict of state, the closure
  acceleration by the checked route: the SVD rank test and the drift from the joint motions),
  reading the same :class:`~puu_pin.drilling.loop.LoopSetup` as
  :func:`puu_pin.drilling.loop.run_loop`.
- :func:`reference_solver`: the heat solve's factorisation, SuperLU with its default ordering,
  in place of ``puu_pin.process.thermal._solver``.
- :func:`reference_dose_rate`: CEM43's rate R ** (43 - T) by pow, as Sapareto & Dewey write it
  (``puu_pin.process.dose_rate`` takes exp2).

tests/test_drilling_fast.py holds the fast routes to them; bench/bench_drilling.py times both.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from puu_pin.drilling.loop import LoopRecord, LoopSetup
from puu_pin.dynamics import inverse_dynamics_sample, solver_cache
from puu_pin.dynamics import simulate as simulate_dynamics
from puu_pin.kinematics.manifold import checked_acceleration as closure_acceleration

RUN_ARRAYS = (
    "depth",
    "thrust",
    "torque",
    "thrust_measured",
    "tip",
    "tip_rigid",
    "actuator_forces",
    "d",
    "feed_command",
    "depth_command",
)
"""The arrays of a drilling run's record that the fast routes are held to, by name."""


def reference_loop(setup: LoopSetup) -> LoopRecord:
    """The run in closed loop, the first route (same model, same order of operations)."""
    mech = setup.mechanism
    ws = solver_cache(mech)
    model, data = mech.model, mech.model.createData()
    tool = mech.frame_id("drill_tip")
    act, act_q = np.asarray(mech.actuated_v), np.asarray(mech.actuated_q)
    C, e, u = setup.compliance, setup.entry, setup.direction
    t = setup.t
    n = t.size
    dt = float(t[1] - t[0])
    feed, point, edges = setup.feed, setup.point, setup.edges
    f_nom, q_nom, b_f, b_q = setup.f_nom, setup.q_nom, setup.b_f, setup.b_q
    standoff, s_end, deceleration, accel = setup.standoff, setup.s_end, setup.deceleration, setup.accel
    detector, arm, latency, noise_sd = setup.detector, setup.arm, setup.latency, setup.noise_sd
    kp, kd, force_limit = setup.kp, setup.kd, setup.force_limit
    rng = np.random.default_rng(setup.seed)

    def d_of(s: float) -> np.ndarray:
        return setup.d_start - s

    state = {"s": 0.0, "v": 0.0, "a": 0.0, "alarm": None, "stop": None, "w": np.zeros(6), "k": 0}
    rec = {key: np.zeros(n) for key in ("depth", "thrust", "torque", "measured", "cmd", "s_cmd")}
    tips, rigid = np.zeros((n, 3)), np.zeros((n, 3))

    def process(s_tip: float, v_tip: float) -> tuple[float, float]:
        ratio = max(v_tip, 0.0) / feed
        if ratio <= 0:
            return 0.0, 0.0
        lo = max(int(np.searchsorted(edges, s_tip - point, side="right")) - 1, 0)
        hi = min(int(np.searchsorted(edges, s_tip, side="left")), edges.size - 1)
        if hi <= lo:
            return 0.0, 0.0
        cover = np.minimum(edges[lo + 1 : hi + 1], s_tip) - np.maximum(edges[lo:hi], s_tip - point)
        w = (np.maximum(cover, 0.0) / point).tolist()
        # The powers by the C library's pow and the sums layer by layer, as the loop takes them:
        # numpy's array power is its own SIMD routine, whose last bit differs from pow's on some
        # CPUs (5 % of random arguments on an AVX2 AMD EPYC, none on the machine this was first
        # written on), and a BLAS dot may fuse or reorder its sum.
        thrust = torque = 0.0
        nominal = (f_nom[lo:hi].tolist(), q_nom[lo:hi].tolist(), b_f[lo:hi].tolist(), b_q[lo:hi].tolist())
        layers = zip(w, *nominal, strict=True)
        for share, f, q, bf, bq in layers:
            thrust += share * (f * ratio**bf)
            torque += share * (q * ratio**bq)
        return thrust, torque

    def controller(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        k = state["k"]
        pin.forwardKinematics(model, data, q, v)
        frame = pin.updateFramePlacement(model, data, tool)
        vel = pin.getFrameVelocity(model, data, tool, pin.LOCAL_WORLD_ALIGNED).linear
        p_rigid = frame.translation.copy()
        v_tip = float(vel @ u)
        w = state["w"]
        for _ in range(3):
            tip = p_rigid + (C @ w)[:3]
            s_tip = float((tip - e) @ u)
            thrust, torque = process(s_tip, v_tip)
            w = np.concatenate([-thrust * u, -torque * u])
        tip = p_rigid + (C @ w)[:3]
        s_tip = float((tip - e) @ u)
        measured = thrust + noise_sd * float(rng.standard_normal())
        if state["alarm"] is None and s_tip >= arm and detector.update(t, measured):
            state["alarm"] = t
            state["stop"] = t + latency
        s_cmd, v_cmd = state["s"], state["v"]
        stopping = (state["stop"] is not None and t >= state["stop"]) or (
            s_cmd - standoff >= s_end - v_cmd**2 / (2 * deceleration)
        )
        a_cmd = -deceleration if stopping else (accel if v_cmd < feed else 0.0)
        if stopping and v_cmd <= deceleration * dt:
            a_cmd, v_next = -v_cmd / dt, 0.0
        else:
            v_next = min(max(v_cmd + a_cmd * dt, 0.0), feed)
        d_ref, d_dot_ref, d_ddot_ref = d_of(s_cmd), -v_cmd, -a_cmd
        d, d_dot = q[act_q], v[act]
        d_ddot = d_ddot_ref + kd * (d_dot_ref - d_dot) + kp * (d_ref - d)
        q_ddot = closure_acceleration(mech, q, v, d_ddot)
        force = inverse_dynamics_sample(ws, q, v, q_ddot, tool_wrench=w)
        force = np.clip(force, -force_limit, force_limit)
        state["s"], state["v"], state["a"], state["w"] = s_cmd + v_cmd * dt, v_next, a_cmd, w
        rec["depth"][k], rec["thrust"][k], rec["torque"][k] = s_tip, thrust, torque
        rec["measured"][k], rec["cmd"][k], rec["s_cmd"][k] = measured, v_cmd, s_cmd - standoff
        tips[k], rigid[k] = tip, p_rigid
        state["k"] = k + 1
        return force

    sim = simulate_dynamics(
        mech, t, d_of(0.0), np.zeros(3), controller, tool_wrench=lambda tk, q, v: state["w"], method="euler"
    )
    _ = sim.closure_error  # the simulation evaluated it at every step before issue 22's third round
    return LoopRecord(
        rec["depth"],
        rec["thrust"],
        rec["torque"],
        rec["measured"],
        rec["cmd"],
        rec["s_cmd"],
        tips,
        rigid,
        sim.force,
        sim.d,
        state["alarm"],
        state["stop"],
    )


def reference_solver(matrix, shape):
    """``solve(b)`` of the heat step's matrix by SuperLU (scipy's default column ordering)."""
    from scipy.sparse.linalg import splu

    return splu(matrix.tocsc()).solve


def reference_dose_rate(temperature_c):
    """Equivalent minutes at 43 degC per minute at temperature_c [degC], R ** (43 - T) by pow."""
    from puu_pin.process.dose import BREAKPOINT_C, DOSE_CAP_C

    temp = np.minimum(np.asarray(temperature_c, dtype=float), DOSE_CAP_C)
    return np.where(temp >= BREAKPOINT_C, 0.5, 0.25) ** (BREAKPOINT_C - temp)
