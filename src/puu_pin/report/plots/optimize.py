"""Figures of an optimization: convergence and the Pareto front."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from puu_pin.exceptions import SweepError
from puu_pin.report.plots.canvas import new_figure, save
from puu_pin.studies import CRITERIA, PENALTY, OptimizeResult


def plot_convergence(result: OptimizeResult, path: str | Path) -> Path:
    """The objective of every evaluation and the best so far, against the generation."""
    fig = new_figure((6.5, 4.0))
    ax = fig.add_subplot()
    gen = np.array([r["generation"] for r in result.rows])
    obj = np.array([r["objective"] for r in result.rows])
    ok = obj < PENALTY
    ax.plot(gen[ok], obj[ok], ".", color="0.6", ms=4, label="evaluations")
    ax.plot(range(len(result.history)), result.history, "o-", color="C3", label="best so far")
    terms = " + ".join(
        f"{o.weight:g} x {'-' if o.sense == 'max' else ''}{o.criterion}" for o in result.objectives
    )
    ax.set(xlabel="generation (0: initial population)", ylabel=f"objective = {terms}",
           title="differential evolution")
    ax.legend(fontsize=8)
    return save(fig, path, dpi=100)


def plot_pareto(result: OptimizeResult, path: str | Path) -> Path:
    """Every evaluated design and the Pareto front, for each pair of objectives."""
    terms = result.objectives
    if len(terms) < 2:
        raise SweepError("a Pareto plot needs two or more objectives")
    pairs = [(a, b) for a in range(len(terms)) for b in range(a + 1, len(terms))]
    fig = new_figure((5.0 * len(pairs), 4.2))
    ok = [r for r in result.rows if r["status"] == "ok"]
    for k, (a, b) in enumerate(pairs):
        ax = fig.add_subplot(1, len(pairs), k + 1)
        ca, cb = terms[a].criterion, terms[b].criterion
        gens = np.array([r["generation"] for r in ok])
        m = ax.scatter(
            [r[ca] for r in ok], [r[cb] for r in ok], c=gens, cmap="viridis", s=10, label="evaluated"
        )
        front = sorted(result.pareto, key=lambda r: r[ca])
        ax.plot([r[ca] for r in front], [r[cb] for r in front], "o-", color="C3", ms=5, mfc="none",
                label=f"Pareto front ({len(front)})")
        ax.plot([result.best[ca]], [result.best[cb]], "*", color="k", ms=12, label="best objective")
        ax.set(xlabel=f"{ca} [{CRITERIA[ca].unit}] ({terms[a].sense})",
               ylabel=f"{cb} [{CRITERIA[cb].unit}] ({terms[b].sense})")
        ax.legend(fontsize=7)
    fig.colorbar(m, ax=fig.axes, label="generation")
    return save(fig, path, dpi=100)


def write_plots(result: OptimizeResult, out: str | Path) -> list[Path]:
    """``convergence.png`` and, with two or more objectives, ``pareto.png`` in ``out``."""
    out = Path(out)
    files = [plot_convergence(result, out / "convergence.png")]
    if len(result.objectives) >= 2:
        files.append(plot_pareto(result, out / "pareto.png"))
    return files
