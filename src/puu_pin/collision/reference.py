"""The collision scene as a Pinocchio ``GeometryModel``: the slow reference, and for Pinocchio tools.

``pin.computeDistances`` on it is the independent route the closed-form and broad-phase distances
of :mod:`puu_pin.collision.queries` are tested against.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from puu_pin.collision.parts import BEAM_NAMES, ENVELOPES, LEG_NAMES, RAIL_NAMES, SHAFT_NAMES, SLIDER_NAMES
from puu_pin.collision.scene import Scene
from puu_pin.description import Mechanism


def geometry_model(mechanism: Mechanism, scene: Scene) -> pin.GeometryModel:
    """A ``pin.GeometryModel`` holding the scene's shapes on the model's joints, with its pairs.

    Placements come from the URDF collision geometry of the mechanism (so Pinocchio's forward
    kinematics places them); shapes are the scene's (capsules where the table says so). Used as
    the reference of the closed-form distances and by ``pin.computeDistances``. The drill's
    enclosing capsules are the extra objects ``drill_body_envelope`` and ``drill_bit_envelope``,
    paired with the beams; pair k of the model is pair k of ``scene.pairs``.
    """
    dims = scene.dims
    source = {g.name: g for g in mechanism.collision_model.geometryObjects}
    gm = pin.GeometryModel()

    def add(name: str, shape: coal.ShapeBase, parent: pin.GeometryObject, offset: pin.SE3 | None = None):
        placement = parent.placement if offset is None else parent.placement * offset
        obj = pin.GeometryObject(name, parent.parentJoint, parent.parentFrame, placement, shape)
        gm.addGeometryObject(obj)

    for k in range(3):
        add(RAIL_NAMES[k], coal.Capsule(dims.rail_radius, 2 * dims.rail_half_length), source[RAIL_NAMES[k]])
        add(BEAM_NAMES[k], coal.Box(*(2 * dims.beam_half_extents)), source[BEAM_NAMES[k]])
        add(SLIDER_NAMES[k], coal.Box(*(2 * dims.slider_half_extents)), source[SLIDER_NAMES[k]])
        leg = source[LEG_NAMES[k]]
        length = 2 * float(leg.placement.translation[2])
        add(LEG_NAMES[k], coal.Capsule(dims.leg_radius, length), leg)
        cut = dims.shaft_cut
        add(
            SHAFT_NAMES[k],
            coal.Capsule(dims.leg_radius, length - cut),
            leg,
            pin.SE3(np.eye(3), np.array([0.0, 0.0, -cut / 2])),
        )
    add("platform", coal.Cylinder(dims.platform_radius, 2 * dims.platform_half_thickness), source["platform"])
    bit_length = dims.drill_offset - dims.body_length
    add("drill_body", coal.Cylinder(dims.body_radius, dims.body_length), source["drill_body"])
    add("drill_bit", coal.Cylinder(dims.bit_radius, bit_length), source["drill_bit"])
    add(ENVELOPES["drill_body"], coal.Capsule(dims.body_radius, dims.body_length), source["drill_body"])
    add(ENVELOPES["drill_bit"], coal.Capsule(dims.bit_radius, bit_length), source["drill_bit"])
    if scene.bone is not None:
        universe = pin.GeometryObject("bone", 0, 0, scene.bone.placement, scene.bone.bvh)
        gm.addGeometryObject(universe)
    for a, b in scene.pairs:
        if b in BEAM_NAMES:
            a = ENVELOPES.get(a, a)
        gm.addCollisionPair(pin.CollisionPair(gm.getGeometryId(a), gm.getGeometryId(b)))
    return gm


__all__ = ["geometry_model"]
