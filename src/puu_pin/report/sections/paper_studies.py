"""The study's section on the paper's leg-length and initial-angle studies, reproduced by a sweep.

The sweeps and their designs are :mod:`puu_pin.studies.paper_studies`'; this section tabulates
the change of the largest tilt beside the paper's numbers (:data:`puu_pin.paper.PAPER`) and
draws :func:`~puu_pin.report.plots.paper_studies.paper_studies_figure`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from puu_pin.paper import LEG_STUDY_M, PAPER, THETA0_STUDY_DEG, leg_length_variants, percent_change, trend
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.paper_studies import paper_studies_figure
from puu_pin.studies import (
    PAPER_STUDY_CRITERIA,
    PAPER_STUDY_LIMITS,
    PAPER_STUDY_READINGS,
    PAPER_STUDY_TILTS,
    SweepTable,
    paper_study_designs,
    run_paper_studies,
)

TITLE = "The paper's parameter studies, by a design sweep"


def _assumption(u: bool) -> str:
    """The key suffix of a result with the U-joint limits on (``u``) or off (``stroke``)."""
    return "u" if u else "stroke"


def _leg_length_rows(
    ctx: StudyContext, u: bool, deg: dict[str, np.ndarray], labels: list[tuple[str, Any]], readings: list[str]
) -> list[list[object]]:
    """Per reading and tilt axis: the largest tilt [deg] at L = 50 and 100 mm and its change [%].

    Publishes ``sweep_leg_50_100_tilt_{x,y}_pct_{theta0_fixed,R_fixed}_{u,stroke}``.
    """
    rows = []
    for k, key in enumerate(PAPER_STUDY_READINGS):
        ends = [i for i, (study, value) in enumerate(labels) if study == key and value in LEG_STUDY_M]
        for about, criterion in PAPER_STUDY_TILTS.items():
            t50, t100 = (float(deg[criterion][i]) for i in ends)
            change = percent_change(t50, t100)
            ctx.results[f"sweep_leg_50_100_tilt_{about}_pct_{key}_{_assumption(u)}"] = change
            paper = PAPER[f"leg_50_100_tilt_{about}_pct"]
            rows.append([readings[k], PAPER_STUDY_LIMITS[u], about, t50, t100, change, paper])
    return rows


def _initial_angle_rows(
    ctx: StudyContext, u: bool, table: SweepTable, deg: dict[str, np.ndarray], labels: list[tuple[str, Any]]
) -> list[list[object]]:
    """Per tilt axis: the largest tilt at each initial angle [deg] and its trend, beside the paper's.

    Publishes ``sweep_theta0_{deg}_tilt_{x,y}_rad`` with the U-joint limits.
    """
    rows = []
    thetas = [i for i, (study, _) in enumerate(labels) if study == "theta0"]
    for about, criterion in PAPER_STUDY_TILTS.items():
        values = tuple(round(float(deg[criterion][i]), 1) for i in thetas)
        rows.append(
            [
                PAPER_STUDY_LIMITS[u],
                about,
                ", ".join(f"{v:.1f}" for v in values),
                trend(values),
                PAPER[f"theta0_tilt_{about}_trend"],
            ]
        )
        if u:
            radians = table.column(criterion)
            for i, theta in zip(thetas, THETA0_STUDY_DEG, strict=True):
                ctx.results[f"sweep_theta0_{theta:.0f}deg_tilt_{about}_rad"] = float(radians[i])
    return rows


def sweep_section(ctx: StudyContext) -> Section:
    """The paper's leg-length (50 -> 100 mm) and initial-angle studies, reproduced by a sweep.

    Writes ``sweep_paper_studies_{u,stroke}.csv`` (one per assumption run) and publishes the
    change of the largest tilt [%] per reading and assumption and, with the U-joint limits, the
    largest tilt [rad] per initial angle in ``ctx.results``.
    """
    design = ctx.robot.design
    if design.mobility != "2R1T":
        return Section(TITLE, "<p>The paper's parameter studies are of the 2R1T layout.</p>")
    tables = run_paper_studies(design, ctx.quick)
    _, labels = paper_study_designs(design, ctx.quick)
    readings = list(leg_length_variants(design))
    leg_rows, angle_rows = [], []
    files: list[Path] = []
    for u, table in tables.items():
        failed = [r for r in table.rows if r["status"] != "ok"]
        if failed:
            first = failed[0]
            raise RuntimeError(f"the study sweep failed for design #{first['index']}: {first['error']}")
        path = ctx.out / f"sweep_paper_studies_{_assumption(u)}.csv"
        table.write_csv(path)
        files.append(path)
        deg = {c: np.degrees(table.column(c)) for c in PAPER_STUDY_CRITERIA}
        leg_rows += _leg_length_rows(ctx, u, deg, labels, readings)
        angle_rows += _initial_angle_rows(ctx, u, table, deg, labels)
    thetas_text = ", ".join(f"{t:g}" for t in THETA0_STUDY_DEG)
    seconds = sum(t.seconds for t in tables.values())
    n = sum(len(t) for t in tables.values())
    body = (
        f"<p>{n} designs scored by <code>puu_pin.studies.run_sweep</code> (serial, {seconds:.1f} s) on the "
        "largest tilt about x (|alpha| at beta = 0) and about y (|beta| at alpha = 0) over all heights, the "
        "definition of the claims table. The paper does not say what changes with the leg length: either "
        "theta0 stays and R = r + L cos theta0 follows, or R stays and theta0 follows; both are shown. "
        f"U-joint limits: +-{math.degrees(design.proximal_u_limit):g} deg (an assumption of this project)."
        + ("" if not ctx.quick else " Quick mode: the two leg-length ends and the U-joint limits only.")
        + "</p>"
        + ctx.table(
            "leg_length",
            [
                "reading",
                "limits",
                "tilt about",
                "max tilt, L = 50 mm [deg]",
                "max tilt, L = 100 mm [deg]",
                "change (sweep) [%]",
                "change (paper) [%]",
            ],
            leg_rows,
            number_format="{:.4g}",
        )
        + ctx.table(
            "initial_angle",
            ["limits", "tilt about", f"max tilt at theta0 = {thetas_text} deg", "trend (sweep)", "the paper"],
            angle_rows,
        )
        + ctx.plot(
            paper_studies_figure,
            "sweep_paper_studies",
            "Largest tilt against the leg length (both readings) and against the initial angle, "
            "from the sweep; solid: with the U-joint limits, dashed: stroke only.",
            tables,
            labels,
            readings,
        )
    )
    return Section(TITLE, body, files)


__all__ = ["sweep_section"]
