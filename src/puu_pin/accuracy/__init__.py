"""The accuracy layer: tip compliance, the sensitivity to the deviations, the error budget, maps.

Sits between the robot (whose ``tip_compliance`` and ``tip_deflection`` delegate here) and the
collision and dynamics layers: imports dynamics (the drilling-load defaults) and below; a ``robot``
argument is used only for its design. The as-built kinematics (the closure of a design with
deviations) is the kinematics layer's (:class:`~puu_pin.kinematics.ClosureKinematics`).
"""

from puu_pin.accuracy.budget import (
    ACTUATOR_ERROR,
    SOURCES,
    TILT_TOLERANCE,
    TOLERANCE,
    ErrorBudget,
    error_budget,
)
from puu_pin.accuracy.compliance import (
    LEG_MODELS,
    compliance_from_geometry,
    passive_screws,
    tip_compliance,
    tip_deflection,
)
from puu_pin.accuracy.elements import (
    ACTUATOR_STIFFNESS,
    POISSON_RATIO,
    YOUNGS_MODULUS,
    LegSection,
    actuator_stiffnesses,
)
from puu_pin.accuracy.geometry import LegGeometry, as_built_geometry, nominal_geometry
from puu_pin.accuracy.maps import TipErrorMap, thrust_wrench, tilt_grid, tip_error_map
from puu_pin.accuracy.sensitivity import reading_jacobian, tip_jacobian, tip_jacobian_fd

__all__ = [
    "ACTUATOR_ERROR",
    "ACTUATOR_STIFFNESS",
    "LEG_MODELS",
    "POISSON_RATIO",
    "SOURCES",
    "TILT_TOLERANCE",
    "TOLERANCE",
    "YOUNGS_MODULUS",
    "ErrorBudget",
    "LegGeometry",
    "LegSection",
    "TipErrorMap",
    "actuator_stiffnesses",
    "as_built_geometry",
    "compliance_from_geometry",
    "error_budget",
    "nominal_geometry",
    "passive_screws",
    "reading_jacobian",
    "thrust_wrench",
    "tilt_grid",
    "tip_compliance",
    "tip_deflection",
    "tip_error_map",
    "tip_jacobian",
    "tip_jacobian_fd",
]
