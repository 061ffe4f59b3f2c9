"""Figures of the drilling process: a run's forces, tip path, temperature and dose; the force fits."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from puu_pin.process import NECROSIS_CEM43
from puu_pin.report.plots.canvas import fixed_margins, new_figure, save

if TYPE_CHECKING:
    from matplotlib.figure import Figure

RUN_FIGURES = ("forces", "tip", "temperature", "dose")
"""The figures of one run, written as ``drill_<name>.png``."""


def _mark(ax, run, x_of_time) -> None:
    for time, colour, label in (
        (run.breakthrough_time, "#d62728", "breakthrough"),
        (run.detected_time, "#2ca02c", "detected"),
        (run.stop_time, "#9467bd", "stop command"),
    ):
        if time is not None:
            ax.axvline(x_of_time(time), color=colour, ls="--", lw=1, label=label)


def forces_figure(run) -> Figure:
    """Thrust (true and measured) and torque against the tip depth, the detection marked."""
    fig = new_figure((7.5, 5), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (2, 1), left=0.8, right=0.15, bottom=0.55, top=0.4, hgap=0.35)
    ax = fig.add_subplot(211)
    depth = run.depth * 1e3

    def at(time):
        return float(np.interp(time, run.t, depth))

    ax.plot(depth, run.thrust_measured, color="#bbbbbb", lw=0.6, label="sensor (noise)")
    ax.plot(depth, run.thrust, color="#1f77b4", lw=1.2, label="thrust")
    ax.axvspan(run.far_exit * 1e3, depth.max(), color="#d62728", alpha=0.08, label="past the far surface")
    _mark(ax, run, at)
    ax.set_ylabel("thrust [N]")
    ax.legend(fontsize=7, loc="upper left")
    bx = fig.add_subplot(212, sharex=ax)
    bx.plot(depth, run.torque * 1e3, color="#ff7f0e")
    _mark(bx, run, at)
    bx.set_xlabel("tip depth past the entry [mm]")
    bx.set_ylabel("torque [N mm]")
    fig.suptitle(f"overdrill {run.overdrill * 1e3:.3f} mm", fontsize=9)
    return fig


def tip_figure(run) -> Figure:
    """The tip's path: depth over time (commanded, rigid robot, compliant tip) and the deflection."""
    fig = new_figure((7.5, 5), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (2, 1), left=0.8, right=0.15, bottom=0.55, top=0.15, hgap=0.35)
    ax = fig.add_subplot(211)
    u = np.asarray(run.options.get("target_m")) - np.asarray(run.options.get("entry_m"))
    u = u / np.linalg.norm(u)
    entry = np.asarray(run.options["entry_m"])
    ax.plot(run.t, run.depth_command * 1e3, color="#999999", lw=1, label="commanded")
    ax.plot(run.t, (run.tip_rigid - entry) @ u * 1e3, color="#1f77b4", lw=1, label="rigid robot")
    ax.plot(run.t, run.depth * 1e3, color="#d62728", lw=1, ls="--", label="tip (compliance)")
    ax.axhline(run.far_exit * 1e3, color="k", lw=0.8, label="far surface")
    _mark(ax, run, lambda time: time)
    ax.set_ylabel("depth [mm]")
    ax.legend(fontsize=7)
    bx = fig.add_subplot(212, sharex=ax)
    bx.plot(run.t, (run.tip - run.tip_rigid) @ u * 1e6, color="#d62728", label="along the hole")
    lateral = np.linalg.norm((run.tip - run.tip_rigid) - np.outer((run.tip - run.tip_rigid) @ u, u), axis=1)
    bx.plot(run.t, lateral * 1e6, color="#2ca02c", label="across")
    bx.set_xlabel("time [s]")
    bx.set_ylabel("tip deflection C w [um]")
    bx.legend(fontsize=7)
    return fig


def _field(run, values, label, levels=None, log=False) -> Figure:
    grid = run.heat.thermal.grid
    fig = new_figure((7, 4.5), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (1, 1), left=0.7, right=0.15, bottom=0.55, top=0.15)  # the colorbar's from the axes
    ax = fig.add_subplot(111)
    r, z = grid.r_edges * 1e3, grid.z_edges * 1e3
    data = np.log10(np.maximum(values, 1e-6)) if log else values
    mesh = ax.pcolormesh(
        np.concatenate([-r[::-1], r[1:]]), z, np.hstack([data[:, ::-1], data]), cmap="inferno"
    )
    fig.colorbar(mesh, ax=ax, label=label)
    if levels is not None:
        rc = grid.r * 1e3
        ax.contour(
            np.concatenate([-rc[::-1], rc]),
            grid.z * 1e3,
            np.hstack([data[:, ::-1], data]),
            levels,
            colors="#00ffff",
            linewidths=1,
        )
    a = 0.5 * run.options["diameter_m"] * 1e3
    ax.axvline(-a, color="w", lw=0.8, ls=":")
    ax.axvline(a, color="w", lw=0.8, ls=":")
    ax.axhline(run.far_exit * 1e3, color="w", lw=0.8, ls="--")
    ax.invert_yaxis()
    ax.set_xlabel("distance from the hole's axis [mm]")
    ax.set_ylabel("depth [mm]")
    ax.set_aspect("equal")
    return fig


