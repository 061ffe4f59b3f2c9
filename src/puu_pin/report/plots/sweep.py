"""Figures of a design sweep: each criterion against each varied parameter."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from puu_pin.design import PARAMETERS
from puu_pin.report.plots.canvas import new_figure, save
from puu_pin.studies import CRITERIA, SweepTable


def plot_table(table: SweepTable, path: str | Path) -> Path:
    """Each criterion against each numeric varied parameter (one panel each), failed rows as x.

    Lengths are shown in mm and angles in deg (the axis labels say so); a single swept parameter
    gets lines through the points.
    """
    numeric = [p for p in table.parameters if table.column(p).dtype.kind == "f"]
    others = [p for p in table.parameters if p not in numeric]
    if not numeric:
        numeric = ["index"]
    rows, cols = len(table.criteria), len(numeric)
    fig = new_figure((3.6 * cols + 1.0, 2.6 * rows + 0.6))
    ok = table.ok
    groups = [("", np.ones(len(table), dtype=bool))]
    if others:
        keys = [" ".join(f"{o}={v}" for o, v in zip(others, combo, strict=True))
                for combo in zip(*(table.column(o) for o in others), strict=True)]
        groups = [(g, np.array([k == g for k in keys])) for g in dict.fromkeys(keys)]
    for i, criterion in enumerate(table.criteria):
        y = table.column(criterion)
        for j, param in enumerate(numeric):
            ax = fig.add_subplot(rows, cols, i * cols + j + 1)
            x, label = _shown(param, table.column(param))
            for name, mask in groups:
                good = mask & np.isfinite(y)
                style = "o-" if len(numeric) == 1 else "o"
                ax.plot(x[good], y[good], style, ms=3, label=name or None)
                bad = mask & ~ok
                floor = np.nanmin(y) if np.isfinite(y).any() else 0.0  # failed rows without a value
                ax.plot(x[bad], np.where(np.isfinite(y[bad]), y[bad], floor), "x", color="#d62728", ms=5)
            if i == rows - 1:
                ax.set_xlabel(label)
            if j == 0:
                ax.set_ylabel(f"{criterion}\n[{CRITERIA[criterion].unit}]", fontsize=8)
            if others and i == 0 and j == cols - 1:
                ax.legend(fontsize=7)
    fig.suptitle(f"sweep of {len(table)} designs ({int(ok.sum())} ok; x: failed)")
    return save(fig, path, dpi=100)


def _shown(name: str, values: np.ndarray) -> tuple[np.ndarray, str]:
    """Values and axis label in the units people read: mm for lengths, deg for angles."""
    unit = PARAMETERS[name].unit if name in PARAMETERS else ""
    if unit == "m":
        return values * 1e3, f"{name} [mm]"
    if unit == "rad":
        return np.degrees(values), f"{name} [deg]"
    return values, f"{name} [{unit}]" if unit else name
