"""The paper layer.

Fernandes & Selvakumar's equations as printed and as read, checked against the exact model, their
workspace claims and their dynamics (eqs 11-13). Imports the robot facade and below; nothing but the
report and the CLI imports it.
"""

from puu_pin.paper.check import format_checks, make_grid, run_checks, summarize, write_checks_csv
from puu_pin.paper.claims import (
    ASSUMPTIONS,
    LEG_STUDY_M,
    PAPER,
    THETA0_STUDY_DEG,
    actuator_curves,
    angle_range,
    as_dicts,
    format_claims,
    leg_length_variants,
    max_tilt,
    percent_change,
    trend,
)
from puu_pin.paper.dynamics import check_trajectories, compare, format_comparisons, write_comparisons_csv

__all__ = [
    "ASSUMPTIONS",
    "LEG_STUDY_M",
    "PAPER",
    "THETA0_STUDY_DEG",
    "actuator_curves",
    "angle_range",
    "as_dicts",
    "check_trajectories",
    "compare",
    "format_checks",
    "format_claims",
    "format_comparisons",
    "leg_length_variants",
    "make_grid",
    "max_tilt",
    "percent_change",
    "run_checks",
    "summarize",
    "trend",
    "write_checks_csv",
    "write_comparisons_csv",
]
