"""The study's section on the paper's equations: eqs 1-10 and 11-13 against the exact model."""

from __future__ import annotations

from puu_pin.paper import check_trajectories, compare, make_grid, run_checks, summarize, write_checks_csv
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section

TITLE = "The paper's equations"


def _kinematics_table(ctx: StudyContext, results: list) -> str:
    """Eqs 1-10, as printed and as read, minus the exact model: one row per check and quantity."""
    rows = [
        [s.check, s.equations, s.variant, s.quantity, s.unit, s.n, s.nan, float(s.max_abs), float(s.rms)]
        for s in summarize(results)
    ]
    return ctx.table(
        "errors",
        ["check", "eqs", "variant", "quantity", "unit", "n", "NaN", "max |err|", "rms"],
        rows,
        number_format="{:.4g}",
    )


def _dynamics_table(ctx: StudyContext) -> str:
    """Eqs 11-13 against the exact inverse dynamics on the paper's check trajectories.

    Publishes ``paper_eqs_11_13_max_relative_error``.
    """
    design = ctx.robot.design
    comparisons = {
        name: compare(ctx.robot.mechanism, traj).summary()
        for name, traj in check_trajectories(design).items()
    }
    ctx.results["paper_eqs_11_13_max_relative_error"] = max(c["relative_error"] for c in comparisons.values())
    return ctx.table(
        "dynamics",
        [
            "trajectory",
            "samples",
            "max |f exact| [N]",
            "max |paper| [N]",
            "max |err| [N]",
            "rms err [N]",
            "relative error",
        ],
        [
            [
                name,
                c["samples"],
                c["max_abs_force_exact_N"],
                c["max_abs_tau_paper"],
                c["max_abs_error_N"],
                c["rms_error_N"],
                c["relative_error"],
            ]
            for name, c in comparisons.items()
        ],
        number_format="{:.4g}",
    )


def paper_section(ctx: StudyContext) -> Section:
    """The paper's equations, as printed and as read, against the exact model (2R1T only).

    Writes ``paper_check.csv`` (every pose of the grid and check).
    """
    design = ctx.robot.design
    if design.mobility != "2R1T":
        return Section(TITLE, "<p>The paper's equations model the 2R1T layout only.</p>")
    grid = make_grid(design)
    results = run_checks(design, grid)
    path = write_checks_csv(results, ctx.out / "paper_check.csv")
    body = (
        f"<p>Fernandes &amp; Selvakumar (2018) eqs 1-10 on a grid of {len(grid)} poses, as printed and as "
        "read (docs/paper.md), minus the exact closed-loop model; nothing is fitted.</p>"
        + _kinematics_table(ctx, results)
        + (
            "<h3>Eqs 11-13 (dynamics) against the exact inverse dynamics</h3>"
            "<p>The printed leg-torque model, read as actuator forces [N] (docs/paper.md), on the drilling "
            "feed and on a tilting motion, without tool load (the paper has none).</p>"
        )
        + _dynamics_table(ctx)
    )
    return Section(TITLE, body, [path])


__all__ = ["paper_section"]
