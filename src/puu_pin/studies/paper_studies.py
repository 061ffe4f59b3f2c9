"""The paper's leg-length and initial-angle studies as design sweeps: their designs and their runs.

The designs are those of :mod:`puu_pin.paper` (its two readings of the leg-length study,
:func:`~puu_pin.paper.leg_length_variants`, and its initial angles), scored serially by
:func:`~puu_pin.studies.run_sweep` on the two tilt criteria, with and without the U-joint
limits; so the percentages are the claims table's, computed through the sweep engine. The
report's section (:mod:`puu_pin.report.sections.paper_studies`) sets them beside the paper's.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from puu_pin.design import Design
from puu_pin.paper import LEG_STUDY_M, THETA0_STUDY_DEG, leg_length_variants
from puu_pin.studies.options import Options
from puu_pin.studies.sweep import run_sweep
from puu_pin.studies.table import SweepTable

PAPER_STUDY_TILTS = {"x": "max_tilt_x_rad", "y": "max_tilt_y_rad"}
"""The criterion of the largest tilt about each axis, over all heights, by axis."""

PAPER_STUDY_CRITERIA = tuple(PAPER_STUDY_TILTS.values())
"""The criteria of the paper's studies: the largest tilt about x and about y."""

PAPER_STUDY_LIMITS = {True: "stroke+U, any z", False: "stroke, any z"}
"""The assumptions (U-joint limits on or off), named as in the claims table."""

PAPER_STUDY_READINGS = ("theta0_fixed", "R_fixed")
"""Keys of the two readings of the leg-length study, in the order of
:func:`~puu_pin.paper.leg_length_variants`."""


def paper_leg_lengths(quick: bool) -> list[float]:
    """Leg lengths of the sweep [m]: 50 to 100 mm every 10 mm, or only the two ends when quick."""
    lo, hi = LEG_STUDY_M
    return [lo, hi] if quick else [float(v) for v in np.linspace(lo, hi, 6)]


def paper_study_designs(base: Design, quick: bool) -> tuple[list[dict[str, Any]], list[tuple[str, Any]]]:
    """The designs of both studies and, per design, its (study, value) label.

    Leg-length designs give L [m] and theta0 [rad] (theta0 derived when R is fixed) and are
    labelled (reading, L); initial-angle designs give theta0 and are labelled ("theta0", deg).
    """
    designs: list[dict[str, Any]] = []
    labels: list[tuple[str, Any]] = []
    for key, build in zip(PAPER_STUDY_READINGS, leg_length_variants(base).values(), strict=True):
        for length in paper_leg_lengths(quick):
            designs.append({"leg_length": length, "theta0": build(length).theta0})
            labels.append((key, length))
    for theta in THETA0_STUDY_DEG:
        designs.append({"theta0": math.radians(theta)})
        labels.append(("theta0", theta))
    return designs, labels


def run_paper_studies(base: Design, quick: bool = False) -> dict[bool, SweepTable]:
    """One serial sweep of :func:`paper_study_designs` per assumption, by U-joint limits on/off.

    Serial: the report's section must stay short and needs no worker processes. Quick: with
    the U-joint limits only.
    """
    designs, _ = paper_study_designs(base, quick)
    return {
        u: run_sweep(
            designs,
            PAPER_STUDY_CRITERIA,
            Options(u_joints=u),
            base=base,
            scheduler="serial",
            progress=False,
        )
        for u in ((True,) if quick else (True, False))
    }


__all__ = [
    "PAPER_STUDY_CRITERIA",
    "PAPER_STUDY_LIMITS",
    "PAPER_STUDY_READINGS",
    "PAPER_STUDY_TILTS",
    "paper_leg_lengths",
    "paper_study_designs",
    "run_paper_studies",
]
