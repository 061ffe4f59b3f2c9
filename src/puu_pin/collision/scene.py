"""The collision scene: coal shapes of the robot parts and the bone, and the list of pairs checked.

Layer: model (uses design, description, model and bone; no kinematics, nothing higher).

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
                          grid (:class:`DistanceGrid`) for the broad phase
============  ==========  ==================================================================

With capsules for the legs and rails, every robot-robot pair is a segment against a convex
shape (capsule, box or cylinder), which :mod:`puu_pin.collision.queries` computes in closed form for whole
batches. Every scene shape encloses its URDF shape, so a collision-free verdict here is also one
for the URDF geometry.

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

import dataclasses
import math
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin

from puu_pin.collision.bone import Bone, BoneError
from puu_pin.description import Mechanism
from puu_pin.design import Design
from puu_pin.kinematics import LEG_ANGLES, rail_point, yaw_matrix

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


@dataclass(frozen=True)
class Dimensions:
    """Sizes of the scene shapes of a design [m] (see the module table).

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


GRID_PITCH = 0.001
"""Spacing of the bone's distance grid [m] (raised for large bones to keep :data:`GRID_NODES`)."""

GRID_NODES = 1_500_000
"""Largest number of nodes of a distance grid."""

GRID_MARGIN = 0.006
"""How far the distance grid extends beyond the bone's bounding box [m]."""


