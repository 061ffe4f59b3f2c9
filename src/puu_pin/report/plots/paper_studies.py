"""Figures of the paper's parameter studies: the largest tilt against the leg length and theta0."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from puu_pin.report.plots.canvas import fixed_margins, new_figure
from puu_pin.studies import PAPER_STUDY_LIMITS, PAPER_STUDY_READINGS, PAPER_STUDY_TILTS, SweepTable

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def paper_studies_figure(
    tables: Mapping[bool, SweepTable], labels: Sequence[tuple[str, Any]], readings: Sequence[str]
) -> Figure:
    """Largest tilt [deg] against the leg length (both readings) and against the initial angle.

    Args:
        tables: The sweeps of :func:`~puu_pin.studies.run_paper_studies`, by U-joint limits on
            (solid) or off (dashed).
        labels: Per design row, its (study, value) label from
            :func:`~puu_pin.studies.paper_study_designs` (leg lengths [m], theta0 [deg]).
        readings: Names of the two leg-length readings, in the order of
            :data:`~puu_pin.studies.PAPER_STUDY_READINGS`, for the legend.
    """
    fig = new_figure((13, 5.5), layout="fixed")  # placed by hand: drawn once, not measured or cropped
    # below each plot its legend (four rows of two); the leg-length one, the wider, on a wider plot
    fixed_margins(fig, (1, 2), left=1.0, right=0.15, bottom=1.45, top=0.4, wgap=1.2)
    axes = fig.subplots(1, 2, width_ratios=(1.4, 1.0))
    for u, table in tables.items():
        style = "-" if u else "--"
        for colour, (about, criterion) in zip(("C0", "C1"), PAPER_STUDY_TILTS.items(), strict=True):
            values = np.degrees(table.column(criterion))
            for k, key in enumerate(PAPER_STUDY_READINGS):
                idx = [i for i, (study, _) in enumerate(labels) if study == key]
                axes[0].plot(
                    [1e3 * labels[i][1] for i in idx],
                    values[idx],
                    style,
                    marker="os"[k],
                    color=colour,
                    label=f"about {about}, {readings[k]}, {PAPER_STUDY_LIMITS[u]}",
                )
            idx = [i for i, (study, _) in enumerate(labels) if study == "theta0"]
            axes[1].plot(
                [labels[i][1] for i in idx],
                values[idx],
                style,
                marker="o",
                color=colour,
                label=f"about {about}, {PAPER_STUDY_LIMITS[u]}",
            )
    axes[0].set(xlabel="leg length L [mm]", ylabel="largest tilt [deg]", title="leg-length study")
    axes[1].set(xlabel="initial angle theta0 [deg]", ylabel="largest tilt [deg]", title="initial-angle study")
    for ax in axes:  # below the plots: eight curves would hide each other's ends
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    return fig


__all__ = ["paper_studies_figure"]
