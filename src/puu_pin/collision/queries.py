"""Batched collision checks and signed distances of the scene pairs (see :mod:`puu_pin.collision.scene`).

Layer: above kinematics and scene; nothing here imports workspace, drilling or the CLI.

Fast path, in numpy over whole batches of poses:

- The moving geometry comes in closed form from the platform pose and the actuators: slider
  joint b_i = (R cos phi_i, R sin phi_i, d_i), platform joint a_i = p + r R u_i, drill axis
  -R e_z from O' (no Pinocchio forward kinematics).
- Capsule vs capsule (9 robot pairs): exact segment-segment distance (Ericson's clamped
  closed form) minus the radii.
- Capsule vs box or cylinder (24 robot pairs): the exact signed distance function (SDF) of a
  box or a cylinder is convex, so its minimum along the capsule's axis is found by golden-section
  search (:data:`GOLDEN_STEPS` steps: 1e-8 of the segment length), minus the capsule radius.
  For separated shapes this is the distance; for overlapping ones it is minus the deepest
  penetration of the axis plus the radius, which has the same sign as coal's EPA depth but
  may be smaller in magnitude.
- Bone pairs: a broad phase in numpy (bounding spheres, then the capsule axis against the bone's
  bounding box with the same golden search), then conservative bounds from the bone's distance
  grid (:class:`puu_pin.collision.scene.DistanceGrid`, built on the watertight volume), settle every pose
  whose verdict they prove; coal computes the rest against the mesh BVH. A BVH is a surface, so
  a part fully inside the bone is at positive distance from it: one point of the part is tested
  for being inside the (watertight) mesh, and such a part gets minus its distance to the
  surface. :func:`distances` skips the broad phase and asks coal for every valid pose.

The slow reference is :func:`puu_pin.collision.scene.geometry_model` with ``pin.computeDistances``.

Drilling: with a :class:`DrillLine`, a bit touching the bone counts as drilling, not as a
collision, when its axis lies on the planned line (both ends within ``tolerance``), its tip is
not deeper than the planned depth, and the part of the bit still outside the hole (from the bit
top to ``mouth`` before the entry) is clear of the bone.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import coal
import numpy as np

from puu_pin.collision.bone import load_bone
from puu_pin.collision.scene import (
    BEAM_NAMES,
    DRILL_NAMES,
    LEG_NAMES,
    PAIRS,
    RAIL_NAMES,
    SHAFT_NAMES,
    SLIDER_NAMES,
    Scene,
    build_scene,
    distance_request,
    pair_name,
)
from puu_pin.design import Design
from puu_pin.kinematics import (
    COS,
    LEG_ANGLES,
    SIN,
    fk,
    full_pose,
    rail_point,
    rotation_xyz,
    solve,
    yaw_matrix,
)

GOLDEN_STEPS = 40
"""Golden-section steps along a capsule axis: the interval shrinks to 0.618^40 = 4.5e-9."""

_G = (math.sqrt(5.0) - 1.0) / 2.0


# ---------------------------------------------------------------------------------------------
# Batched geometry of the moving parts
# ---------------------------------------------------------------------------------------------
@dataclass
class Placements:
    """World geometry of the moving parts at N poses (all arrays lead with N).

    Attributes:
        a: (N, 3, 3) platform joint centres a_i [m], row i = leg i.
        b: (N, 3, 3) slider joint centres b_i [m].
        p: (N, 3) platform centre O' [m].
        rot: (N, 3, 3) platform rotation (columns = platform axes in the world frame).
        d: (N, 3) actuator displacements [m].
    """

    a: np.ndarray
    b: np.ndarray
    p: np.ndarray
    rot: np.ndarray
    d: np.ndarray

    @property
    def drill_axis(self) -> np.ndarray:
        """(N, 3) unit drill direction, -R e_z (away from the platform)."""
        return -self.rot[:, :, 2]

    def segments(self, scene: Scene) -> dict[str, tuple[np.ndarray, np.ndarray, float]]:
        """Capsule axes (start (N, 3), end (N, 3)) and radius of every moving capsule part."""
        dims = scene.dims
        k = self.drill_axis
        out: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
        L = scene.design.leg_length
        for i in range(3):
            a, b = self.a[:, i], self.b[:, i]
            out[LEG_NAMES[i]] = (b, a, dims.leg_radius)
            out[SHAFT_NAMES[i]] = (b, a - (dims.shaft_cut / L) * (a - b), dims.leg_radius)
        body_end = self.p + dims.body_length * k
        out["drill_body"] = (self.p, body_end, dims.body_radius)
        out["drill_bit"] = (body_end, self.p + dims.drill_offset * k, dims.bit_radius)
        return out

    def tip(self, scene: Scene) -> np.ndarray:
        """(N, 3) drill tip positions [m]."""
        return self.p + scene.dims.drill_offset * self.drill_axis


def placements(design: Design, coords: np.ndarray, d: np.ndarray | None = None) -> Placements:
    """Closed-form placements at poses given by independent coordinates (N, 3).

    Args:
        design: The design.
        coords: (N, 3) independent coordinates (SI).
        d: (N, 3) actuator displacements of those poses, or None to compute them (IK, no limit
            check; unreachable poses give NaN rows).
    """
    c = np.atleast_2d(np.asarray(coords, dtype=float))
    pose = full_pose(design, c)
    rot = rotation_xyz(pose.alpha, pose.beta, pose.gamma)
    p = np.stack([pose.x, pose.y, pose.z], axis=-1)
    if d is None:
        names = design.coordinates
        d = solve(design, check_limits=False, **{n: c[:, j] for j, n in enumerate(names)}).d
    d = np.atleast_2d(np.asarray(d, dtype=float))
    u = np.concatenate([COS, SIN], axis=1)  # (3 legs, 2)
    ru = rot[:, None, :, 0] * u[None, :, 0:1] + rot[:, None, :, 1] * u[None, :, 1:2]  # R u_i, (N, 3, 3)
    a = p[:, None, :] + design.r * ru
    b = np.empty_like(a)
    b[..., 0] = design.R * COS[:, 0]
    b[..., 1] = design.R * SIN[:, 0]
    b[..., 2] = d
    return Placements(a=a, b=b, p=p, rot=rot, d=d)


# ---------------------------------------------------------------------------------------------
# Closed-form kernels
# ---------------------------------------------------------------------------------------------
def segment_segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Distance (N,) between segments p1-q1 and p2-q2 ((N, 3) each), Ericson's closed form."""
    d1 = q1 - p1
    d2 = q2 - p2
    r = p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        # Parallel segments (denom ~ 0): any s works; take 0 and let the clamping below fix t.
        s = np.where(denom > 1e-14 * a * e, np.clip((b * f - c * e) / denom, 0.0, 1.0), 0.0)
        t = (b * s + f) / e
        s = np.where(t < 0.0, np.clip(-c / a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    gap = r + d1 * s[:, None] - d2 * t[:, None]
    return np.sqrt(np.einsum("ij,ij->i", gap, gap))


def _box_sdf(x, y, z, half):
    qx = np.abs(x) - half[0]
    qy = np.abs(y) - half[1]
    qz = np.abs(z) - half[2]
    outside = np.sqrt(np.maximum(qx, 0.0) ** 2 + np.maximum(qy, 0.0) ** 2 + np.maximum(qz, 0.0) ** 2)
    return outside + np.minimum(np.maximum(np.maximum(qx, qy), qz), 0.0)


def _cylinder_sdf(x, y, z, shape):
    radius, half_height = shape
    qr = np.sqrt(x * x + y * y) - radius
    qz = np.abs(z) - half_height
    outside = np.sqrt(np.maximum(qr, 0.0) ** 2 + np.maximum(qz, 0.0) ** 2)
    return outside + np.minimum(np.maximum(qr, qz), 0.0)


def segment_convex_sdf(p0: np.ndarray, p1: np.ndarray, sdf, shape, steps: int = GOLDEN_STEPS) -> np.ndarray:
    """Minimum (N,) of a convex SDF along segments p0-p1 ((N, 3), in the shape's own frame).

    Golden-section search over t in [0, 1] (the SDF of a convex set is convex, so this finds
    the minimum); the end points are checked too. ``sdf(x, y, z, shape)`` takes component arrays.
    """
    x0, y0, z0 = p0[:, 0], p0[:, 1], p0[:, 2]
    dx, dy, dz = p1[:, 0] - x0, p1[:, 1] - y0, p1[:, 2] - z0

    def f(t):
        return sdf(x0 + t * dx, y0 + t * dy, z0 + t * dz, shape)

    n = p0.shape[0]
    lo = np.zeros(n)
    hi = np.ones(n)
    c = hi - _G
    e = lo + _G
    fc, fe = f(c), f(e)
    for _ in range(steps):
        left = fc < fe  # the minimum lies in [lo, e]
        hi = np.where(left, e, hi)
        lo = np.where(left, lo, c)
        width = hi - lo
        t = np.where(left, hi - _G * width, lo + _G * width)
        ft = f(t)
        c, e = np.where(left, t, e), np.where(left, c, t)
        fc, fe = np.where(left, ft, fe), np.where(left, fc, ft)
    return np.minimum(np.minimum(fc, fe), np.minimum(f(np.zeros(n)), f(np.ones(n))))


def _to_frame(points: np.ndarray, centre: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """World points (N, 3) into frames (centre (N, 3) or (3,), rot (N, 3, 3) or (3, 3))."""
    rel = points - centre
    if rot.ndim == 2:
        return rel @ rot
    return np.einsum("ni,nij->nj", rel, rot)


# ---------------------------------------------------------------------------------------------
# Pair tables: which kernel serves which pair
# ---------------------------------------------------------------------------------------------
_ROBOT_PAIRS = [p for p in PAIRS if p[1] != "bone"]
_CAPSULE_STATIC = {name: k for k, name in enumerate(RAIL_NAMES)}


def _segment_shape(p0: np.ndarray, p1: np.ndarray, sdf, shape, exact: bool, clearance: float) -> np.ndarray:
    """Minimum of a convex SDF along segments; with ``exact`` False, far segments keep a bound.

    The SDF is 1-Lipschitz, so its value at the segment's midpoint minus half the segment's
    length bounds it from below along the whole segment; only segments whose bound is within
    ``clearance`` get the golden-section search.
    """
    if exact:
        return segment_convex_sdf(p0, p1, sdf, shape)
    mid = 0.5 * (p0 + p1)
    out = sdf(mid[:, 0], mid[:, 1], mid[:, 2], shape) - 0.5 * np.linalg.norm(p1 - p0, axis=1)
    near = np.flatnonzero(out <= clearance)
    if near.size:
        out[near] = segment_convex_sdf(p0[near], p1[near], sdf, shape)
    return out


def _cylinders(scene: Scene, pl: Placements) -> dict[str, tuple[np.ndarray, np.ndarray, tuple[float, float]]]:
    """Frames (centre (N, 3), rotation (N, 3, 3)) and (radius, half height) of the cylinder parts.

    The drill cylinders use the platform rotation: its z axis is along the drill (sign does not
    matter for a cylinder).
    """
    dims = scene.dims
    k = pl.drill_axis
    bit_length = dims.drill_offset - dims.body_length
    return {
        "platform": (pl.p, pl.rot, (dims.platform_radius, dims.platform_half_thickness)),
        "drill_body": (pl.p + 0.5 * dims.body_length * k, pl.rot, (dims.body_radius, 0.5 * dims.body_length)),
        "drill_bit": (
            pl.p + (dims.body_length + 0.5 * bit_length) * k, pl.rot, (dims.bit_radius, 0.5 * bit_length)
        ),
    }


def _robot_distances(scene: Scene, pl: Placements, exact: bool = True) -> dict[tuple[str, str], np.ndarray]:
    """Signed distances of every robot-robot pair, closed form, keyed by pair.

    With ``exact`` False, capsule-box and capsule-cylinder pairs proved farther than the
    clearance keep a lower bound instead of the distance.
    """
    dims = scene.dims
    n = pl.p.shape[0]
    seg = pl.segments(scene)
    R = dims.base_radius
    rails = {}
    for k, name in enumerate(RAIL_NAMES):
        bottom = rail_point(R, k, -dims.rail_half_length)
        top = bottom + np.array([0.0, 0.0, 2 * dims.rail_half_length])
        rails[name] = (np.broadcast_to(bottom, (n, 3)), np.broadcast_to(top, (n, 3)), dims.rail_radius)
    capsules = {**seg, **rails}
    out: dict[tuple[str, str], np.ndarray] = {}

    cylinders = _cylinders(scene, pl)

    # Capsule-capsule pairs, stacked into one call.
    cc = [(a, b) for a, b in _ROBOT_PAIRS if a not in cylinders and b not in cylinders]
    if cc:
        p1 = np.concatenate([capsules[a][0] for a, _ in cc])
        q1 = np.concatenate([capsules[a][1] for a, _ in cc])
        p2 = np.concatenate([capsules[b][0] for _, b in cc])
        q2 = np.concatenate([capsules[b][1] for _, b in cc])
        dist = segment_segment_distance(p1, q1, p2, q2).reshape(len(cc), n)
        for k, (a, b) in enumerate(cc):
            out[(a, b)] = dist[k] - capsules[a][2] - capsules[b][2]

    # Capsules against the beam boxes (fixed frames); the drill cylinders by their envelopes.
    cb = [(a, b) for a, b in _ROBOT_PAIRS if b in BEAM_NAMES]
    if cb:
        starts, ends = [], []
        for a, b in cb:
            k = BEAM_NAMES.index(b)
            starts.append(_to_frame(capsules[a][0], dims.beam_centres[k], dims.beam_rotations[k]))
            ends.append(_to_frame(capsules[a][1], dims.beam_centres[k], dims.beam_rotations[k]))
        radius = max(capsules[a][2] for a, _ in cb)
        sdf = _segment_shape(np.concatenate(starts), np.concatenate(ends), _box_sdf, dims.beam_half_extents,
                             exact, scene.clearance + radius)
        sdf = sdf.reshape(len(cb), n)
        for k, (a, b) in enumerate(cb):
            out[(a, b)] = sdf[k] - capsules[a][2]

    # Capsules (legs, leg shafts, rails) against the cylinders (platform, drill body, bit), one
    # golden search per cylinder over all its pairs.
    for name, (centre, rot, shape) in cylinders.items():
        group = [(a, b) for a, b in _ROBOT_PAIRS if name in (a, b) and b not in BEAM_NAMES]
        if not group:
            continue
        others = [b if a == name else a for a, b in group]
        starts = np.concatenate([_to_frame(capsules[o][0], centre, rot) for o in others])
        ends = np.concatenate([_to_frame(capsules[o][1], centre, rot) for o in others])
        radius = max(capsules[o][2] for o in others)
        sdf = _segment_shape(starts, ends, _cylinder_sdf, shape, exact, scene.clearance + radius)
        sdf = sdf.reshape(len(group), n)
        for k, (pair, other) in enumerate(zip(group, others, strict=True)):
            out[pair] = sdf[k] - capsules[other][2]
    missing = [p for p in _ROBOT_PAIRS if p not in out]
    assert not missing, f"no kernel for {missing}"
    return out


# ---------------------------------------------------------------------------------------------
# Bone pairs
# ---------------------------------------------------------------------------------------------
def _frame_z_along(direction: np.ndarray) -> np.ndarray:
    """Rotations (N, 3, 3) whose z axis is the unit direction (N, 3) (for capsule transforms)."""
    z = direction / np.linalg.norm(direction, axis=1, keepdims=True)
    helper = np.where(np.abs(z[:, 0:1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=2)


@dataclass
class _BonePart:
    """A moving part as seen from the bone frame B, for every pose.

    ``samples(rows)`` gives points (len(rows), K, 3) in B of the part's core (its capsule axis,
    or its volume) such that every core point lies within ``cover`` of one of them; the part is
    its core grown by ``radius``.
    """

    shape: coal.ShapeBase
    rot: np.ndarray  # (N, 3, 3) part frame in B
    pos: np.ndarray  # (N, 3) part frame origin in B
    probe: np.ndarray  # (N, 3) a point of the part in B (for the inside test)
    lower: np.ndarray  # (N,) lower bound of the distance to the bone's bounding box
    samples: object  # rows -> (len(rows), K, 3)
    cover: float
    radius: float
    interior: np.ndarray  # (K,) samples whose ball of ``radius`` lies in the part (upper bound)


def _lattice(half: np.ndarray, per_axis: int) -> tuple[np.ndarray, float]:
    """Cell centres (M, 3) of a box of half sizes ``half`` cut into per_axis^3 cells, and cover."""
    axes = [(np.arange(per_axis) + 0.5) / per_axis * 2 * h - h for h in half]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return pts, float(np.linalg.norm(half / per_axis))


def _bone_parts(scene: Scene, pl: Placements, names: tuple[str, ...]) -> dict[str, _BonePart]:
    geom = scene.bone
    assert geom is not None
    dims = scene.dims
    Rb, tb = geom.bone.rotation, geom.bone.translation
    centre, half = geom.box_centre, geom.box_half
    pitch = geom.grid.pitch
    seg = pl.segments(scene)
    L = scene.design.leg_length
    lengths = {
        **{leg: L for leg in LEG_NAMES},
        **{shaft: L - dims.shaft_cut for shaft in SHAFT_NAMES},
        "drill_body": dims.body_length,
        "drill_bit": dims.drill_offset - dims.body_length,
    }
    parts: dict[str, _BonePart] = {}
    for name in names:
        if name in seg:
            start, end, radius = seg[name]
            s_b = (start - tb) @ Rb
            e_b = (end - tb) @ Rb
            mid = 0.5 * (s_b + e_b)
            length = lengths[name]
            # Sphere bound first; the golden search on the box only where the sphere is near.
            lower = _box_sdf(*(mid - centre).T, half) - 0.5 * length - radius
            near = lower <= scene.clearance
            if near.any():
                box = segment_convex_sdf(s_b[near] - centre, e_b[near] - centre, _box_sdf, half)
                lower[near] = box - radius
            k = max(1, math.ceil(length / pitch))
            t = (np.arange(k) + 0.5) / k

            def samples(rows, s_b=s_b, e_b=e_b, t=t):
                return s_b[rows, None, :] + t[None, :, None] * (e_b - s_b)[rows, None, :]

            if name in DRILL_NAMES:
                # A cylinder: the ball of an axis sample lies inside it only a radius from the ends.
                shape = coal.Cylinder(radius, length)
                interior = (t * length >= radius) & (t * length <= length - radius)
            else:
                shape = coal.Capsule(radius, length)
                interior = np.ones(k, dtype=bool)
            parts[name] = _BonePart(shape, _frame_z_along(e_b - s_b), mid, s_b, lower,
                                    samples, 0.5 * length / k, radius, interior)
        elif name == "platform":
            pos = (pl.p - tb) @ Rb
            rot = np.einsum("ji,njk->nik", Rb, pl.rot)
            bound = math.hypot(dims.platform_radius, dims.platform_half_thickness)
            lower = _box_sdf(*(pos - centre).T, half) - bound
            shape = coal.Cylinder(dims.platform_radius, 2 * dims.platform_half_thickness)
            parts[name] = _BonePart(shape, rot, pos, pos, lower, lambda rows, pos=pos: pos[rows, None, :],
                                    bound, 0.0, np.ones(1, dtype=bool))
        else:
            k = SLIDER_NAMES.index(name)
            yaw = yaw_matrix(LEG_ANGLES[k])
            pos = (pl.b[:, k] - tb) @ Rb
            rot_b = Rb.T @ yaw
            rot = np.broadcast_to(rot_b, (pos.shape[0], 3, 3))
            bound = float(np.linalg.norm(dims.slider_half_extents))
            lower = _box_sdf(*(pos - centre).T, half) - bound
            cells, cover = _lattice(dims.slider_half_extents, max(1, math.ceil(bound / pitch / 4)))
            offsets = cells @ rot_b.T

            def box_samples(rows, pos=pos, offsets=offsets):
                return pos[rows, None, :] + offsets[None, :, :]

            shape = coal.Box(*(2 * dims.slider_half_extents))
            parts[name] = _BonePart(shape, rot, pos, pos, lower, box_samples, cover, 0.0,
                                    np.ones(len(cells), dtype=bool))
    return parts


def _coal_distance(shape_a, rot_a, pos_a, shape_b, request, result) -> float:
    result.clear()  # a reused DistanceResult keeps an old, smaller distance otherwise
    placement = coal.Transform3s(rot_a, pos_a)
    return coal.distance(shape_a, placement, shape_b, coal.Transform3s(), request, result)


def _bone_distances(
    scene: Scene, pl: Placements, exact: bool, rows: np.ndarray
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Bone distances of the parts at the poses ``rows``: name -> (distance (N,), exact mask (N,)).

    With ``exact`` False, the broad phase settles what it can: a lower bound above the
    clearance (bounding box, then the distance grid) is kept as the value of a pair that does not
    collide, an upper bound below the clearance (distance grid) as that of a pair that does; the
    mask is False there. Only the poses in between go to coal.
    """
    geom = scene.bone
    assert geom is not None
    names = tuple(a for a, b in scene.pairs if b == "bone")
    parts = _bone_parts(scene, pl, names)
    request = distance_request()  # coal's default GJK tolerance leaves 1e-6 m errors
    result = coal.DistanceResult()
    n = pl.p.shape[0]
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name, part in parts.items():
        dist = part.lower.copy()
        known = np.zeros(n, dtype=bool)
        todo = rows[np.isfinite(part.lower[rows])]
        if not exact:
            todo = todo[part.lower[todo] <= scene.clearance]
            if todo.size:
                if name in SLIDER_NAMES and scene.slider_table is not None:
                    leg = SLIDER_NAMES.index(name)
                    lo, hi = scene.slider_table.bounds(leg, pl.d[todo, leg])
                else:
                    lower, upper = geom.grid.bounds(part.samples(todo))
                    lo = lower.min(axis=1) - part.cover - part.radius
                    hi = (upper[:, part.interior].min(axis=1) - part.radius if part.interior.any()
                          else np.full(todo.size, np.inf))
                free = lo > scene.clearance
                hit = ~free & (hi < scene.clearance)
                dist[todo[free]] = lo[free]
                dist[todo[hit]] = hi[hit]
                todo = todo[~free & ~hit]
        surface = np.full(n, np.nan)
        shape = part.shape
        for i in todo:
            surface[i] = _coal_distance(shape, part.rot[i], part.pos[i], geom.bvh, request, result)
        dist[todo] = surface[todo]
        known[todo] = True
        # A BVH is a surface: a part at positive distance may be fully inside the bone.
        check = np.flatnonzero(known & (surface > 0.0))
        if check.size:
            inside = np.asarray(geom.bone.mesh.contains(part.probe[check]), dtype=bool)
            dist[check[inside]] = -surface[check[inside]]
        out[name] = (dist, known)
    return out


# ---------------------------------------------------------------------------------------------
# Drilling
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DrillLine:
    """A planned hole, in the world frame.

    Attributes:
        entry: (3,) entry point on the bone surface [m].
        direction: (3,) unit drilling direction (into the bone).
        depth: Planned hole depth from the entry [m].
        tolerance: Largest distance of the bit axis from the line, and overshoot of the depth,
            that still counts as drilling [m].
        mouth: Length before the entry over which the bit may touch the bone surface around the
            hole's rim [m] (bit_radius * tan(incidence) for an oblique entry, plus tolerance).
    """

    entry: np.ndarray
    direction: np.ndarray
    depth: float
    tolerance: float = 1e-4
    mouth: float = 1e-4


def _drilling(scene: Scene, pl: Placements, line: DrillLine, rows: np.ndarray) -> np.ndarray:
    """(N,) True where the bit is in its planned hole and its exposed part is clear of the bone."""
    geom = scene.bone
    assert geom is not None
    seg = pl.segments(scene)
    top, tip, radius = seg["drill_bit"]
    u = np.asarray(line.direction, dtype=float)
    e = np.asarray(line.entry, dtype=float)
    n = pl.p.shape[0]
    ok = np.zeros(n, dtype=bool)

    def off_line(x):
        rel = x - e
        along = rel @ u
        return np.linalg.norm(rel - along[:, None] * u, axis=1), along

    off_tip, depth_tip = off_line(tip)
    off_top, depth_top = off_line(top)
    aligned = (off_tip <= line.tolerance) & (off_top <= line.tolerance)
    aligned &= depth_tip <= line.depth + line.tolerance
    request = distance_request()
    result = coal.DistanceResult()
    Rb, tb = geom.bone.rotation, geom.bone.translation
    for i in rows[aligned[rows]]:
        stop = -line.mouth  # the exposed part ends this far before the entry
        if depth_top[i] >= stop:
            ok[i] = True  # the whole bit is in the hole
            continue
        end_depth = min(depth_tip[i], stop)
        start_w = e + depth_top[i] * u
        end_w = e + end_depth * u
        s_b, e_b = (start_w - tb) @ Rb, (end_w - tb) @ Rb
        rot = _frame_z_along((e_b - s_b)[None])[0]
        exposed = coal.Cylinder(radius, float(np.linalg.norm(e_b - s_b)))
        ok[i] = _coal_distance(exposed, rot, 0.5 * (s_b + e_b), geom.bvh, request, result) > scene.clearance
    return ok


# ---------------------------------------------------------------------------------------------
# Public API
# ---------------------------------------------------------------------------------------------
@dataclass
class Distances:
    """Signed minimum distances of the scene pairs at N poses.

    Attributes:
        pairs: Pair names ``"a-b"`` (columns).
        distance: (N, P) signed distances [m]; negative = overlapping; NaN where the pose could
            not be assembled.
        exact: (N, P) False where the value is only a broad-phase lower bound above the
            clearance (never for :func:`distances`).
        valid: (N,) True where the pose was assembled.
    """

    pairs: tuple[str, ...]
    distance: np.ndarray
    exact: np.ndarray
    valid: np.ndarray

    def __getitem__(self, pair: str) -> np.ndarray:
        if pair not in self.pairs:
            raise KeyError(f"no pair {pair!r}; pairs are: {', '.join(self.pairs)}")
        return self.distance[:, self.pairs.index(pair)]

    def minimum(self) -> tuple[np.ndarray, np.ndarray]:
        """Smallest distance (N,) over the pairs and its column (N,) (-1 for invalid poses)."""
        safe = np.where(np.isnan(self.distance), np.inf, self.distance)
        col = np.argmin(safe, axis=1) if safe.shape[1] else np.zeros(safe.shape[0], dtype=int)
        value = safe[np.arange(safe.shape[0]), col] if safe.shape[1] else np.full(safe.shape[0], np.inf)
        return np.where(self.valid, value, np.nan), np.where(self.valid, col, -1)


@dataclass
class Collisions:
    """Colliding pairs at N poses.

    Attributes:
        pairs: Pair names ``"a-b"`` (columns of ``colliding``).
        colliding: (N, P) True where the pair is at or closer than the scene clearance.
        drilling: (N,) True where the drill bit is in the bone along the planned line (then the
            ``drill_bit-bone`` column is False).
        valid: (N,) True where the pose was assembled.
        distances: The distances the verdict came from.
    """

    pairs: tuple[str, ...]
    colliding: np.ndarray
    drilling: np.ndarray
    valid: np.ndarray
    distances: Distances

    def __getitem__(self, k: int) -> list[str]:
        """Names of the pairs colliding at pose k."""
        return [self.pairs[j] for j in np.flatnonzero(self.colliding[k])]

    def __len__(self) -> int:
        return self.colliding.shape[0]

    @property
    def any(self) -> np.ndarray:
        """(N,) True where at least one pair collides."""
        return self.colliding.any(axis=1)

    @property
    def first(self) -> np.ndarray:
        """(N,) column of the first colliding pair (bone pairs come first), -1 for none."""
        hit = self.colliding.any(axis=1)
        return np.where(hit, np.argmax(self.colliding, axis=1), -1)


def evaluate(
    scene: Scene,
    coords: np.ndarray,
    d: np.ndarray | None = None,
    exact: bool = True,
    drill: DrillLine | None = None,
) -> Collisions:
    """Collisions and distances at poses given by independent coordinates (the fast path).

    Args:
        scene: The scene (:func:`puu_pin.collision.scene.build_scene`).
        coords: (N, 3) independent coordinates (SI).
        d: (N, 3) actuator displacements of those poses if known (saves the IK).
        exact: Compute every distance exactly; when False, pairs that the broad phase proves
            farther than the clearance keep a lower bound (fast, same collision verdict).
        drill: A planned hole: a bit in it is drilling, not a collision.
    """
    design = scene.design
    pl = placements(design, coords, d)
    n = pl.p.shape[0]
    valid = np.all(np.isfinite(pl.d), axis=1) & np.all(np.isfinite(pl.p), axis=1)
    pairs = scene.pairs
    distance = np.full((n, len(pairs)), np.nan)
    known = np.ones((n, len(pairs)), dtype=bool)
    with np.errstate(invalid="ignore"):
        robot = _robot_distances(scene, pl, exact)
    rows = np.flatnonzero(valid)
    bone = _bone_distances(scene, pl, exact, rows) if scene.bone is not None else {}
    for j, pair in enumerate(pairs):
        if pair[1] == "bone":
            distance[:, j], known[:, j] = bone[pair[0]]
        else:
            distance[:, j] = robot[pair]
    distance[~valid] = np.nan
    known[~valid] = False
    # <=: coal returns exactly 0 for some overlapping mesh pairs (and contact is a collision).
    colliding = distance <= scene.clearance
    drilling = np.zeros(n, dtype=bool)
    if drill is not None and scene.bone is not None:
        j = scene.index(("drill_bit", "bone"))
        hit = np.flatnonzero(colliding[:, j])
        if hit.size:
            inside = _drilling(scene, pl, drill, hit)
            drilling[hit[inside[hit]]] = True
            colliding[hit[inside[hit]], j] = False
    names = tuple(pair_name(p) for p in pairs)
    report = Distances(pairs=names, distance=distance, exact=known, valid=valid)
    return Collisions(pairs=names, colliding=colliding, drilling=drilling, valid=valid, distances=report)


@functools.lru_cache(maxsize=4)
def default_scene(design: Design) -> Scene:
    """The scene of a design with the procedural bone at its default pose (cached per design).

    A scene holds the bone's distance grid (about 12 MB), so only the last few are kept.
    """
    return build_scene(design, load_bone())


def _coords_from_actuators(design: Design, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    dd = np.atleast_2d(np.asarray(d, dtype=float))
    if dd.shape[-1] != 3 or dd.ndim != 2:
        raise ValueError(f"d must have shape (3,) or (N, 3) [m]; got {np.shape(d)}")
    pose = fk(design, dd, on_failure="nan")
    coords = np.atleast_2d(pose.coordinates(design.coordinates))
    mask = np.atleast_1d(pose.mask if pose.mask is not None else np.ones(len(dd), dtype=bool))
    return coords, dd, mask


def collisions(
    design: Design, d: np.ndarray, scene: Scene | None = None, drill: DrillLine | None = None
) -> Collisions:
    """Colliding pairs at actuator displacements d (3,) or (N, 3) [m].

    Args:
        design: The design.
        d: Actuator displacements; the platform pose comes from the forward kinematics.
        scene: The scene; default: the procedural bone at its default pose.
        drill: A planned hole (world frame): a bit in it is reported as drilling.

    Returns:
        A :class:`Collisions`; ``result[k]`` lists the pair names colliding at pose k. Poses
        whose FK fails are marked invalid and collide with nothing.
    """
    scene = default_scene(design) if scene is None else scene
    coords, dd, mask = _coords_from_actuators(design, d)
    coords = np.where(mask[:, None], coords, 0.0)
    result = evaluate(scene, coords, np.where(mask[:, None], dd, np.nan), exact=False, drill=drill)
    return result


def distances(design: Design, d: np.ndarray, scene: Scene | None = None) -> Distances:
    """Signed minimum distance of every scene pair at actuator displacements d (3,) or (N, 3) [m]."""
    scene = default_scene(design) if scene is None else scene
    coords, dd, mask = _coords_from_actuators(design, d)
    coords = np.where(mask[:, None], coords, 0.0)
    return evaluate(scene, coords, np.where(mask[:, None], dd, np.nan), exact=True).distances


__all__ = [
    "GOLDEN_STEPS",
    "Collisions",
    "Distances",
    "DrillLine",
    "Placements",
    "collisions",
    "default_scene",
    "distances",
    "evaluate",
    "placements",
    "segment_convex_sdf",
    "segment_segment_distance",
]
