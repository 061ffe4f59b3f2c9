"""The study's claims section: the paper's workspace claims beside the exact model, and its Fig. 5."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from puu_pin.design import Design
from puu_pin.output_files import open_output
from puu_pin.paper import actuator_curves, as_dicts, claims
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.kinematics import TILTS
from puu_pin.report.plots.paper import figure5

TITLE = "The paper's workspace claims"


def _write_claims_csv(records: list[dict[str, object]], path: Path) -> Path:
    """One row per claim, the union of every record's keys as columns (first-seen order)."""
    keys = list(dict.fromkeys(k for r in records for k in r))
    with open_output(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys)
        writer.writeheader()
        writer.writerows(records)
    return path


def _figure5(ctx: StudyContext, design: Design) -> str:
    """The paper's Fig. 5 with the exact model: actuator positions against each tilt, per theta0."""
    angles = np.linspace(-60.0, 60.0, 121)
    curves = {tilt: actuator_curves(design, tilt, angles) for tilt in TILTS}
    return ctx.plot(
        figure5,
        "paper_fig5",
        "The paper's Fig. 5 recomputed with the exact model: actuator positions against alpha (beta = 0) "
        "and beta (alpha = 0) at z0 for several initial angles, no limits; dashed: the stroke.",
        angles,
        curves,
        design.stroke,
    )


def claims_section(ctx: StudyContext) -> Section:
    """The paper's Section 7 and Conclusions claims beside the exact model (2R1T only).

    Writes ``paper_claims.csv``.
    """
    design = ctx.robot.design
    if design.mobility != "2R1T":
        return Section(TITLE, "<p>The paper's claims are about the 2R1T layout.</p>")
    rows = claims(design)
    path = _write_claims_csv(as_dicts(rows), ctx.out / "paper_claims.csv")
    columns = list(dict.fromkeys(k for r in rows for k in r.model))
    table = [
        [r.claim, r.unit, str(r.paper), *(str(r.model.get(c, "")) for c in columns), r.note] for r in rows
    ]
    body = (
        "<p>Each claim of the paper beside the exact model under stated assumptions (columns); nothing is "
        "adjusted to reproduce a claim. U-joint limits assumed: "
        f"+-{math.degrees(design.proximal_u_limit):g} deg proximal, "
        f"+-{math.degrees(design.distal_u_limit):g} deg distal.</p>"
        + ctx.table("claims", ["claim", "unit", "paper", *columns, "note"], table)
        + _figure5(ctx, design)
    )
    return Section(TITLE, body, [path])


__all__ = ["claims_section"]
