"""The description layer.

The design rendered to a tree URDF, its loop closures, the Pinocchio mechanism and the MJCF export
(with force or position slider actuators).
Imports only :mod:`puu_pin.design` and :mod:`puu_pin.exceptions`.
"""

from puu_pin.description.actuators import ACTUATOR_KINDS, POSITION_KP, POSITION_KV, Slider, add_actuators
from puu_pin.description.mechanism import (
    GRAVITY,
    Mechanism,
    build_mechanism,
    closure_residual,
    constraint_jacobian,
)
from puu_pin.description.mjcf import link_masses, urdf_to_mjcf, write_mjcf
from puu_pin.description.urdf import (
    ACTUATED_JOINTS,
    CLOSURE_FRAMES,
    CLOSURES,
    LEG_JOINTS,
    LEGS,
    Closure,
    closures_document,
    read_closures,
    render_urdf,
    write_description,
    xacro_arguments,
    xacro_path,
)

__all__ = [
    "ACTUATED_JOINTS",
    "ACTUATOR_KINDS",
    "CLOSURES",
    "CLOSURE_FRAMES",
    "GRAVITY",
    "LEGS",
    "LEG_JOINTS",
    "POSITION_KP",
    "POSITION_KV",
    "Closure",
    "Mechanism",
    "Slider",
    "add_actuators",
    "build_mechanism",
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
