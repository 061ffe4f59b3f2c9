"""Figures of dynamics: actuator forces, powers and joint reactions along a drilling feed."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from puu_pin.dynamics import FeedDynamics
from puu_pin.report.plots.canvas import fixed_margins, new_figure, save

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure


def _forces_and_powers(force_axes: Axes, power_axes: Axes, feed: FeedDynamics) -> None:
    """Each actuator's force [N] and power [W] against time [s]."""
    traj, res = feed.trajectory, feed.result
    for i in range(3):
        force_axes.plot(traj.t, res.force[:, i], label=f"f{i + 1}")
        power_axes.plot(traj.t, res.force[:, i] * res.d_dot[:, i], label=f"P{i + 1}")


def _shade_cutting(ax: Axes, feed: FeedDynamics) -> None:
    """Shade the time span of the constant feed (the bit cutting)."""
    meta = feed.trajectory.meta
    ax.axvspan(meta["drill_start_s"], meta["drill_end_s"], color="0.9", zorder=0)


def feed_figure(feed: FeedDynamics) -> Figure:
    """Forces and powers against time, the constant-feed phase shaded."""
    fig = new_figure((8, 6), layout="fixed")  # placed by hand: drawn once, not measured or cropped
    fixed_margins(fig, (2, 1), left=0.8, right=0.15, bottom=0.55, top=0.4, hgap=0.15)
    axes = fig.subplots(2, 1, sharex=True)
    _forces_and_powers(axes[0], axes[1], feed)
    for ax in axes:
        _shade_cutting(ax, feed)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
    axes[0].set_ylabel("actuator force [N]")
    axes[1].set_ylabel("actuator power [W]")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title("Drilling feed: inverse dynamics (shaded: constant feed)")
    return fig


def plan_dynamics_figure(feed: FeedDynamics, reactions: Mapping[str, np.ndarray]) -> Figure:
    """Forces, powers and U-joint reaction forces along a drilling plan's feed, cutting shaded.

    Args:
        feed: The feed's inverse dynamics.
        reactions: Per U-joint, the (N,) magnitude of its reaction force [N] (local joint
            frame) at the feed's samples.
    """
    fig = new_figure((8, 8.5), layout="fixed")  # placed by hand: drawn once, not measured or cropped
    fixed_margins(fig, (3, 1), left=0.8, right=0.15, bottom=0.55, top=0.15, hgap=0.15)
    axes = fig.subplots(3, 1, sharex=True)
    _forces_and_powers(axes[0], axes[1], feed)
    for name, force in reactions.items():
        axes[2].plot(feed.trajectory.t, force, label=name, lw=1)
    labels = ("actuator force [N]", "actuator power [W]", "|U-joint reaction force| [N]")
    for ax, label in zip(axes, labels, strict=True):
        _shade_cutting(ax, feed)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=3 if ax is axes[2] else 1)
    axes[2].set_xlabel("time [s]")
    return fig


def plot_feed(feed: FeedDynamics, path: str | Path) -> Path:
    """Write :func:`feed_figure` to ``path``."""
    return save(feed_figure(feed), path, dpi=120)


__all__ = ["feed_figure", "plan_dynamics_figure", "plot_feed"]
