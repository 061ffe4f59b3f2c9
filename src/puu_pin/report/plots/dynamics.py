"""Figures of dynamics: actuator forces and powers along a drilling feed."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from puu_pin.dynamics import FeedDynamics
from puu_pin.report.plots.canvas import new_figure, save


def feed_figure(feed: FeedDynamics) -> Figure:
    """Forces and powers against time, the constant-feed phase shaded."""
    traj, res = feed.trajectory, feed.result
    fig = new_figure((8, 6), layout=None)
    axes = fig.subplots(2, 1, sharex=True)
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


def plot_feed(feed: FeedDynamics, path: str | Path) -> Path:
    """Write :func:`feed_figure` to ``path``."""
    return save(feed_figure(feed), path, dpi=120)
