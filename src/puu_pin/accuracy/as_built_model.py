"""The as-built Pinocchio model: the nominal tree with its joint and frame placements moved.

Rendered in Python from :func:`~puu_pin.description.build_mechanism` (not through xacro
arguments): each actuator joint is moved by its base offset and turned by its rail tilt about the
proximal centre, each ``distal_ia`` joint is moved along the leg by the length error, and the
platform frames are moved so that each distal U-joint centre sits at its offset in the platform
frame. The two closures are rebuilt from the moved frames. Kinematics only: the inertias stay
where the nominal URDF put them (the offsets are tenths of a millimetre), and the geometry models
are the nominal ones.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from puu_pin.accuracy.as_built import check_home_closes
from puu_pin.accuracy.deviations import Deviations
from puu_pin.description import LEGS, PLATFORM_FRAME, Mechanism, build_mechanism, closure_constraints
from puu_pin.design import Design

_PLATFORM_FIRST_FRAME = "platform_mount"
"""The first frame of the platform in leg 1's last body; it and every later frame of that body
belong to the platform."""


def as_built_mechanism(design: Design, deviations: Deviations) -> Mechanism:
    """The Pinocchio :class:`Mechanism` of the design built with these deviations.

    Its ``design`` is the nominal design (the closed-form kinematics of :mod:`puu_pin.kinematics`
    do not know the deviations); solve its closures with Pinocchio, or use
    :func:`puu_pin.accuracy.as_built_platform`. The actuator joints read the true displacement
    (d_true = reading - zero).

    Raises:
        AccuracyError: Deviations too large to close the home pose.
    """
    check_home_closes(design, deviations)
    nominal = build_mechanism(design)
    model = pin.Model(nominal.model)
    rails = deviations.rail_rotations()
    for k, leg in enumerate(LEGS):
        jid = model.getJointId(f"actuator_{leg}")
        old = model.jointPlacements[jid]
        model.jointPlacements[jid] = pin.SE3(rails[k] @ old.rotation, old.translation + deviations.base[k])
        jid = model.getJointId(f"distal_{leg}a")
        old = model.jointPlacements[jid]
        along = old.translation / np.linalg.norm(old.translation)
        model.jointPlacements[jid] = pin.SE3(old.rotation, old.translation + deviations.length[k] * along)
    _move_platform(model, deviations)
    return Mechanism(
        design,
        nominal.urdf,
        model,
        nominal.visual_model,
        nominal.collision_model,
        closure_constraints(model),
    )


def _move_platform(model: pin.Model, deviations: Deviations) -> None:
    platform = model.frames[model.getFrameId(PLATFORM_FRAME)]
    parent, joint_m_platform = platform.parentJoint, pin.SE3(platform.placement)
    # leg 1's distal centre is the parent joint: the platform moves by -offset_1 in its own frame
    new_m_platform = joint_m_platform * pin.SE3(np.eye(3), -deviations.platform[0])
    first = model.getFrameId(_PLATFORM_FIRST_FRAME)
    anchors = {model.getFrameId(f"platform_anchor_{leg}"): k for k, leg in enumerate(LEGS) if k > 0}
    anchors |= {model.getFrameId(f"platform_anchor_{leg}_mount"): k for k, leg in enumerate(LEGS) if k > 0}
    for fid in range(first, len(model.frames)):
        frame = model.frames[fid]
        if frame.parentJoint != parent:
            continue
        platform_m_frame = joint_m_platform.inverse() * frame.placement
        if fid in anchors:
            platform_m_frame = pin.SE3(np.eye(3), deviations.platform[anchors[fid]]) * platform_m_frame
        frame.placement = new_m_platform * platform_m_frame
        model.frames[fid] = frame


