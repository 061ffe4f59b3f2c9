"""The paper's leg-length and initial-angle studies, reproduced by a design sweep, for the report.

Layer: report. :func:`sweep_section` runs :func:`puu_pin.studies.sweep.run_sweep` (serially: the
section must stay short and needs no worker processes) over the leg lengths and initial angles
of the paper, on the tilt criteria, and sets the paper's numbers (:data:`puu_pin.paper.claims.PAPER`)
beside the sweep's. The designs are those of :mod:`puu_pin.paper.claims` (its two readings of
the leg-length study, :func:`~puu_pin.paper.claims.leg_length_variants`), so the percentages are
the claims table's, computed through the sweep engine.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from puu_pin.design import Design
from puu_pin.paper import LEG_STUDY_M, PAPER, THETA0_STUDY_DEG, leg_length_variants, percent_change, trend
from puu_pin.report.html import Section
from puu_pin.studies import Options, SweepTable, run_sweep

CRITERIA = ("max_tilt_x_rad", "max_tilt_y_rad")
"""The criteria of the paper's studies: the largest tilt about x and about y, over all heights."""

LIMITS = {True: "stroke+U, any z", False: "stroke, any z"}
"""The assumptions (U-joint limits on or off), named as in the claims table."""

_VARIANT_KEYS = ("theta0_fixed", "R_fixed")


def leg_lengths(quick: bool) -> list[float]:
    """Leg lengths of the sweep [m]: 50 to 100 mm every 10 mm, or only the two ends when quick."""
    lo, hi = LEG_STUDY_M
    return [lo, hi] if quick else [float(v) for v in np.linspace(lo, hi, 6)]


def study_designs(base: Design, quick: bool) -> tuple[list[dict[str, Any]], list[tuple[str, Any]]]:
    """The designs of both studies and, per design, its (study, value) label.

    Leg-length designs give L and theta0 (theta0 derived when R is fixed); initial-angle designs
    give theta0.
    """
    designs: list[dict[str, Any]] = []
    labels: list[tuple[str, Any]] = []
    for k, build in enumerate(leg_length_variants(base).values()):
        for length in leg_lengths(quick):
            designs.append({"leg_length": length, "theta0": build(length).theta0})
            labels.append((_VARIANT_KEYS[k], length))
    for theta in THETA0_STUDY_DEG:
        designs.append({"theta0": math.radians(theta)})
        labels.append(("theta0", theta))
    return designs, labels


def run_studies(base: Design, quick: bool = False) -> dict[bool, SweepTable]:
    """One serial sweep of :func:`study_designs` per assumption (quick: with the U-joint limits only)."""
    designs, _ = study_designs(base, quick)
    return {
        u: run_sweep(designs, CRITERIA, Options(u_joints=u), base=base, scheduler="serial", progress=False)
        for u in ((True,) if quick else (True, False))
    }


