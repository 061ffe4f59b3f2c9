"""The names of the robot description: legs, joints, frames, loop closures and file names.

One copy of each: the xacro (``src/puu_pin/urdf/3puu.urdf.xacro``) spells the same names, the
Pinocchio mechanism, the MJCF export and the dynamics look joints and frames up by them.
"""

from __future__ import annotations

from dataclasses import dataclass

LEGS = (1, 2, 3)
"""Leg numbers, as they appear in joint, link and frame names."""

ACTUATED_JOINTS = tuple(f"actuator_{i}" for i in LEGS)
"""The prismatic slider joints, one per leg."""

LEG_JOINTS = tuple(
    (f"actuator_{i}", f"proximal_{i}a", f"proximal_{i}b", f"distal_{i}a", f"distal_{i}b") for i in LEGS
)
"""Per leg, its five joints in tree order: actuator, proximal a/b, distal a/b."""

PLATFORM_FRAME = "platform"
"""Frame of the platform centre O', axes of the platform."""

TOOL_FRAME = "drill_tip"
"""Frame of the drill tip, its z axis along the drill, away from the platform."""

CLOSURE_FRAMES = (("platform_anchor_2", "leg_2_tip"), ("platform_anchor_3", "leg_3_tip"))
"""Frame pairs welded (6D) by the loop closures: (frame on the platform, frame ending a leg)."""


@dataclass(frozen=True)
class Closure:
    """One loop closure: two frames that coincide (position and orientation) when closed."""

    frame1: str
    frame2: str
    type: str = "6d"


CLOSURES = tuple(Closure(a, b) for a, b in CLOSURE_FRAMES)
"""The loop closures of the tree, one per frame pair of :data:`CLOSURE_FRAMES`."""

XACRO_NAME = "3puu.urdf.xacro"
URDF_NAME = "3puu.urdf"
CLOSURES_NAME = "3puu.yaml"
MJCF_NAME = "3puu.xml"
"""File names of the parametric xacro, the rendered tree URDF, its closure file and the MJCF."""
