"""The kinematics layer.

The legs, poses, keyword coordinates, the 2R1T leg-plane constraint, closed-form IK, FK, closed
configurations, velocity maps, singularities and the drill-tip kinematics; their as-built forms
(the closure equations of a design with deviations, ``as_built_*`` beside each closed form); and
the kinematic model that chooses between them once per robot (:func:`kinematic_model`). Imports
only the description layer and below.
"""

from puu_pin.kinematics.as_built_forward import (
    as_built_configuration,
    as_built_fk,
    as_built_states,
    close_as_built,
)
from puu_pin.kinematics.as_built_inverse import as_built_ik, as_built_solve, as_built_tool_ik
from puu_pin.kinematics.as_built_jacobians import as_built_velocity_maps
from puu_pin.kinematics.as_built_legs import (
    AsBuiltLegs,
    as_built_platform,
    as_built_readings,
    as_built_tip,
    check_home_closes,
    closure_equations,
)
from puu_pin.kinematics.as_built_singularities import as_built_singularity, as_built_wrench_matrices
from puu_pin.kinematics.coordinates import coordinate_arrays
from puu_pin.kinematics.feasibility import feasible
from puu_pin.kinematics.forward import (
    check_actuators,
    compiled_pose,
    compiled_pose_kernel,
    fk,
    home_coordinates,
    solve_fk,
)
from puu_pin.kinematics.inverse import IKResult, ik, parasitic_motion, solve
from puu_pin.kinematics.jacobians import Jacobians, full_pose, velocity_maps
from puu_pin.kinematics.legs import (
    BRANCH,
    COS,
    LEG_ANGLES,
    LEG_COS,
    LEG_DIRECTIONS,
    LEG_SIN,
    OK,
    REACH,
    REASONS,
    SIN,
    STROKE,
    U_JOINT,
    rail_point,
    yaw_matrix,
)
from puu_pin.kinematics.manifold import (
    CLOSURE_TOLERANCE,
    IDENTITY_PRECISION,
    acceleration,
    configuration,
    configuration_from_pose,
    manifold_states,
    velocity,
)
from puu_pin.kinematics.model import (
    REACH_TOLERANCE,
    ClosedFormKinematics,
    ClosureKinematics,
    KinematicModel,
    closed_form_joints,
    coordinates_array,
    kinematic_model,
    model_of,
)
from puu_pin.kinematics.nominal_only import require_nominal
from puu_pin.kinematics.pose import POSE_FIELDS, Pose, angles_xyz, rotation_xyz
from puu_pin.kinematics.singularities import (
    THRESHOLD,
    UNREACHABLE,
    Singularity,
    classify,
    singularity,
    singularity_map,
    wrench_matrices,
)
from puu_pin.kinematics.tilt_ranges import Interval, angle_range, max_tilt, unlimited
from puu_pin.kinematics.tool import (
    axis_angles,
    drill_axis,
    tilted_tool_height,
    tool_ik,
    tool_pose,
    tool_pose_from_actuators,
)

__all__ = [
    "BRANCH",
    "CLOSURE_TOLERANCE",
    "COS",
    "IDENTITY_PRECISION",
    "LEG_ANGLES",
    "LEG_COS",
    "LEG_DIRECTIONS",
    "LEG_SIN",
    "OK",
    "POSE_FIELDS",
    "REACH",
    "REACH_TOLERANCE",
    "REASONS",
    "SIN",
    "STROKE",
    "THRESHOLD",
    "UNREACHABLE",
    "U_JOINT",
    "AsBuiltLegs",
    "ClosedFormKinematics",
    "ClosureKinematics",
    "IKResult",
    "Interval",
    "Jacobians",
    "KinematicModel",
    "Pose",
    "Singularity",
    "acceleration",
    "angle_range",
    "angles_xyz",
    "as_built_configuration",
    "as_built_fk",
    "as_built_ik",
    "as_built_platform",
    "as_built_readings",
    "as_built_singularity",
    "as_built_solve",
    "as_built_states",
    "as_built_tip",
    "as_built_tool_ik",
    "as_built_velocity_maps",
    "as_built_wrench_matrices",
    "axis_angles",
    "check_actuators",
    "check_home_closes",
    "classify",
    "close_as_built",
    "closed_form_joints",
    "closure_equations",
    "compiled_pose",
    "compiled_pose_kernel",
    "configuration",
    "configuration_from_pose",
    "coordinate_arrays",
    "coordinates_array",
    "drill_axis",
    "feasible",
    "fk",
    "full_pose",
    "home_coordinates",
    "ik",
    "kinematic_model",
    "manifold_states",
    "max_tilt",
    "model_of",
    "parasitic_motion",
    "rail_point",
    "require_nominal",
    "rotation_xyz",
    "singularity",
    "singularity_map",
    "solve",
    "solve_fk",
    "tilted_tool_height",
    "tool_ik",
    "tool_pose",
    "tool_pose_from_actuators",
    "unlimited",
    "velocity",
    "velocity_maps",
    "wrench_matrices",
    "yaw_matrix",
]
