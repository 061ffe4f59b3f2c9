"""The description layer.

The names of legs, joints, frames and closures, the design rendered to a tree URDF, its closure
file, the Pinocchio mechanism and the MJCF export (with force or position slider actuators).
Imports only :mod:`puu_pin.design` and :mod:`puu_pin.exceptions`.
"""

from puu_pin.description.actuators import ACTUATOR_KINDS, POSITION_KP, POSITION_KV, Slider, add_actuators
from puu_pin.description.closures import closures_document, read_closures, write_description
from puu_pin.description.mechanism import (
    GRAVITY,
    Mechanism,
    build_mechanism,
    closure_constraints,
    closure_residual,
    constraint_jacobian,
)
from puu_pin.description.mjcf import link_masses, urdf_to_mjcf, write_mjcf
from puu_pin.description.names import (
    ACTUATED_JOINTS,
    CLOSURE_FRAMES,
    CLOSURES,
    CLOSURES_NAME,
    LEG_JOINTS,
    LEGS,
    MJCF_NAME,
    PLATFORM_FRAME,
    TOOL_FRAME,
    URDF_NAME,
    XACRO_NAME,
    Closure,
)
from puu_pin.description.urdf import render_urdf, xacro_arguments, xacro_path

__all__ = [
    "ACTUATED_JOINTS",
    "ACTUATOR_KINDS",
    "CLOSURES",
    "CLOSURES_NAME",
    "CLOSURE_FRAMES",
    "GRAVITY",
    "LEGS",
    "LEG_JOINTS",
    "MJCF_NAME",
    "PLATFORM_FRAME",
    "POSITION_KP",
    "POSITION_KV",
    "TOOL_FRAME",
    "URDF_NAME",
    "XACRO_NAME",
    "Closure",
    "Mechanism",
    "Slider",
    "add_actuators",
    "build_mechanism",
    "closure_constraints",
    "closure_residual",
    "closures_document",
    "constraint_jacobian",
    "link_masses",
    "read_closures",
    "render_urdf",
    "urdf_to_mjcf",
    "write_description",
    "write_mjcf",
    "xacro_arguments",
    "xacro_path",
]
