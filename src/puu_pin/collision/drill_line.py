"""Drilling along a planned line: when a bit touching the bone is drilling, not colliding.

With a :class:`DrillLine`, a bit touching the bone counts as drilling when its axis lies on the
planned line (both ends within ``tolerance``), its tip is not deeper than the planned depth, and
the part of the bit still outside the hole (from the bit top to ``mouth`` before the entry) is
clear of the bone.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np

from puu_pin.collision.bone_model import coal_distance, distance_request
from puu_pin.collision.moving_parts import Placements
from puu_pin.collision.scene import Scene
from puu_pin.collision.segments import frame_z_along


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


def bit_in_hole(scene: Scene, pl: Placements, line: DrillLine, rows: np.ndarray) -> np.ndarray:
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
    stop = -line.mouth  # the exposed part ends this far before the entry
    candidates = rows[aligned[rows]]
    inside = depth_top[candidates] >= stop
    ok[candidates[inside]] = True  # the whole bit is in the hole
    exposed_rows = candidates[~inside]
    if not exposed_rows.size:
        return ok
    # The exposed parts' axes in B, row by row as the check was written (the same bits), then
    # their frames in one call (elementwise: the same bits as one row at a time).
    ends = []
    for i in exposed_rows:
        start_w = e + depth_top[i] * u
        end_w = e + min(depth_tip[i], stop) * u
        ends.append(((start_w - tb) @ Rb, (end_w - tb) @ Rb))
    starts_b = np.array([s_b for s_b, _ in ends])
    ends_b = np.array([e_b for _, e_b in ends])
    rots = frame_z_along(ends_b - starts_b)
    for i, (s_b, e_b), rot in zip(exposed_rows, ends, rots, strict=True):
        exposed = coal.Cylinder(radius, float(np.linalg.norm(e_b - s_b)))
        ok[i] = coal_distance(exposed, rot, 0.5 * (s_b + e_b), geom.bvh, request, result) > scene.clearance
    return ok


__all__ = ["DrillLine"]