@dataclass
class DistanceGrid:
    """Conservative signed-distance bounds to the bone volume on a regular grid in the frame B.

    Surface samples are taken at most ``pitch / 2`` apart on every triangle and each marks its
    nearest node. ``sdf[n]`` is the exact distance from node n to the nearest marked node,
    negated for nodes inside the (watertight) mesh. Every surface point lies within
    ``pitch / 2 + pitch * sqrt(3) / 2`` of a marked node and every marked node within
    ``pitch * sqrt(3) / 2`` of the surface, so for a point x whose nearest node is n the signed
    distance SD(x) to the bone surface (negative inside) satisfies

        sdf[n] - slack <= SD(x) <= sdf[n] + slack,   slack = pitch / 2 + pitch * sqrt(3).

    The broad phase of :mod:`puu_pin.collision.queries` uses these bounds and leaves only the poses
    between them to coal.

    Attributes:
        origin: (3,) position of node (0, 0, 0) in B [m].
        pitch: Node spacing [m].
        sdf: (nx, ny, nz) float32 signed distances [m].
        slack: Bound slack [m] (float32 rounding included).
        box_lo: (3,) lower corner of the mesh's bounding box in B [m].
        box_hi: (3,) upper corner [m].
    """

    origin: np.ndarray
    pitch: float
    sdf: np.ndarray
    slack: float
    box_lo: np.ndarray
    box_hi: np.ndarray

    def bounds(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds (...,) of the signed distance to the bone of points (..., 3) in B.

        Outside the grid the lower bound is the distance to the bounding box and the upper +inf.
        """
        idx = np.rint((points - self.origin) / self.pitch).astype(np.int64)
        shape = np.array(self.sdf.shape)
        inside = np.all((idx >= 0) & (idx < shape), axis=-1)
        clipped = np.clip(idx, 0, shape - 1)
        value = self.sdf[clipped[..., 0], clipped[..., 1], clipped[..., 2]].astype(float)
        gap = np.maximum(np.maximum(self.box_lo - points, points - self.box_hi), 0.0)
        lower = np.where(inside, value - self.slack, np.sqrt(np.sum(gap * gap, axis=-1)))
        upper = np.where(inside, value + self.slack, np.inf)
        return lower, upper


def _surface_samples(vertices: np.ndarray, faces: np.ndarray, spacing: float) -> np.ndarray:
    """Points on every triangle, every point of the surface within ``spacing`` of one of them."""
    tri = vertices[faces]  # (F, 3, 3)
    edges = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
    # n divisions per edge make sub-triangles with edges <= spacing; any point of a triangle is
    # within its longest edge of each of its vertices.
    divisions = np.maximum(1, np.ceil(edges / spacing)).astype(int)
    out = [vertices]
    for n in np.unique(divisions):
        sel = tri[divisions == n]
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        keep = (i + j) <= n
        wa, wb = (i[keep] / n), (j[keep] / n)
        wc = 1.0 - wa - wb
        pts = (wa[None, :, None] * sel[:, None, 0] + wb[None, :, None] * sel[:, None, 1]
               + wc[None, :, None] * sel[:, None, 2])
        out.append(pts.reshape(-1, 3))
    return np.concatenate(out)


def distance_grid(mesh, pitch: float = GRID_PITCH, margin: float = GRID_MARGIN) -> DistanceGrid:
    """Build the :class:`DistanceGrid` of a watertight mesh (in its own frame)."""
    from scipy import ndimage

    lo, hi = mesh.bounds
    extent = hi - lo + 2 * margin
    pitch = max(pitch, float(np.prod(extent) / GRID_NODES) ** (1 / 3))
    origin = lo - margin
    shape = np.ceil(extent / pitch).astype(int) + 1
    axes = [origin[k] + pitch * np.arange(shape[k]) for k in range(3)]
    nodes = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = np.asarray(mesh.contains(nodes), dtype=bool).reshape(tuple(shape))
    samples = _surface_samples(np.asarray(mesh.vertices), np.asarray(mesh.faces), pitch / 2)
    idx = np.clip(np.rint((samples - origin) / pitch).astype(np.int64), 0, shape - 1)
    marked = np.zeros(tuple(shape), dtype=bool)
    marked[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    sdf = ndimage.distance_transform_edt(~marked, sampling=pitch)
    sdf[inside] *= -1.0
    # float32 rounding of distances below 1 m is < 1e-7 m; added to the slack.
    return DistanceGrid(origin=origin, pitch=pitch, sdf=sdf.astype(np.float32),
                        slack=pitch / 2 + pitch * math.sqrt(3.0) + 1e-7,
                        box_lo=np.array(lo, dtype=float), box_hi=np.array(hi, dtype=float))


@dataclass
class BoneGeometry:
    """coal geometry of a bone, in the bone frame B.

    Attributes:
        bone: The bone (mesh and placement).
        bvh: coal ``BVHModelOBBRSS`` of the surface (distances; a surface, not a volume).
        box_centre: (3,) centre of the mesh's bounding box in B [m].
        box_half: (3,) half sizes of that box [m].
        placement: ``pin.SE3`` of B in the world.
        grid: Distance bounds to the bone volume (the broad phase's).
    """

    bone: Bone
    bvh: coal.BVHModelOBBRSS
    box_centre: np.ndarray
    box_half: np.ndarray
    placement: pin.SE3
    grid: DistanceGrid


def _bvh(vertices: np.ndarray, faces: np.ndarray) -> coal.BVHModelOBBRSS:
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(faces), len(vertices))
    model.addVertices(np.asarray(vertices, dtype=float))
    model.addTriangles(np.asarray(faces, dtype=np.int64))
    model.endModel()
    return model


def bone_geometry(bone: Bone) -> BoneGeometry:
    """The BVH, bounding box and distance grid of a bone (frame B), built once."""
    if "geometry" not in bone.cache:
        bone.cache["geometry"] = _bone_geometry(bone)
    return bone.cache["geometry"]


def _bone_geometry(bone: Bone) -> BoneGeometry:
    mesh = bone.mesh
    lo, hi = mesh.bounds
    return BoneGeometry(
        bone=bone,
        bvh=_bvh(mesh.vertices, mesh.faces),
        box_centre=(lo + hi) / 2,
        box_half=(hi - lo) / 2,
        placement=pin.SE3(bone.rotation, bone.translation),
        grid=distance_grid(mesh),
    )


GJK_TOLERANCE = 1e-9
"""coal GJK/EPA tolerance of the scene's exact queries [m] (coal's default 1e-6 leaves errors of
up to 1e-6 m on cylinders and boxes against a mesh)."""


def distance_request(tolerance: float = GJK_TOLERANCE) -> coal.DistanceRequest:
    """A coal distance request with the given GJK and EPA tolerances."""
    request = coal.DistanceRequest()
    request.gjk_tolerance = tolerance
    request.epa_tolerance = tolerance
    return request


SLIDER_TABLE_STEP = 0.0005
"""Spacing of the slider-bone distance table in actuator displacement [m]."""


@dataclass
class SliderTable:
    """Signed slider-bone distances at actuator displacements ``d0 + step * j`` (coal, exact).

    A slider only translates along its rail, so its distance to the bone is a 1-Lipschitz
    function of its displacement d: between two table points the true value is within
    ``|d - d_j|`` of the table value at the nearest point d_j.

    Attributes:
        d0: First displacement [m].
        step: Spacing [m].
        distance: (3, M) signed distances [m] of slider_1..3 (negative inside or overlapping).
    """

    d0: float
    step: float
    distance: np.ndarray

    def bounds(self, leg: int, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds (N,) of slider ``leg``'s distance at displacements d (N,)."""
        pos = (d - self.d0) / self.step
        j = np.rint(pos).astype(np.int64)
        inside = (j >= 0) & (j < self.distance.shape[1])
        value = self.distance[leg, np.clip(j, 0, self.distance.shape[1] - 1)]
        slack = np.abs(pos - j) * self.step + 1e-12
        return np.where(inside, value - slack, -np.inf), np.where(inside, value + slack, np.inf)


def slider_pose(dims: Dimensions, leg: int, d: float) -> tuple[np.ndarray, np.ndarray]:
    """World rotation (3, 3) and centre (3,) of slider ``leg`` (0-based) at displacement d [m]."""
    return yaw_matrix(LEG_ANGLES[leg]), rail_point(dims.base_radius, leg, d)


def signed_bone_distance(geometry: BoneGeometry, shape: coal.ShapeBase, rot: np.ndarray, pos: np.ndarray,
                         probe: np.ndarray | None = None) -> float:
    """Signed distance of a shape placed in the world (rot, pos) to the bone, with coal.

    The BVH distance, made negative when the shape does not touch the surface but a point of it
    (``probe``, default its origin) lies inside the bone volume (a BVH is only a surface).
    """
    Rb, tb = geometry.bone.rotation, geometry.bone.translation
    request, result = distance_request(), coal.DistanceResult()
    result.clear()  # a reused DistanceResult keeps an old, smaller distance otherwise
    value = coal.distance(shape, coal.Transform3s(Rb.T @ rot, (pos - tb) @ Rb), geometry.bvh,
                          coal.Transform3s(), request, result)
    if value > 0.0:
        point = pos if probe is None else probe
        if geometry.bone.contains(np.asarray(point)[None, :])[0]:
            return -value
    return value


def slider_table(design: Design, dims: Dimensions, geometry: BoneGeometry, step: float = SLIDER_TABLE_STEP
                 ) -> SliderTable:
    """Tabulate the three slider-bone distances over the stroke (plus one step each side)."""
    d = np.arange(-design.stroke - step, design.stroke + 1.5 * step, step)
    box = coal.Box(*(2 * dims.slider_half_extents))
    table = np.empty((3, d.size))
    for leg in range(3):
        for j, dj in enumerate(d):
            rot, pos = slider_pose(dims, leg, float(dj))
            table[leg, j] = signed_bone_distance(geometry, box, rot, pos)
    return SliderTable(d0=float(d[0]), step=step, distance=table)


@dataclass
class Scene:
    """Everything the collision checks need for one design.

    Attributes:
        design: The design.
        dims: Shape sizes.
        bone: The bone geometry, or None for a scene without bone (bone pairs then skipped).
        pairs: The pairs checked, a subset of :data:`PAIRS` (all robot pairs, plus the bone
            pairs when there is a bone).
        clearance: Distances below this count as collisions [m] (a safety margin; 0 = contact).
        slider_table: Exact slider-bone distances on a grid of actuator displacements (see
            :class:`SliderTable`), or None without bone.
    """

    design: Design
    dims: Dimensions
    bone: BoneGeometry | None
    pairs: tuple[tuple[str, str], ...]
    clearance: float = 0.0
    slider_table: SliderTable | None = None
    _index: dict[tuple[str, str], int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self._index = {p: k for k, p in enumerate(self.pairs)}

    @property
    def pair_names(self) -> tuple[str, ...]:
        return tuple(pair_name(p) for p in self.pairs)

    def index(self, pair: tuple[str, str] | str) -> int:
        """Column of a pair (tuple or ``"a-b"`` name) in the arrays of :mod:`puu_pin.collision.queries`."""
        if isinstance(pair, str):
            names = self.pair_names
            if pair not in names:
                raise KeyError(f"no pair {pair!r} in the scene; pairs are: {', '.join(names)}")
            return names.index(pair)
        return self._index[pair]


def build_scene(design: Design, bone: Bone | None = None, clearance: float = 0.0) -> Scene:
    """The collision scene of a design with an optional bone.

    Args:
        design: The design.
        bone: The bone (see :func:`puu_pin.collision.bone.load_bone`), or None.
        clearance: Safety distance [m] below which a pair counts as colliding (>= 0).

    Raises:
        BoneError: When the bone intersects or lies inside the fixed base (rails or beams).
        ValueError: For a negative or non-finite clearance.
    """
    if not (math.isfinite(clearance) and clearance >= 0.0):
        raise ValueError(f"clearance must be a finite distance >= 0 m; got {clearance!r}")
    dims = dimensions(design)
    geometry = None if bone is None else bone_geometry(bone)
    pairs = PAIRS if geometry is not None else tuple(p for p in PAIRS if p[1] != "bone")
    scene = Scene(design=design, dims=dims, bone=geometry, pairs=pairs, clearance=clearance)
    if geometry is not None:
        _check_bone_clear_of_base(scene)
        scene.slider_table = slider_table(design, dims, geometry)
    return scene


def place_bone(scene: Scene, rotation: np.ndarray, translation: np.ndarray, tabulate: bool = True) -> Scene:
    """The scene with its bone moved to a new world placement, sharing the bone's geometry.

    The BVH and distance grid live in the bone frame B, so only the placement changes.

    Args:
        scene: A scene with a bone.
        rotation: (3, 3) new orientation of B in the world.
        translation: (3,) new position of B's origin [m].
        tabulate: Also tabulate the slider distances (skip it for scenes used on few poses).

    Raises:
        BoneError: When the new placement puts the bone through the base.
        ValueError: For a scene without bone.
    """
    if scene.bone is None:
        raise ValueError("place_bone needs a scene with a bone")
    old = scene.bone.bone
    bone = Bone(mesh=old.mesh, rotation=np.asarray(rotation, dtype=float),
                translation=np.asarray(translation, dtype=float), source=old.source)
    geometry = dataclasses.replace(scene.bone, bone=bone, placement=pin.SE3(bone.rotation, bone.translation))
    bone.cache["geometry"] = geometry
    moved = dataclasses.replace(scene, bone=geometry, slider_table=None)
    _check_bone_clear_of_base(moved)
    if tabulate:
        moved.slider_table = slider_table(scene.design, scene.dims, geometry)
    return moved


def base_shapes(dims: Dimensions) -> dict[str, tuple[coal.ShapeBase, pin.SE3]]:
    """Coal shapes of the fixed base (rails, beams) with their world placements."""
    out: dict[str, tuple[coal.ShapeBase, pin.SE3]] = {}
    for k in range(3):
        out[RAIL_NAMES[k]] = (
            coal.Capsule(dims.rail_radius, 2 * dims.rail_half_length),
            pin.SE3(np.eye(3), rail_point(dims.base_radius, k)),
        )
        out[BEAM_NAMES[k]] = (
            coal.Box(*(2 * dims.beam_half_extents)),
            pin.SE3(dims.beam_rotations[k], dims.beam_centres[k]),
        )
    return out


def _check_bone_clear_of_base(scene: Scene) -> None:
    geometry = scene.bone
    assert geometry is not None
    request = coal.DistanceRequest()
    result = coal.DistanceResult()
    bone_tf = coal.Transform3s(geometry.placement.rotation, geometry.placement.translation)
    for name, (shape, placement) in base_shapes(scene.dims).items():
        result.clear()  # a reused DistanceResult keeps an old, smaller distance otherwise
        distance = coal.distance(
            shape, coal.Transform3s(placement.rotation, placement.translation), geometry.bvh, bone_tf,
            request, result,
        )
        inside = geometry.bone.contains(placement.translation[None, :])[0]
        if distance <= 0.0 or inside:
            where = "lies inside the bone" if inside and distance > 0 else "intersects the bone"
            raise BoneError(
                "pose",
                _pose_text(geometry.bone),
                f"puts the bone through the base: {name} {where}; move the bone clear of the rails "
                "and beams (the beams' top is at z = "
                f"{scene.dims.beam_centres[0, 2] + scene.dims.beam_half_extents[2]:.4f} m)",
            )


def _pose_text(bone: Bone) -> str:
    return f"translation {np.round(bone.translation, 6).tolist()} m, source {bone.source}"


# ---------------------------------------------------------------------------------------------
# The same scene as a Pinocchio GeometryModel (the slow reference, and for Pinocchio tools)
# ---------------------------------------------------------------------------------------------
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
        add(SHAFT_NAMES[k], coal.Capsule(dims.leg_radius, length - cut), leg,
            pin.SE3(np.eye(3), np.array([0.0, 0.0, -cut / 2])))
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


__all__ = [
    "BONE_PARTS",
    "EXCLUDED",
    "PAIRS",
    "PAIR_NAMES",
    "BoneGeometry",
    "Dimensions",
    "Scene",
    "base_shapes",
    "bone_geometry",
    "build_scene",
    "dimensions",
    "distance_request",
    "geometry_model",
    "pair_name",
    "place_bone",
]
