"""The drilling-feed dynamics study: actuator force and power envelope, and its outputs.

Layer: report. Shared by ``puu-pin dynamics`` and the ``dynamics`` section of the study:
the default drilling feed (:func:`puu_pin.dynamics.trajectory.drilling_feed`), the drilling wrench
(:mod:`puu_pin.dynamics.loads`, defaults labelled as assumptions there), the inverse dynamics
over every sample, the envelope, and the error of the paper's eqs 11-13.
"""

from __future__ import annotations

import csv
from pathlib import Path

from puu_pin.dynamics.trajectory import DrillingPlan


def compute(
    design,
    plan: DrillingPlan | None = None,
    rate_hz: float = 1000.0,
    thrust_n: float | None = None,
    torque_nm: float | None = None,
    apply_load: bool = True,
    gravity: object = None,
    reactions: bool = False,
    paper: bool = True,
) -> dict:
    """Everything the drilling-dynamics outputs show, SI.

    Args:
        design: The design.
        plan: The drilling feed (default :class:`~puu_pin.dynamics.trajectory.DrillingPlan`).
        rate_hz: Samples per second [Hz].
        thrust_n: Full thrust [N] (default: the drilling-load model's assumption).
        torque_nm: Full drilling torque [N m] (default: the model's assumption).
        apply_load: Apply the drilling wrench (False: inertia and gravity only).
        gravity: (3,) gravity in the robot's base frame [m/s^2]; default (0, 0, -9.81). A base
            tilted to drill an oblique hole sees gravity tilted by the inverse of its rotation.
        reactions: Also compute every joint's reaction wrench (``result.joint_reactions``).
        paper: Also compare the paper's eqs 11-13 on the same feed (``"paper"``, else None).
    """
    import numpy as np

    from puu_pin.dynamics.inverse import envelope, inverse_dynamics_pose
    from puu_pin.dynamics.loads import DrillingLoad, along
    from puu_pin.dynamics.trajectory import drilling_feed
    from puu_pin.paper.dynamics import compare
    from puu_pin.robot import load

    robot = load(design)
    if gravity is not None:
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be a finite (3,) vector [m/s^2]; got {gravity!r}")
        # Set before the first dynamics call: the solver cache reads the model's gravity once.
        robot.model.gravity.linear = g
    traj = drilling_feed(design, plan if plan is not None else DrillingPlan(), rate=rate_hz)
    defaults = DrillingLoad()
    load_model = DrillingLoad(
        thrust=defaults.thrust if thrust_n is None else thrust_n,
        torque=defaults.torque if torque_nm is None else torque_nm,
    )
    tool = along(design, traj, load_model)
    wrench = tool.wrench if apply_load else None
    result = inverse_dynamics_pose(
        robot.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, wrench, reactions=reactions
    )
    return {
        "trajectory": traj,
        "tool": tool,
        "result": result,
        "envelope": envelope(result, traj.t),
        "paper": compare(robot.mechanism, traj).summary() if paper else None,
        "load": {"thrust_N": load_model.thrust, "torque_Nm": load_model.torque, "applied": apply_load},
    }


def format_text(figures: dict) -> str:
    """The human-readable table (units in every header)."""
    env = figures["envelope"]
    traj = figures["trajectory"]
    load = figures["load"]
    lines = [
        f"drilling feed: {len(traj)} samples over {traj.duration:.3f} s, depth "
        f"{traj.meta['depth_m'] * 1e3:.3g} mm at {traj.meta['feed_rate_m_s'] * 1e3:.3g} mm/s",
        f"tool load: thrust {load['thrust_N']:g} N, torque {load['torque_Nm']:g} N m "
        f"({'applied' if load['applied'] else 'not applied'}; defaults are assumptions, see drilling_loads)",
        "",
        f"{'actuator':<10}{'max |f| [N]':>14}{'RMS f [N]':>14}{'peak |P| [W]':>16}",
    ]
    for i in range(3):
        lines.append(
            f"{i + 1:<10}{env.max_abs_force[i]:>14.4f}{env.rms_force[i]:>14.4f}{env.peak_power[i]:>16.6f}"
        )
    lines += [
        "",
        f"peak total power [W]: {env.peak_total_power:.6f}",
        f"net actuator work [J]: {env.energy:.6f}",
        f"paper eqs 11-13 as printed vs exact: max |error| {figures['paper']['max_abs_error_N']:.4f} N, "
        f"relative {figures['paper']['relative_error']:.3g}",
    ]
    return "\n".join(lines)


def write_csv(path: Path, figures: dict) -> None:
    """One row per sample, SI units in the column names."""
    traj, res, tool = figures["trajectory"], figures["result"], figures["tool"]
    from puu_pin.dynamics.trajectory import PHASES

    power = res.force * res.d_dot
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["t_s", "phase"]
            + [f"d{i}_m" for i in (1, 2, 3)]
            + [f"f{i}_N" for i in (1, 2, 3)]
            + [f"power{i}_W" for i in (1, 2, 3)]
            + ["depth_m", "thrust_N", "torque_Nm"]
        )
        for k in range(len(traj)):
            writer.writerow(
                [f"{traj.t[k]:.6f}", PHASES[traj.phase[k]]]
                + [f"{x:.9e}" for x in res.d[k]]
                + [f"{x:.9e}" for x in res.force[k]]
                + [f"{x:.9e}" for x in power[k]]
                + [f"{tool.depth[k]:.9e}", f"{tool.wrench[k, 2]:.9e}", f"{tool.wrench[k, 5]:.9e}"]
            )


def figure(figures: dict):
    """Forces and powers against time, the drilling phase shaded (a matplotlib figure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    traj, res = figures["trajectory"], figures["result"]
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for i in range(3):
        axes[0].plot(traj.t, res.force[:, i], label=f"f{i + 1}")
        axes[1].plot(traj.t, res.force[:, i] * res.d_dot[:, i], label=f"P{i + 1}")
    for ax in axes:
        ax.axvspan(traj.meta["drill_start_s"], traj.meta["drill_end_s"], color="0.9", zorder=0)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
    axes[0].set_ylabel("actuator force [N]")
    axes[1].set_ylabel("actuator power [W]")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title("Drilling feed: inverse dynamics (shaded: constant feed)")
    fig.tight_layout()
    return fig


def write_plot(path: Path, figures: dict) -> None:
    """Write :func:`figure` as a PNG."""
    import matplotlib.pyplot as plt

    fig = figure(figures)
    fig.savefig(path, dpi=120)
    plt.close(fig)
