"""Figures of the drill-tip accuracy: deflection under the drilling thrust."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from puu_pin.accuracy import TipErrorMap
from puu_pin.report.plots.canvas import fixed_margins, new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_COMPONENTS = ("x", "y", "z")


def deflection_figure(
    tilts: np.ndarray, deflections: dict[str, np.ndarray], home: dict[str, np.ndarray], thrust: float
) -> Figure:
    """Tip deflection under a thrust along the drill axis: at home (left), over tilts (right).

    Args:
        tilts: (N,) platform tilt alpha of each pose [rad] (beta = 0, tip at its home height).
        deflections: Per leg model (e.g. ``"rigid"``, ``"elastic"``), (N, 6) tip displacement [m]
            and rotation [rad], world frame.
        home: Per leg model, (6,) deflection at home (d = 0).
        thrust: The thrust [N], for the titles.
    """
    fig = new_figure((10.0, 4.0), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (1, 2), left=0.75, right=0.15, bottom=0.55, top=0.35, wgap=0.85)
    left, right = fig.subplots(1, 2)
    width = 0.8 / max(len(home), 1)
    for k, (name, dx) in enumerate(home.items()):
        x = np.arange(3) + (k - (len(home) - 1) / 2) * width
        bars = left.bar(x, dx[:3] * 1e6, width, label=name)
        left.bar_label(bars, fmt="%.3f", fontsize=7)
    left.set_xticks(np.arange(3), [f"tip {c}" for c in _COMPONENTS])
    left.set_ylabel("displacement [um]")
    left.set_title(f"{thrust:.4g} N thrust at home")
    left.axhline(0.0, color="0.5", lw=0.8)
    left.legend(fontsize=8)
    for name, dx in deflections.items():
        right.plot(
            np.degrees(tilts), np.linalg.norm(dx[:, :3], axis=1) * 1e6, label=f"{name}: |displacement|"
        )
    right.set_xlabel("drill tilt alpha [deg] (beta = 0, tip at its home height)")
    right.set_ylabel("tip displacement [um]")
    right.set_title("over the drill tilt")
    right.legend(fontsize=8)
    right.grid(alpha=0.3)
    return fig


def largest_terms(along: TipErrorMap, count: int = 10) -> dict[str, float]:
    """The ``count`` largest budget terms at the last (deepest) sample of a map along a plan [m]."""
    last = along.budget.position[-1]
    return {along.budget.sources[k]: float(last[k]) for k in np.argsort(last)[::-1][:count]}


def budget_figure(
    alpha: np.ndarray,
    beta: np.ndarray,
    grid: TipErrorMap,
    depth: np.ndarray,
    along: TipErrorMap,
    caption: str,
) -> Figure:
    """The tip error budget: over the drill tilts, along a drilling plan, and its largest terms.

    Args:
        alpha: (n,) tilts about x [rad] (rows of the grid map).
        beta: (n,) tilts about y [rad] (columns).
        grid: The map over the n x n tilts of :func:`~puu_pin.accuracy.tilt_grid`.
        depth: (K,) tip depth along the planned hole [m].
        along: The map at the K samples of the plan.
        caption: The sources and amplitudes, for the suptitle.
    """
    shape = (len(alpha), len(beta))
    grid_rms, grid_deflection = grid.position_rms.reshape(shape), grid.deflection.reshape(shape)
    plan_rms, plan_deflection, terms = along.position_rms, along.deflection, largest_terms(along)
    fig = new_figure((13.0, 7.5), layout="fixed")  # placed by hand: drawn once, not measured
    # the gap between the columns holds the top left colorbar's ticks and the terms' names
    fixed_margins(fig, (2, 2), left=0.7, right=0.55, bottom=0.55, top=0.55, wgap=1.35, hgap=0.75)
    axes = fig.subplots(2, 2)
    extent = (np.degrees(beta[0]), np.degrees(beta[-1]), np.degrees(alpha[0]), np.degrees(alpha[-1]))
    for ax, grid, title in (
        (axes[0, 0], grid_rms, "RMS tip error from tolerances and actuators [um]"),
        (axes[0, 1], grid_deflection, "tip deflection under the thrust [um]"),
    ):
        image = ax.imshow(grid * 1e6, origin="lower", extent=extent, aspect="auto", cmap="viridis")
        fig.colorbar(image, ax=ax, fraction=0.05, pad=0.03)
        ax.set_xlabel("beta [deg]")
        ax.set_ylabel("alpha [deg]")
        ax.set_title(title, fontsize=10)
    ax = axes[1, 0]
    ax.plot(depth * 1e3, plan_rms * 1e6, label="RMS error, tolerances + actuators")
    ax.plot(depth * 1e3, plan_deflection * 1e6, label="deflection under the thrust")
    ax.set_xlabel("tip depth along the planned hole [mm]")
    ax.set_ylabel("[um]")
    ax.set_title("along the drilling plan", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax = axes[1, 1]
    names = list(terms)[::-1]
    ax.barh(names, [terms[n] * 1e6 for n in names])
    ax.set_xlabel("RMS tip error of the term [um]")
    ax.set_title("largest terms at the bottom of the hole", fontsize=10)
    ax.tick_params(axis="y", labelsize=8)
    fig.suptitle(caption, fontsize=10)
    return fig


def calibration_figure(
    before: np.ndarray, after: np.ndarray, validation: np.ndarray, singular_values: np.ndarray, rank: int
) -> Figure:
    """A calibration: tip errors before and after (left), the identification spectrum (right).

    Args:
        before: (N,) |measured - nominal tip| at the measurement poses [m].
        after: (N,) |measured - calibrated tip| there [m].
        validation: (M,) |true - calibrated tip| at separate poses [m].
        singular_values: (30,) of the scaled identification Jacobian, largest first.
        rank: How many of them are identifiable.
    """
    fig = new_figure((11.0, 4.0), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (1, 2), left=0.7, right=0.15, bottom=0.55, top=0.35, wgap=0.95)
    left, right = fig.subplots(1, 2)
    bins = np.logspace(
        np.log10(max(min(after.min(), validation.min()) * 1e6, 1e-2)), np.log10(before.max() * 1e6), 40
    )
    left.hist(before * 1e6, bins=bins, alpha=0.6, label="before (nominal model)")
    left.hist(after * 1e6, bins=bins, alpha=0.6, label="after, measurement poses")
    left.hist(validation * 1e6, bins=bins, alpha=0.6, label="after, validation poses (vs truth)")
    left.set_xscale("log")
    left.set_xlabel("|tip error| [um]")
    left.set_ylabel("poses")
    left.legend(fontsize=8)
    left.set_title("tip error", fontsize=10)
    k = np.arange(1, len(singular_values) + 1)
    sv = np.where(singular_values > 0, singular_values, np.nan)
    right.semilogy(k[:rank], sv[:rank], "o", label="identifiable")
    right.semilogy(
        k[rank:], np.maximum(sv[rank:], 1e-20) if rank < len(sv) else [], "x", label="unseen (rounding)"
    )
    right.set_xlabel("singular value index")
    right.set_ylabel("singular value (scaled Jacobian)")
    right.set_title("identifiability", fontsize=10)
    right.legend(fontsize=8)
    right.grid(alpha=0.3)
    return fig
