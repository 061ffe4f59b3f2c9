"""Sizes of the collision scene's shapes for a design, from the same formulas as the xacro."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puu_pin.design import Design
from puu_pin.kinematics import LEG_ANGLES, yaw_matrix


@dataclass(frozen=True)
class Dimensions:
    """Sizes of the scene shapes of a design [m] (see the table of :mod:`puu_pin.collision.parts`).

    Attributes:
        rail_half_length: Half length of the rail capsule axis.
        rail_radius: Rail capsule radius.
        beam_half_extents: Half sizes of a base beam box.
        beam_centres: (3, 3) centres of the beams in the world frame.
        beam_rotations: (3, 3, 3) rotations of the beams (about z).
        slider_half_extents: Half sizes of a slider box.
        leg_radius: Leg capsule radius.
        shaft_cut: Length cut from the distal end of a leg for the leg vs platform pairs.
        platform_radius: Platform cylinder radius.
        platform_half_thickness: Half thickness of the platform cylinder.
        body_length: Drill body capsule axis length, from O' along the drill.
        body_radius: Drill body capsule radius.
        bit_radius: Drill bit capsule radius.
        drill_offset: Distance from O' to the drill tip along the drill.
        base_radius: R, radius of the rail circle.
    """

    rail_half_length: float
    rail_radius: float
    beam_half_extents: np.ndarray
    beam_centres: np.ndarray
    beam_rotations: np.ndarray
    slider_half_extents: np.ndarray
    leg_radius: float
    shaft_cut: float
    platform_radius: float
    platform_half_thickness: float
    body_length: float
    body_radius: float
    bit_radius: float
    drill_offset: float
    base_radius: float


def dimensions(design: Design) -> Dimensions:
    """The scene shape sizes of a design, from the same formulas as the xacro."""
    w = design.slider_width
    rail_length = 2 * design.stroke + 2 * design.slider_height
    beam_height = w / 2
    beam_z = -(rail_length / 2 + beam_height / 2)
    R = design.R
    centres, rotations = [], []
    for phi in LEG_ANGLES:
        # Each beam joins two neighbouring rails: its centre is at pi/3 past the leg, halfway out.
        centres.append([R / 2 * math.cos(phi + math.pi / 3), R / 2 * math.sin(phi + math.pi / 3), beam_z])
        rotations.append(yaw_matrix(phi + 5 * math.pi / 6).tolist())
    return Dimensions(
        rail_half_length=rail_length / 2,
        rail_radius=(w / 2) / math.sqrt(2.0),
        beam_half_extents=np.array([R * math.sqrt(3) + w, w, beam_height]) / 2,
        beam_centres=np.array(centres),
        beam_rotations=np.array(rotations),
        slider_half_extents=np.array([w, w, design.slider_height]) / 2,
        leg_radius=design.leg_radius,
        shaft_cut=2 * design.joint_radius,
        platform_radius=design.r,
        platform_half_thickness=design.platform_thickness / 2,
        body_length=design.drill_body_length,
        body_radius=design.drill_body_radius,
        bit_radius=design.bit_radius,
        drill_offset=design.drill_offset,
        base_radius=R,
    )


__all__ = ["Dimensions", "dimensions"]
