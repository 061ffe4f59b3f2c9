"""Dynamics benchmarks: one inverse-dynamics sample against pin.rnea, a 10 000-sample trajectory,
one forward-dynamics step.

Every figure is the best of 5 runs, measured in this run on this machine:
- pin.rnea on the 15-DOF tree (the baseline of the ratio);
- one ID sample from a closed state (q, q_dot, q_ddot): rnea + closure multipliers + Type II
  check (puu_pin.dynamics.joint_space.inverse_dynamics_sample), and the checked single-sample call
  (inverse_dynamics_state) and Robot.inverse_dynamics(d, d_dot, d_ddot) (FK + closure check +
  velocities + accelerations + ID) for comparison;
- 10 000 samples of a drilling feed with the drilling wrench: inverse_dynamics_pose (closed-form
  q, closure check of every sample, q_dot, q_ddot, forces), and the wrench model on its own;
- one forward step: one pin.constraintDynamics call (2 x 6D, mu = 0), and a simulate() step
  (semi-implicit Euler and RK4, with Baumgarte).

Robot.inverse_dynamics on one sample is printed as a ratio to pin.rnea (target <= 15x) and to
MuJoCo's mj_inverse on the exported MJCF (same joint order, so qpos, qvel, qacc are q, q_dot,
q_ddot), when MuJoCo is installed (the interop extra).

Run: python bench/bench_dynamics.py   (one core: OMP/OPENBLAS threads are set to 1)
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import timeit

import numpy as np
import pinocchio as pin

import puu_pin
from puu_pin import dynamics
from puu_pin.dynamics import loads as drilling_loads
from puu_pin.dynamics import simulation
from puu_pin.dynamics.trajectory import Feed, drilling_feed


def best(fn, repeat=5, number=1):
    """Seconds per call: the best of ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(fn, repeat=repeat, number=number)) / number


def interleaved(a, b, rounds=7, number=5000, number_b=None):
    """Seconds per call of a and of b, each the best of ``rounds`` runs, the runs alternating.

    On a shared machine the load changes within seconds; alternating keeps a ratio of the two
    from comparing a quiet second with a busy one. ``number_b`` calls of b a run (default
    ``number``).
    """
    number_b = number if number_b is None else number_b
    ta, tb = [], []
    for _ in range(rounds):
        ta.append(timeit.timeit(a, number=number) / number)
        tb.append(timeit.timeit(b, number=number_b) / number_b)
    return min(ta), min(tb)


def row(label: str, value: float, unit: str, extra: str = "") -> None:
    print(f"  {label:<44}{value:9.3f} {unit:<3} {extra}")


