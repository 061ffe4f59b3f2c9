"""Figures of drilling: the map of feasible drill directions at an entry point."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from puu_pin.analysis import DirectionMap
from puu_pin.report.plots.canvas import fixed_margins, new_figure, save

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plot_direction_map(dmap: DirectionMap, path: str | Path) -> Path:
    """:func:`direction_map_figure` saved to ``path`` (110 dpi)."""
    return save(direction_map_figure(dmap), path, dpi=110)


def direction_map_figure(dmap: DirectionMap) -> Figure:
    """A polar map of the feasible directions (Agg canvas), coloured by the smallest clearance [mm]."""
    fig = new_figure((6, 5.5), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (1, 1), left=0.45, right=0.1, bottom=0.35, top=0.75)  # the colorbar's from the axes
    ax = fig.add_subplot(projection="polar")
    A, P = np.meshgrid(dmap.azimuth, np.degrees(dmap.polar))
    value = np.where(dmap.feasible, dmap.clearance * 1e3, np.nan)
    ax.scatter(A[~dmap.feasible], P[~dmap.feasible], c="#d62728", marker="x", s=30, label="infeasible")
    m = ax.scatter(
        A[dmap.feasible], P[dmap.feasible], c=value[dmap.feasible], cmap="viridis", s=40, label="feasible"
    )
    fig.colorbar(m, ax=ax, label="smallest clearance [mm]", shrink=0.7)
    ax.set_title("drill directions at the entry (radius: angle from the inward normal [deg])", fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    return fig