def sweep_section(ctx) -> Section:
    """The paper's leg-length (50 -> 100 mm) and initial-angle studies, reproduced by a sweep.

    Publishes ``sweep_leg_50_100_tilt_{x,y}_pct_{theta0_fixed,R_fixed}_{u,stroke}`` (the change of
    the largest tilt, percent) and ``sweep_theta0_{deg}_tilt_{x,y}_rad`` (with the U-joint limits)
    in ``ctx.results``.
    """
    design: Design = ctx.robot.design
    title = "The paper's parameter studies, by a design sweep"
    if design.mobility != "2R1T":
        return Section(title, "<p>The paper's parameter studies are of the 2R1T layout.</p>")
    tables = run_studies(design, ctx.quick)
    _, labels = study_designs(design, ctx.quick)
    variants = list(leg_length_variants(design))
    leg_rows, angle_rows = [], []
    files = []
    for u, table in tables.items():
        failed = [r for r in table.rows if r["status"] != "ok"]
        if failed:
            first = failed[0]
            raise RuntimeError(f"the study sweep failed for design #{first['index']}: {first['error']}")
        path = ctx.out / f"sweep_paper_studies_{'u' if u else 'stroke'}.csv"
        table.write_csv(path)
        files.append(path)
        deg = {c: np.degrees(table.column(c)) for c in CRITERIA}
        for k, key in enumerate(_VARIANT_KEYS):
            ends = [i for i, (study, value) in enumerate(labels) if study == key and value in LEG_STUDY_M]
            for about, criterion in (("x", "max_tilt_x_rad"), ("y", "max_tilt_y_rad")):
                t50, t100 = (float(deg[criterion][i]) for i in ends)
                change = percent_change(t50, t100)
                ctx.results[f"sweep_leg_50_100_tilt_{about}_pct_{key}_{'u' if u else 'stroke'}"] = change
                leg_rows.append([variants[k], LIMITS[u], about, t50, t100, change,
                                 PAPER[f"leg_50_100_tilt_{about}_pct"]])
        thetas = [i for i, (study, _) in enumerate(labels) if study == "theta0"]
        for about, criterion in (("x", "max_tilt_x_rad"), ("y", "max_tilt_y_rad")):
            values = tuple(round(float(deg[criterion][i]), 1) for i in thetas)
            angle_rows.append([LIMITS[u], about, ", ".join(f"{v:.1f}" for v in values), trend(values),
                               PAPER[f"theta0_tilt_{about}_trend"]])
            if u:
                for i, theta in zip(thetas, THETA0_STUDY_DEG, strict=True):
                    key = f"sweep_theta0_{theta:.0f}deg_tilt_{about}_rad"
                    ctx.results[key] = float(table.column(criterion)[i])
    thetas_text = ", ".join(f"{t:g}" for t in THETA0_STUDY_DEG)
    seconds = sum(t.seconds for t in tables.values())
    n = sum(len(t) for t in tables.values())
    body = (
        f"<p>{n} designs scored by <code>puu_pin.studies.sweep.run_sweep</code> (serial, {seconds:.1f} s) "
        "on the "
        "largest tilt about x (|alpha| at beta = 0) and about y (|beta| at alpha = 0) over all heights, the "
        "definition of the claims table. The paper does not say what changes with the leg length: either "
        "theta0 stays and R = r + L cos theta0 follows, or R stays and theta0 follows; both are shown. "
        f"U-joint limits: +-{math.degrees(design.proximal_u_limit):g} deg (an assumption of this project)."
        + ("" if not ctx.quick else " Quick mode: the two leg-length ends and the U-joint limits only.")
        + "</p>"
        + ctx.table(
            "leg_length",
            ["reading", "limits", "tilt about", "max tilt, L = 50 mm [deg]", "max tilt, L = 100 mm [deg]",
             "change (sweep) [%]", "change (paper) [%]"],
            leg_rows,
            number_format="{:.4g}",
        )
        + ctx.table(
            "initial_angle",
            ["limits", "tilt about", f"max tilt at theta0 = {thetas_text} deg", "trend (sweep)", "the paper"],
            angle_rows,
        )
        + ctx.figure(_figure(tables, labels, variants), "sweep_paper_studies",
                     "Largest tilt against the leg length (both readings) and against the initial angle, "
                     "from the sweep; solid: with the U-joint limits, dashed: stroke only.")
    )
    return Section(title, body, files)


def _figure(tables: dict[bool, SweepTable], labels: list[tuple[str, Any]], variants: list[str]):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 5.5))
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2)
    for u, table in tables.items():
        style = "-" if u else "--"
        for about, criterion, colour in (("x", "max_tilt_x_rad", "C0"), ("y", "max_tilt_y_rad", "C1")):
            values = np.degrees(table.column(criterion))
            for k, key in enumerate(_VARIANT_KEYS):
                idx = [i for i, (study, _) in enumerate(labels) if study == key]
                axes[0].plot([1e3 * labels[i][1] for i in idx], values[idx], style, marker="os"[k],
                             color=colour, label=f"about {about}, {variants[k]}, {LIMITS[u]}")
            idx = [i for i, (study, _) in enumerate(labels) if study == "theta0"]
            axes[1].plot([labels[i][1] for i in idx], values[idx], style, marker="o", color=colour,
                         label=f"about {about}, {LIMITS[u]}")
    axes[0].set(xlabel="leg length L [mm]", ylabel="largest tilt [deg]", title="leg-length study")
    axes[1].set(xlabel="initial angle theta0 [deg]", ylabel="largest tilt [deg]", title="initial-angle study")
    for ax in axes:  # below the plots: eight curves would hide each other's ends
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.tight_layout()
    return fig


__all__ = ["CRITERIA", "leg_lengths", "run_studies", "study_designs", "sweep_section"]
