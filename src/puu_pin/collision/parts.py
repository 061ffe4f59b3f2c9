"""The parts of the collision scene: their names and shapes, and the pairs checked between them.

Sizes come from :func:`puu_pin.collision.sizes.dimensions`.

Shapes (frames of the parts as in the URDF, see ``urdf/3puu.urdf.xacro``):

============  ==========  ==================================================================
part          shape       size and why
============  ==========  ==================================================================
rail_k        capsule     vertical axis of the rail box, half length = rail box half length,
                          radius = half diagonal of its square section (encloses the box)
base_beam_k   box         the URDF beam box
slider_k      box         the URDF slider box, centre at (R cos phi_k, R sin phi_k, d_k)
leg_k         capsule     segment b_k -> a_k (U-joint centres), radius ``leg_radius``
leg_k_shaft   capsule     leg_k without its last ``2 * joint_radius`` at the distal U-joint:
                          used against the platform, which the distal joint touches by
                          construction (that clash is what the U-joint limit bounds)
platform      cylinder    the URDF platform disk (radius r, thickness ``platform_thickness``)
drill_body    cylinder    the URDF drill body: axis O' -> O' + (drill_offset - bit_length) k,
                          radius ``drill_body_radius``; against the beams its enclosing
                          capsule (same axis and radius), as no closed form exists for
                          cylinder vs box (conservative: may report a contact 1 radius early)
drill_bit     cylinder    the URDF bit, the rest of the axis down to the tip; its enclosing
                          capsule against the beams
bone          BVH, mesh   the bone mesh as a coal BVH (OBBRSS) for distances. A BVH is a
                          surface: a shape fully inside it is at positive distance. The
                          volume comes from the watertight mesh itself: an exact
                          point-in-mesh test of one point of a part (a convex hull would
                          count the notch between the condyles as bone, and a convex
                          decomposition is approximate) and a conservative signed distance
                          grid for the broad phase
                          (:class:`~puu_pin.collision.bone_grid.DistanceGrid`)
============  ==========  ==================================================================

With capsules for the legs and rails, every robot-robot pair is a segment against a convex
shape (capsule, box or cylinder), which :mod:`puu_pin.collision.robot_pairs` computes in closed
form for whole batches. Every scene shape encloses its URDF shape, so a collision-free verdict here
is also one for the URDF geometry.

Pairs checked (:data:`PAIRS`, 42 of them):

- bone vs drill_body, drill_bit, leg_1..3, platform, slider_1..3 (the issue's list);
- leg_i vs leg_j (3 pairs);
- leg_k_shaft vs platform (3);
- leg_k vs drill_body and vs drill_bit (6): the drill swings between the legs when tilted;
- drill_body and drill_bit vs rail_k and vs base_beam_k (12): the drill passes through the
  base triangle at low z;
- platform vs rail_k (3): a leg beyond vertical puts the platform rim over its rail;
- leg_i vs rail_j, i != j (6).

Pairs excluded because they always touch by construction (:data:`EXCLUDED`): leg_k vs
platform (the distal U-joint centre a_k lies on the platform rim), leg_k vs slider_k and vs
rail_k (the proximal U-joint sits in the slider on the rail axis), slider_k vs rail_k (it rides
on it), drill_body vs platform and drill_bit vs drill_body (one rigid body, overlapping).
Parts of one body (rails and beams of the base) are never paired. Not checked: leg_i vs
slider_j and platform vs slider_k (far apart in every assembly we sampled; not in the issue).
"""

from __future__ import annotations

LEG_NAMES = tuple(f"leg_{k}" for k in (1, 2, 3))
SHAFT_NAMES = tuple(f"leg_{k}_shaft" for k in (1, 2, 3))
RAIL_NAMES = tuple(f"rail_{k}" for k in (1, 2, 3))
BEAM_NAMES = tuple(f"base_beam_{k}" for k in (1, 2, 3))
SLIDER_NAMES = tuple(f"slider_{k}" for k in (1, 2, 3))
DRILL_NAMES = ("drill_body", "drill_bit")
ENVELOPES = {name: f"{name}_envelope" for name in DRILL_NAMES}
"""Enclosing capsules of the drill cylinders, used against the beam boxes."""


def _robot_pairs() -> list[tuple[str, str]]:
    pairs: list[tuple[str, str]] = []
    pairs += [(LEG_NAMES[i], LEG_NAMES[j]) for i in range(3) for j in range(i + 1, 3)]
    pairs += [(s, "platform") for s in SHAFT_NAMES]
    pairs += [(leg, drill) for drill in DRILL_NAMES for leg in LEG_NAMES]
    pairs += [(drill, rail) for drill in DRILL_NAMES for rail in RAIL_NAMES]
    pairs += [(drill, beam) for drill in DRILL_NAMES for beam in BEAM_NAMES]
    pairs += [("platform", rail) for rail in RAIL_NAMES]
    pairs += [(LEG_NAMES[i], RAIL_NAMES[j]) for i in range(3) for j in range(3) if i != j]
    return pairs


BONE_PARTS = ("drill_body", "drill_bit", *LEG_NAMES, "platform", *SLIDER_NAMES)
"""Robot parts checked against the bone, in the order of their pairs in :data:`PAIRS`."""

PAIRS: tuple[tuple[str, str], ...] = (*[(p, "bone") for p in BONE_PARTS], *_robot_pairs())
"""Every pair checked, bone pairs first (names as in the table of the module doc)."""

EXCLUDED: dict[tuple[str, str], str] = {
    **{(leg, "platform"): "the distal U-joint centre lies on the platform rim" for leg in LEG_NAMES},
    **{(LEG_NAMES[k], SLIDER_NAMES[k]): "the proximal U-joint sits in the slider" for k in range(3)},
    **{(LEG_NAMES[k], RAIL_NAMES[k]): "the proximal U-joint centre is on the rail axis" for k in range(3)},
    **{(SLIDER_NAMES[k], RAIL_NAMES[k]): "the slider rides on its rail" for k in range(3)},
    ("drill_body", "platform"): "one rigid body; the body starts at the platform centre",
    ("drill_bit", "drill_body"): "one rigid body; the bit starts in the chuck",
}
"""Pairs that always touch by construction, with the reason they are not checked."""


def pair_name(pair: tuple[str, str]) -> str:
    """Printable name ``"a-b"`` of a pair."""
    return f"{pair[0]}-{pair[1]}"


PAIR_NAMES = tuple(pair_name(p) for p in PAIRS)
"""Printable names of :data:`PAIRS`, in order."""


__all__ = ["BONE_PARTS", "EXCLUDED", "PAIRS", "PAIR_NAMES", "pair_name"]