def main() -> None:
    robot = puu_pin.load()
    mech = robot.mechanism
    model = robot.model
    data = model.createData()
    d, d_dot, d_ddot = (
        np.array([0.01, -0.005, 0.003]),
        np.array([0.02, -0.01, 0.03]),
        np.array([0.5, -0.2, 0.1]),
    )
    q, q_dot, q_ddot = robot.configuration_acceleration(d, d_dot, d_ddot)
    ws = dynamics.solver_cache(mech)

    t_rnea = best(lambda: pin.rnea(model, data, q, q_dot, q_ddot), number=20000)
    t_sample = best(lambda: dynamics.inverse_dynamics_sample(ws, q, q_dot, q_ddot), number=20000)
    t_state = best(lambda: dynamics.inverse_dynamics_state(mech, q, q_dot, q_ddot), number=2000)
    t_robot = best(lambda: robot.inverse_dynamics(d, d_dot, d_ddot), number=5000)
    print("one inverse-dynamics sample (2R1T, default design)")
    row("pin.rnea (15-DOF tree)", t_rnea * 1e6, "us")
    row(
        "ID sample, fast path (rnea + multipliers)",
        t_sample * 1e6,
        "us",
        f"ratio to rnea {t_sample / t_rnea:.2f}",
    )
    row(
        "ID sample, checked (inverse_dynamics_state)",
        t_state * 1e6,
        "us",
        f"ratio to rnea {t_state / t_rnea:.2f}",
    )
    row(
        "Robot.inverse_dynamics(d, d_dot, d_ddot)",
        t_robot * 1e6,
        "us",
        f"ratio to rnea {t_robot / t_rnea:.2f} (target <= 15; FK + closure + kinematics + ID)",
    )
    t_batched = best(lambda: dynamics.inverse_dynamics(mech, d, d_dot, d_ddot).force[0], number=200)
    row(
        "the batched route on one sample (reference)",
        t_batched * 1e6,
        "us",
        f"{t_batched / t_robot:.1f}x slower",
    )
    try:
        import mujoco
    except ImportError:
        print("  (MuJoCo not installed: no mj_inverse ratio)")
    else:
        m = mujoco.MjModel.from_xml_string(robot.mjcf())
        mdata = mujoco.MjData(m)
        mdata.qpos[:], mdata.qvel[:], mdata.qacc[:] = q, q_dot, q_ddot
        t_id, t_mj = interleaved(
            lambda: robot.inverse_dynamics(d, d_dot, d_ddot), lambda: mujoco.mj_inverse(m, mdata)
        )
        row(
            "mujoco.mj_inverse (exported MJCF)",
            t_mj * 1e6,
            "us",
            f"Robot.inverse_dynamics / mj_inverse {t_id / t_mj:.2f} (target <= 2; "
            f"{t_id * 1e6:.1f} us, the two timed alternately)",
        )

    plan = Feed()
    traj = drilling_feed(robot.design, plan, t=np.linspace(0.0, plan.duration, 10_000))
    tool = drilling_loads.along(robot.design, traj)
    t_traj, t_rnea_traj = interleaved(
        lambda: dynamics.inverse_dynamics_pose(
            mech, traj.coords, traj.coords_dot, traj.coords_ddot, tool.wrench
        ),
        lambda: pin.rnea(model, data, q, q_dot, q_ddot),
        rounds=5,
        number=1,
        number_b=20000,
    )
    t_load = best(lambda: drilling_loads.along(robot.design, traj), repeat=5)
    print("10 000 trajectory samples (drilling feed with the drilling wrench)")
    row(
        "inverse_dynamics_pose",
        t_traj,
        "s",
        f"({t_traj / 1e4 * 1e6:.1f} us a sample = {t_traj / 1e4 / t_rnea_traj:.1f}x rnea, the two "
        f"timed alternately ({t_rnea_traj * 1e6:.2f} us); target <= 6)",
    )
    row("drilling wrench along the trajectory", t_load, "s")

    cds = pin.StdVec_RigidConstraintData()
    for cm in mech.constraint_models:
        cds.append(cm.createData())
    pin.initConstraintDynamics(model, data, mech.constraint_models, cds)
    settings = pin.ProximalSettings(1e-14, 0.0, 1)
    tau = np.zeros(model.nv)
    tau[mech.actuated_v] = robot.inverse_dynamics(d, d_dot, d_ddot)
    t_cd = best(
        lambda: pin.constraintDynamics(model, data, q, q_dot, tau, mech.constraint_models, cds, settings),
        number=20000,
    )
    stepper = simulation._Stepper(mech, simulation.BAUMGARTE_KP, simulation.BAUMGARTE_KD)
    f = tau[mech.actuated_v]
    t_euler = best(lambda: stepper.step(q, q_dot, f, None, 1e-3, "euler"), number=5000)
    t_rk4 = best(lambda: stepper.step(q, q_dot, f, None, 1e-3, "rk4"), number=2000)
    # Held at rest by the static forces: the constant f above drives a slider out of its stroke
    # within 0.4 s, which simulate() now refuses.
    still = np.zeros(3)
    hold = robot.inverse_dynamics(d, still, still)
    t_sim = best(lambda: simulation.simulate(mech, np.arange(2001) * 1e-3, d, still, hold), repeat=3)
    print("one forward-dynamics step")
    row("pin.constraintDynamics (2 x 6D, mu = 0)", t_cd * 1e6, "us")
    row("semi-implicit Euler step (Baumgarte)", t_euler * 1e6, "us")
    row("RK4 step (4 constraintDynamics)", t_rk4 * 1e6, "us")
    row(
        "simulate(), 2000 RK4 steps at rest + closure check",
        t_sim,
        "s",
        f"({t_sim / 2000 * 1e6:.1f} us a step)",
    )


if __name__ == "__main__":
    main()
