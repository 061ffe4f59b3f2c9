"""The study's assumptions section: every value its numbers rest on, with where it comes from."""

from __future__ import annotations

import math

from puu_pin.analysis import MIN_INVERSE_CONDITION
from puu_pin.collision import DEFAULT_POSE
from puu_pin.description import GRAVITY
from puu_pin.dynamics import DEFAULT_POINT_ANGLE, DrillingLoad, Feed
from puu_pin.kinematics import THRESHOLD
from puu_pin.process import THRUST_DIAMETER_EXPONENT, TORQUE_DIAMETER_EXPONENT, table_of
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section


def assumptions_section(ctx: StudyContext) -> Section:
    """Every assumption the numbers of this report rest on, with where it comes from."""
    design = ctx.robot.design
    feed = Feed()
    load = DrillingLoad.default(design, feed.feed_rate)
    cut = load.conditions
    bone_row = ["bone", "procedural femur", "a parametric femur mesh (puu_pin.collision.bone), no CT data"]
    if ctx.scan is not None:  # puu-pin study --ct: the drilling plan and the scene use the scan's bone
        where = f"the surface of {ctx.scan.ct.source} at {ctx.scan.threshold_hu:g} HU"
        bone_row = ["bone", "CT scan", f"{where}, placed by the fiducial registration (CT scan section)"]
    rows = [
        [
            "drilling load",
            "process model",
            f"puu_pin.process.forces: thrust and torque fitted to {table_of(cut.bone)}.csv (MacAvelia et al. "
            "2012, J. Biomech. Eng. 134(12): human femoral shafts, 3.2 mm drill, 2 mm/s, 1000-1500 rpm), at "
            "the bone, feed, speed and diameter below; the former constant 30 N / 0.03 N m is "
            "DrillingLoad.constant()",
        ],
        ["drilling load: bone", cut.bone, "the robot's purpose: human femoral and long-bone drilling"],
        ["drilling load: feed rate [m/s]", cut.feed, "the default feed's (below)"],
        [
            "drilling load: spindle speed [rpm]",
            cut.speed_rpm,
            "puu_pin.process.DEFAULT_SPEED_RPM: the lowest speed of both shipped tables, where they "
            "measured the largest forces",
        ],
        ["drilling load: drill diameter [m]", cut.diameter, "the design's bit, 2 x bit_radius"],
        [
            "drilling thrust [N]",
            load.thrust,
            "the process model at these conditions (extrapolated from the table's 2 mm/s and 3.2 mm)",
        ],
        ["drilling torque [N m]", load.torque, "the process model, as the thrust"],
        [
            "thrust and torque diameter exponents",
            f"{THRUST_DIAMETER_EXPONENT:g}, {TORQUE_DIAMETER_EXPONENT:g}",
            "ASSUMPTION: Shaw & Oxford 1957 for twist drills in metals; no shipped table varies the diameter",
        ],
        [
            "drill point angle [deg]",
            math.degrees(DEFAULT_POINT_ANGLE),
            "standard twist drill; the load ramps in over the point's height",
        ],
        ["feed rate [m/s]", feed.feed_rate, "ASSUMPTION: within the 1-3 mm/s of the drilling studies"],
        [
            "proximal U-joint limit [deg]",
            math.degrees(design.proximal_u_limit),
            "ASSUMPTION: the paper gives none",
        ],
        [
            "distal U-joint limit [deg]",
            math.degrees(design.distal_u_limit),
            "ASSUMPTION: the paper gives none",
        ],
        ["slider stroke [m]", design.stroke, "the paper's +-50 mm"],
        ["link density [kg/m^3]", design.link_density, "ASSUMPTION: aluminium sliders, legs and platform"],
        ["steel density [kg/m^3]", design.steel_density, "ASSUMPTION: U-joint crosses, yokes and the bit"],
        ["drill mass [kg]", design.drill_mass, "ASSUMPTION: drill body (motor and chuck)"],
        ["gravity [m/s^2]", float(-GRAVITY[2]), "along -z of the world (the base), or of the placed base"],
        [
            "workspace singularity margin (min 1/kappa)",
            MIN_INVERSE_CONDITION,
            f"poses with kappa > {1.0 / MIN_INVERSE_CONDITION:g} are refused",
        ],
        ["singular threshold (normalised det / sigma)", THRESHOLD, "puu_pin.kinematics.singularities"],
        bone_row,
        [
            "bone pose (x, y, z [m], roll, pitch, yaw [rad])",
            ", ".join(f"{v:.4g}" for v in DEFAULT_POSE),
            "under the platform, its shaft across the base",
        ],
        ["the paper's equations", "printed and read", "each reading documented in docs/paper.md"],
    ]
    body = (
        "<p>What the numbers below rest on. Values marked ASSUMPTION are not from the paper; change them "
        "with <code>--set</code> or in the library to match your drill, bone and robot.</p>"
        + ctx.table("assumptions", ["assumption", "value", "source"], rows)
    )
    return Section("Assumptions", body)


__all__ = ["assumptions_section"]
