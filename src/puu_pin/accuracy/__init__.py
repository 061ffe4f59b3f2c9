"""The accuracy layer: tip compliance, as-built kinematics and dynamics, the error budget.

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
from puu_pin.accuracy.as_built_collisions import as_built_scene
from puu_pin.accuracy.as_built_collisions import collisions as as_built_collisions
from puu_pin.accuracy.as_built_collisions import distances as as_built_distances
from puu_pin.accuracy.as_built_collisions import placements as as_built_placements
from puu_pin.accuracy.as_built_collisions import placements_at as as_built_placements_at
from puu_pin.accuracy.as_built_dynamics import inverse_dynamics as as_built_inverse_dynamics
from puu_pin.accuracy.as_built_dynamics import inverse_dynamics_pose as as_built_inverse_dynamics_pose
from puu_pin.accuracy.as_built_feed import feed_dynamics as as_built_feed_dynamics
from puu_pin.accuracy.as_built_jacobians import velocity_maps as as_built_velocity_maps
from puu_pin.accuracy.as_built_kinematics import close as close_as_built
from puu_pin.accuracy.as_built_kinematics import configuration as as_built_configuration
from puu_pin.accuracy.as_built_kinematics import fk as as_built_fk
from puu_pin.accuracy.as_built_kinematics import ik as as_built_ik
from puu_pin.accuracy.as_built_kinematics import solve as as_built_solve
from puu_pin.accuracy.as_built_kinematics import states as as_built_states
from puu_pin.accuracy.as_built_kinematics import tool_ik as as_built_tool_ik
from puu_pin.accuracy.as_built_singularities import singularity as as_built_singularity
from puu_pin.accuracy.as_built_singularities import wrench_matrices as as_built_wrench_matrices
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
from puu_pin.accuracy.geometry import LegGeometry, nominal_geometry
from puu_pin.accuracy.maps import THRUST, TipErrorMap, thrust_wrench, tilt_grid, tip_error_map
from puu_pin.accuracy.sensitivity import reading_jacobian, tip_jacobian, tip_jacobian_fd

__all__ = [
    "ACTUATOR_ERROR",
    "ACTUATOR_STIFFNESS",
    "LEG_MODELS",
    "POISSON_RATIO",
    "SOURCES",
    "THRUST",
    "TILT_TOLERANCE",
    "TOLERANCE",
    "YOUNGS_MODULUS",
    "AsBuiltLegs",
    "ErrorBudget",
    "LegGeometry",
    "LegSection",
    "TipErrorMap",
    "actuator_stiffnesses",
    "as_built_collisions",
    "as_built_configuration",
    "as_built_distances",
    "as_built_feed_dynamics",
    "as_built_fk",
    "as_built_geometry",
    "as_built_ik",
    "as_built_inverse_dynamics",
    "as_built_inverse_dynamics_pose",
    "as_built_placements",
    "as_built_placements_at",
    "as_built_platform",
    "as_built_readings",
    "as_built_scene",
    "as_built_singularity",
    "as_built_solve",
    "as_built_states",
    "as_built_tip",
    "as_built_tool_ik",
    "as_built_velocity_maps",
    "as_built_wrench_matrices",
    "check_home_closes",
    "close_as_built",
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
