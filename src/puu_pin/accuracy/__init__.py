"""The accuracy layer: tip compliance, as-built geometry, error budget, calibration.

Sits between the robot (whose ``tip_compliance`` and ``tip_deflection`` delegate here) and the
collision and dynamics layers: imports dynamics (the drilling-load defaults) and below; a ``robot``
argument is used only for its design.
"""

from puu_pin.accuracy.as_built import (
    AsBuiltLegs,
    as_built_geometry,
    as_built_platform,
    as_built_readings,
    as_built_tip,
    check_home_closes,
)
from puu_pin.accuracy.as_built_model import as_built_mechanism
from puu_pin.accuracy.budget import (
    ACTUATOR_ERROR,
    SOURCES,
    TILT_TOLERANCE,
    TOLERANCE,
    ErrorBudget,
    error_budget,
)
from puu_pin.accuracy.calibration import CalibrationResult, identify
from puu_pin.accuracy.calibration_poses import plan_calibration_poses
from puu_pin.accuracy.compliance import (
    LEG_MODELS,
    compliance_from_geometry,
    passive_screws,
    tip_compliance,
    tip_deflection,
)
from puu_pin.accuracy.deviations import KINDS, MAX_OFFSET, MAX_TILT, PARAMETER_NAMES, Deviations
from puu_pin.accuracy.elements import (
    ACTUATOR_STIFFNESS,
    POISSON_RATIO,
    YOUNGS_MODULUS,
    LegSection,
    actuator_stiffnesses,
)
from puu_pin.accuracy.geometry import LegGeometry, nominal_geometry
from puu_pin.accuracy.identifiability import Identifiability, analyse
from puu_pin.accuracy.maps import THRUST, TipErrorMap, thrust_wrench, tilt_grid, tip_error_map
from puu_pin.accuracy.sensitivity import reading_jacobian, tip_jacobian, tip_jacobian_fd

__all__ = [
    "ACTUATOR_ERROR",
    "ACTUATOR_STIFFNESS",
    "KINDS",
    "LEG_MODELS",
    "MAX_OFFSET",
    "MAX_TILT",
    "PARAMETER_NAMES",
    "POISSON_RATIO",
    "SOURCES",
    "THRUST",
    "TILT_TOLERANCE",
    "TOLERANCE",
    "YOUNGS_MODULUS",
    "AsBuiltLegs",
    "CalibrationResult",
    "Deviations",
    "ErrorBudget",
    "Identifiability",
    "LegGeometry",
    "LegSection",
    "TipErrorMap",
    "actuator_stiffnesses",
    "analyse",
    "as_built_geometry",
    "as_built_mechanism",
    "as_built_platform",
    "as_built_readings",
    "as_built_tip",
    "check_home_closes",
    "compliance_from_geometry",
    "error_budget",
    "identify",
    "nominal_geometry",
    "passive_screws",
    "plan_calibration_poses",
    "reading_jacobian",
    "thrust_wrench",
    "tilt_grid",
    "tip_compliance",
    "tip_deflection",
    "tip_error_map",
    "tip_jacobian",
    "tip_jacobian_fd",
]
