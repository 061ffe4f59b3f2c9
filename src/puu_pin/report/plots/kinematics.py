"""Figures of kinematics: actuator curves against each tilt, parasitic motion, singularity maps."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from puu_pin.report.plots.canvas import fixed_margins, new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

TILTS = ("alpha", "beta")
"""The two tilt coordinates of the 2R1T layout; each curve holds the other one at zero."""


def actuator_curves_figure(
    angles: np.ndarray, displacements: Mapping[str, np.ndarray], parasitic: Mapping[str, np.ndarray]
) -> Figure:
    """Actuator displacements against each tilt, and the parasitic motion along alpha = beta.

    Args:
        angles: (N,) tilt angles [rad].
        displacements: Per tilt of :data:`TILTS`, the (N, 3) actuator displacements [m] with the
            other tilt at zero and z at the home height (NaN where a limit is hit).
        parasitic: ``x`` and ``y`` [m] and ``gamma`` [rad], (N,) each, along alpha = beta = angles.
    """
    fig = new_figure((13, 3.6), layout="fixed")  # placed by hand: drawn once, not measured or cropped
    fixed_margins(fig, (1, 3), left=0.7, right=0.12, bottom=0.55, top=0.3, wgap=0.8)
    axes = fig.subplots(1, 3)
    deg = np.degrees(angles)
    for ax, tilt in zip(axes[:2], TILTS, strict=True):
        other = TILTS[1 - TILTS.index(tilt)]
        ax.plot(deg, 1e3 * displacements[tilt])
        ax.set(xlabel=f"{tilt} [deg] ({other} = 0, z = z0)", ylabel="actuator d [mm]")
        ax.legend(["leg 1", "leg 2", "leg 3"], fontsize=8)
    axes[2].plot(deg, 1e3 * parasitic["x"], label="x [mm]")
    axes[2].plot(deg, 1e3 * parasitic["y"], label="y [mm]")
    axes[2].plot(deg, np.degrees(parasitic["gamma"]), label="gamma [deg]")
    axes[2].set(xlabel="alpha = beta [deg]", title="parasitic motion")
    axes[2].legend(fontsize=8)
    return fig


def singularity_maps_figure(
    axis: np.ndarray,
    condition: np.ndarray,
    det_A: np.ndarray,
    det_B: np.ndarray,
    names: Sequence[str],
    unit: str,
) -> Figure:
    """Maps of log10 cond(J), det A and det B over a square grid of two coordinates.

    Args:
        axis: (n,) grid values of both coordinates, in ``unit`` (as shown on the axes).
        condition: (n, n) condition numbers, first coordinate along the rows.
        det_A: (n, n) normalised det A (0: Type I singularity).
        det_B: (n, n) normalised det B (0: Type II); its zero contour is drawn red when it
            changes sign on the grid.
        names: The names of the two coordinates (rows, columns).
        unit: Their unit on the axes (``"deg"`` or ``"mm"``).
    """
    fig = new_figure((15, 4.2), layout="fixed")  # placed by hand: drawn once, not measured or cropped
    # each colorbar takes its room (and its ticks' gap) out of its axes
    fixed_margins(fig, (1, 3), left=0.7, right=0.5, bottom=0.55, top=0.3, wgap=1.2)
    axes = fig.subplots(1, 3)
    panels = (
        (np.log10(condition), "log10 cond(J) (angle columns / r)"),
        (det_A, "normalised det A (0: Type I)"),
        (det_B, "normalised det B (0: Type II)"),
    )
    for ax, (values, title) in zip(axes, panels, strict=True):
        image = ax.pcolormesh(axis, axis, values, shading="auto")
        if np.nanmin(det_B) < 0.0 < np.nanmax(det_B):
            ax.contour(axis, axis, det_B, levels=[0.0], colors="r")
        ax.set(xlabel=f"{names[1]} [{unit}]", ylabel=f"{names[0]} [{unit}]", title=title)
        fig.colorbar(image, ax=ax, fraction=0.06, pad=0.03)
    return fig


__all__ = ["TILTS", "actuator_curves_figure", "singularity_maps_figure"]
