"""Signed distances of the robot-robot pairs, in closed form over whole batches of poses.

Every robot-robot pair is a segment (a leg, leg shaft, rail or drill capsule axis) against a
convex shape:

- capsule vs capsule (9 pairs): exact segment-segment distance (Ericson's clamped closed form)
  minus the radii;
- capsule vs box or cylinder (24 pairs): the minimum of the shape's exact SDF along the capsule
  axis, minus the capsule radius (:func:`~puu_pin.collision.segments.segment_convex_sdf`). The
  drill cylinders meet the beam boxes by their enclosing capsules.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from puu_pin.collision.moving_parts import Placements
from puu_pin.collision.parts import BEAM_NAMES, PAIRS, RAIL_NAMES
from puu_pin.collision.scene import Scene
from puu_pin.collision.segments import box_sdf, cylinder_sdf, segment_convex_sdf, segment_segment_distance
from puu_pin.kinematics import rail_point

_ROBOT_PAIRS = [p for p in PAIRS if p[1] != "bone"]


def _to_frame(points: np.ndarray, centre: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """World points (N, 3) into frames (centre (N, 3) or (3,), rot (N, 3, 3) or (3, 3))."""
    rel = points - centre
    if rot.ndim == 2:
        return rel @ rot
    return np.einsum("ni,nij->nj", rel, rot)


def _segment_shape(
    p0: np.ndarray,
    p1: np.ndarray,
    sdf: Callable[..., np.ndarray],
    shape: Any,
    exact: bool,
    clearance: float | np.ndarray,
) -> np.ndarray:
    """Minimum of a convex SDF along segments; with ``exact`` False, far segments keep a bound.

    The SDF is 1-Lipschitz, so its value at the segment's midpoint minus half the segment's
    length bounds it from below along the whole segment; only segments whose bound is within
    ``clearance`` get the golden-section search. ``shape`` and ``clearance`` may hold one value
    per segment (arrays), so that several shapes share one search.
    """
    if exact:
        return segment_convex_sdf(p0, p1, sdf, shape)
    mid = 0.5 * (p0 + p1)
    out = sdf(mid[:, 0], mid[:, 1], mid[:, 2], shape) - 0.5 * np.linalg.norm(p1 - p0, axis=1)
    near = np.flatnonzero(out <= clearance)
    if near.size:
        out[near] = segment_convex_sdf(p0[near], p1[near], sdf, _rows(shape, near))
    return out


def _rows(shape: Any, rows: np.ndarray) -> Any:
    """The shape parameters of some segments: per-segment arrays are indexed, scalars kept."""
    if isinstance(shape, tuple):
        return tuple(v[rows] if isinstance(v, np.ndarray) else v for v in shape)
    return shape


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
            pl.p + (dims.body_length + 0.5 * bit_length) * k,
            pl.rot,
            (dims.bit_radius, 0.5 * bit_length),
        ),
    }


def robot_distances(scene: Scene, pl: Placements, exact: bool = True) -> dict[tuple[str, str], np.ndarray]:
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
        if pl.rails is None:
            bottom = rail_point(R, k, -dims.rail_half_length)
            top = bottom + np.array([0.0, 0.0, 2 * dims.rail_half_length])
        else:  # rails placed elsewhere (an as-built robot's)
            bottom, top = pl.rails[k]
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
        sdf = _segment_shape(
            np.concatenate(starts),
            np.concatenate(ends),
            box_sdf,
            dims.beam_half_extents,
            exact,
            scene.clearance + radius,
        )
        sdf = sdf.reshape(len(cb), n)
        for k, (a, b) in enumerate(cb):
            out[(a, b)] = sdf[k] - capsules[a][2]

    # Capsules (legs, leg shafts, rails) against the cylinders (platform, drill body, bit): one
    # golden search for all of them, each segment with its cylinder's radius and half height and
    # its group's threshold (the search is elementwise: the values of one search per cylinder).
    pairs, starts, ends, radii, halves, thresholds, capsule_radii = [], [], [], [], [], [], []
    for name, (centre, rot, shape) in cylinders.items():
        group = [(a, b) for a, b in _ROBOT_PAIRS if name in (a, b) and b not in BEAM_NAMES]
        if not group:
            continue
        others = [b if a == name else a for a, b in group]
        starts += [_to_frame(capsules[o][0], centre, rot) for o in others]
        ends += [_to_frame(capsules[o][1], centre, rot) for o in others]
        threshold = scene.clearance + max(capsules[o][2] for o in others)
        m = len(group) * n
        radii.append(np.full(m, shape[0]))
        halves.append(np.full(m, shape[1]))
        thresholds.append(np.full(m, threshold))
        pairs += group
        capsule_radii += [capsules[o][2] for o in others]
    if pairs:
        shape = (np.concatenate(radii), np.concatenate(halves))
        sdf = _segment_shape(
            np.concatenate(starts),
            np.concatenate(ends),
            cylinder_sdf,
            shape,
            exact,
            np.concatenate(thresholds),
        )
        sdf = sdf.reshape(len(pairs), n)
        for k, pair in enumerate(pairs):
            out[pair] = sdf[k] - capsule_radii[k]
    missing = [p for p in _ROBOT_PAIRS if p not in out]
    assert not missing, f"no kernel for {missing}"
    return out
