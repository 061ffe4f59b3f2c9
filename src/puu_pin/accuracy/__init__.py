"""The accuracy layer: drill-tip compliance under the drilling load.

Sits with collision and dynamics, below the robot (whose ``tip_compliance`` and ``tip_deflection``
delegate here): imports kinematics and below; a ``robot`` argument is used only for its design.
"""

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
from puu_pin.accuracy.geometry import LegGeometry, nominal_geometry

__all__ = [
    "ACTUATOR_STIFFNESS",
    "LEG_MODELS",
    "POISSON_RATIO",
    "YOUNGS_MODULUS",
    "LegGeometry",
    "LegSection",
    "actuator_stiffnesses",
    "compliance_from_geometry",
    "nominal_geometry",
    "passive_screws",
    "tip_compliance",
    "tip_deflection",
]
