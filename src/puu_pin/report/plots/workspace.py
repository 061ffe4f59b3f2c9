"""Figures of a workspace: slices of the coordinate grid and the cloud of drill-tip positions."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from puu_pin.analysis import COLLISION, NOT_EVALUATED, REACHABLE, REASONS, SINGULAR, WorkspaceResult
from puu_pin.kinematics import BRANCH, REACH, STROKE, U_JOINT
from puu_pin.report.plots.canvas import fixed_margins, new_figure, save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

STATUS_COLOURS = {
    REACHABLE: "#2ca02c", REACH: "#7f7f7f", STROKE: "#1f77b4", U_JOINT: "#9467bd",
    BRANCH: "#8c564b", SINGULAR: "#ff7f0e", COLLISION: "#d62728", NOT_EVALUATED: "#ffffff",
}
"""Colour of each workspace sample status (:data:`puu_pin.analysis.REASONS` names them)."""


def _labels(result: WorkspaceResult) -> tuple[list[str], list[float]]:
    """Axis labels of the three coordinates and the factors from SI to the units they name."""
    if result.design.mobility == "2R1T":
        return ["alpha [deg]", "beta [deg]", "z [mm]"], [180 / math.pi, 180 / math.pi, 1e3]
    return ["x [mm]", "y [mm]", "z [mm]"], [1e3, 1e3, 1e3]


def plot_slices(result: WorkspaceResult, path: str | Path, color: str = "condition", levels: int = 6) -> Path:
    """Write :func:`slices_figure` to ``path`` (PNG, PDF or SVG by suffix) and return the path."""
    return save(slices_figure(result, color, levels), path, dpi=110)


def slices_figure(result: WorkspaceResult, color: str = "condition", levels: int = 6) -> Figure:
    """Slices of the first two coordinates at several z levels, coloured by 1/kappa or reason.

    Args:
        result: A workspace result.
        color: ``"condition"`` (1/kappa of reachable samples) or ``"reason"`` (status colours).
        levels: Number of z slices.
    """
    if color not in ("condition", "reason"):
        raise ValueError(f"color must be 'condition' or 'reason'; got {color!r}")
    labels, scale = _labels(result)
    z = result.coords[:, 2]
    zs = result.axes[2] if result.axes is not None else np.linspace(z.min(), z.max(), levels)
    pick = np.unique(np.linspace(0, len(zs) - 1, min(levels, len(zs))).round().astype(int))
    width = 0.5 * (np.min(np.diff(zs)) if len(zs) > 1 else 1.0)
    cols = min(3, len(pick))
    rows = math.ceil(len(pick) / cols)
    fig = new_figure((4.2 * cols, 3.8 * rows), layout="fixed")
    # room for the tick and axis labels, the titles, the colorbar (its room is taken from the
    # axes) or the legend of the reasons below: laid out once, not measured at each draw
    fixed_margins(fig, (rows, cols), left=0.7, right=0.75 if color == "condition" else 0.12,
                  bottom=1.05 if color == "reason" else 0.5, top=0.62, wgap=0.8, hgap=0.75)
    mappable = None
    for k, j in enumerate(pick):
        ax = fig.add_subplot(rows, cols, k + 1)
        sel = np.abs(z - zs[j]) <= width + 1e-12
        x, y = result.coords[sel, 0] * scale[0], result.coords[sel, 1] * scale[1]
        if color == "condition":
            c = result.inverse_condition[sel]
            ok = result.reachable[sel]
            ax.scatter(x[~ok], y[~ok], s=4, c="#dddddd", marker="s", linewidths=0)
            mappable = ax.scatter(x[ok], y[ok], s=6, c=c[ok], cmap="viridis", vmin=0, vmax=1, marker="s",
                                  linewidths=0)
        else:
            for code, colour in STATUS_COLOURS.items():
                m = result.status[sel] == code
                if m.any():
                    ax.scatter(x[m], y[m], s=6, c=colour, marker="s", linewidths=0, label=REASONS[code])
        ax.set_title(f"{labels[2].split()[0]} = {zs[j] * scale[2]:.1f} mm", fontsize=9)
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
    if color == "condition" and mappable is not None:
        fig.colorbar(mappable, ax=fig.axes, label="1/kappa (grey: not reachable)", fraction=0.03, pad=0.02)
    else:
        handles, names = fig.axes[0].get_legend_handles_labels()
        seen = dict(zip(names, handles, strict=True))
        for ax in fig.axes[1:]:
            h, nm = ax.get_legend_handles_labels()
            seen.update(zip(nm, h, strict=True))
        fig.legend(list(seen.values()), list(seen.keys()), loc="outside lower center", ncol=3, fontsize=8,
                   markerscale=2)
    fig.suptitle(f"workspace slices, coloured by {color}")
    return fig


def plot_cloud(
    result: WorkspaceResult, path: str | Path, color: str = "condition", max_points: int = 20000
) -> Path:
    """Write :func:`cloud_figure` to ``path`` (PNG, PDF or SVG by suffix) and return the path."""
    return save(cloud_figure(result, color, max_points), path, dpi=110)


def cloud_figure(result: WorkspaceResult, color: str = "condition", max_points: int = 20000) -> Figure:
    """3D cloud of drill tip positions [mm], coloured by 1/kappa (reachable) or by reason.

    Samples whose IK failed have no tip position, so the reason colouring shows reachable,
    singular and colliding samples only.
    """
    if color not in ("condition", "reason"):
        raise ValueError(f"color must be 'condition' or 'reason'; got {color!r}")
    fig = new_figure((8, 7), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (1, 1), left=0.0, right=0.05, bottom=0.0, top=0.2)  # a 3D axes pads its own labels
    ax = fig.add_subplot(projection="3d")
    has_tip = np.all(np.isfinite(result.tip), axis=1)
    idx = np.flatnonzero(has_tip if color == "reason" else result.reachable)
    if len(idx) > max_points:
        idx = np.random.default_rng(0).choice(idx, max_points, replace=False)
    p = result.tip[idx] * 1e3
    if color == "condition":
        values = result.inverse_condition[idx]
        m = ax.scatter(p[:, 0], p[:, 1], p[:, 2], c=values, cmap="viridis", vmin=0, vmax=1, s=2)
        fig.colorbar(m, ax=ax, label="1/kappa", shrink=0.7)
    else:
        for code, colour in STATUS_COLOURS.items():
            sel = result.status[idx] == code
            if sel.any():
                ax.scatter(p[sel, 0], p[sel, 1], p[sel, 2], c=colour, s=2, label=REASONS[code])
        ax.legend(fontsize=7, markerscale=4)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title(f"drill_tip positions, coloured by {color}")
    return fig
