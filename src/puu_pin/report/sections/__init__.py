"""The sections of the study, one module each: a builder ``(StudyContext) -> Section``.

:mod:`puu_pin.report.study` runs them in report order (its ``SECTIONS``).
"""

from puu_pin.report.sections.accuracy import accuracy_section
from puu_pin.report.sections.assumptions import assumptions_section
from puu_pin.report.sections.claims import claims_section
from puu_pin.report.sections.design import design_section
from puu_pin.report.sections.drilling import DIRECTION_MAP_DEPTH, drilling_section
from puu_pin.report.sections.drilling_hole import drilling_hole_section
from puu_pin.report.sections.dynamics import ENVELOPE_COLUMNS, dynamics_section, envelope_rows, sample_rate_hz
from puu_pin.report.sections.equations import paper_section
from puu_pin.report.sections.kinematics import kinematics_section
from puu_pin.report.sections.paper_studies import sweep_section
from puu_pin.report.sections.scan import scan_section
from puu_pin.report.sections.scene import SCENE_SERVER, scene_section
from puu_pin.report.sections.workspace import workspace_section

__all__ = [
    "DIRECTION_MAP_DEPTH",
    "ENVELOPE_COLUMNS",
    "SCENE_SERVER",
    "accuracy_section",
    "assumptions_section",
    "claims_section",
    "design_section",
    "drilling_hole_section",
    "drilling_section",
    "dynamics_section",
    "envelope_rows",
    "kinematics_section",
    "paper_section",
    "sample_rate_hz",
    "scan_section",
    "scene_section",
    "sweep_section",
    "workspace_section",
]