def temperature_figure(run) -> Figure:
    """The peak temperature of every point of the bone over the run (axisymmetric section)."""
    return _field(run, run.heat.thermal.peak_c, "peak temperature [degC]")


def dose_figure(run, threshold: float = NECROSIS_CEM43) -> Figure:
    """log10 of the thermal dose [CEM43 min], the necrosis threshold as a contour."""
    return _field(run, run.heat.thermal.cem43, "log10 CEM43 [min]", levels=[np.log10(threshold)], log=True)


def run_figures(run) -> dict[str, Figure]:
    """Every figure of a run by name (:data:`RUN_FIGURES`; the heat ones when the run has heat)."""
    out = {"forces": forces_figure(run), "tip": tip_figure(run)}
    if run.heat is not None:
        out |= {"temperature": temperature_figure(run), "dose": dose_figure(run, run.heat.threshold)}
    return out


def plot_run(run, folder: str | Path, prefix: str = "drill_") -> list[Path]:
    """Write every figure of a run as ``<prefix><name>.png`` into ``folder``."""
    folder = Path(folder)
    return [save(fig, folder / f"{prefix}{name}.png") for name, fig in run_figures(run).items()]


def fits_figure(report) -> Figure:
    """Each shipped table (mean +- sd) beside the fitted law, thrust and torque against the speed."""
    fig = new_figure((9, 4), layout="fixed")  # placed by hand: drawn once, not measured
    fixed_margins(fig, (1, 2), left=0.75, right=0.12, bottom=0.55, top=0.4, wgap=0.9)
    ax, bx = fig.add_subplot(121), fig.add_subplot(122)
    colours = {}
    for i, row in enumerate(report.rows):
        colour = colours.setdefault(row.material, f"C{len(colours)}")
        label = row.material if i == 0 or report.rows[i - 1].material != row.material else None
        ax.errorbar(
            row.speed_rpm,
            row.thrust,
            yerr=np.nan_to_num(row.thrust_sd),
            fmt="o",
            color=colour,
            label=label,
            capsize=3,
        )
        bx.errorbar(
            row.speed_rpm,
            row.torque * 1e3,
            yerr=np.nan_to_num(row.torque_sd) * 1e3,
            fmt="o",
            color=colour,
            capsize=3,
        )
    for material, fit in report.fits.items():
        rows = [r for r in report.rows if r.material == material]
        speeds = np.linspace(min(r.speed_rpm for r in rows) * 0.9, max(r.speed_rpm for r in rows) * 1.1, 40)
        thrust, torque = fit.evaluate(rows[0].feed, speeds, rows[0].diameter)
        ax.plot(speeds, thrust, color=colours[material], lw=1)
        bx.plot(speeds, torque * 1e3, color=colours[material], lw=1)
    ax.set_yscale("log")
    bx.set_yscale("log")
    ax.set_xlabel("spindle speed [rpm]")
    bx.set_xlabel("spindle speed [rpm]")
    ax.set_ylabel("thrust [N]")
    bx.set_ylabel("torque [N mm]")
    ax.legend(fontsize=7)
    fig.suptitle("shipped measurements (mean +- sd) and the fitted law (lines)", fontsize=9)
    return fig


def scenarios_figure(rows: list[dict]) -> Figure:
    """Peak thrust, overdrill and peak wall temperature against the feed, one line per speed.

    ``rows``: dicts with feed_m_s, speed_rpm, peak_thrust_N, overdrill_m, temperature_max_c.
    """
    fig = new_figure((10, 3.4))
    axes = [fig.add_subplot(1, 3, i + 1) for i in range(3)]
    for speed in sorted({r["speed_rpm"] for r in rows}):
        sel = sorted((r for r in rows if r["speed_rpm"] == speed), key=lambda r: r["feed_m_s"])
        feed = [r["feed_m_s"] * 1e3 for r in sel]
        axes[0].plot(feed, [r["peak_thrust_N"] for r in sel], "o-", label=f"{speed:g} rpm")
        axes[1].plot(feed, [r["overdrill_m"] * 1e3 for r in sel], "o-")
        axes[2].plot(feed, [r["temperature_max_c"] for r in sel], "o-")
    for ax, label in zip(
        axes, ("peak thrust [N]", "overdrill [mm]", "peak wall temperature [degC]"), strict=True
    ):
        ax.set_xlabel("feed [mm/s]")
        ax.set_ylabel(label)
    axes[0].legend(fontsize=8)
    return fig
