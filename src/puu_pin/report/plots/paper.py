"""Figures of the paper's claims: its Fig. 5 (actuator positions against each tilt) recomputed."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from puu_pin.report.plots.canvas import fixed_margins, new_figure
from puu_pin.report.plots.kinematics import TILTS

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def figure5(angles: np.ndarray, curves: Mapping[str, Mapping[float, np.ndarray]], stroke: float) -> Figure:
    """The paper's Fig. 5: actuator positions against alpha (5a) and beta (5b), per initial angle.

    Args:
        angles: (N,) tilt angles [deg].
        curves: Per tilt of :data:`~puu_pin.report.plots.kinematics.TILTS`, the (N, 3) actuator
            displacements [m] by initial angle theta0 [deg] (the other tilt zero, z = z0).
        stroke: Slider stroke [m], drawn dashed at +-stroke.
    """
    fig = new_figure((12, 4), layout="fixed")  # placed by hand: drawn once, not measured or cropped
    # the legend of the twelve curves right of the plots
    fixed_margins(fig, (1, 2), left=0.75, right=1.75, bottom=0.55, top=0.35, wgap=0.3)
    axes = fig.subplots(1, 2, sharey=True)
    for ax, tilt in zip(axes, TILTS, strict=True):
        for k, (theta0, d) in enumerate(curves[tilt].items()):
            for leg, style in zip(range(3), ("-", "--", ":"), strict=True):
                label = f"theta0 {theta0:g} deg, leg {leg + 1}" if tilt == TILTS[0] else None
                ax.plot(angles, 1e3 * d[:, leg], style, color=f"C{k}", label=label)
        for bound in (-stroke, stroke):
            ax.axhline(1e3 * bound, color="0.5", lw=0.8, ls="--")
        other = TILTS[1 - TILTS.index(tilt)]
        panel = "ab"[TILTS.index(tilt)]
        ax.set(xlabel=f"{tilt} [deg] ({other} = 0, z = z0)", title=f"Fig. 5{panel}")
    axes[0].set_ylabel("actuator d [mm]")
    fig.legend(loc="center right", fontsize=7)
    return fig


__all__ = ["figure5"]
