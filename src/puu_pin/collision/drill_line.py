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

NESTED_MARGIN = 1e-7
"""How far [m] the cylinder spanning every exposed part must be beyond the clearance for
:func:`bit_in_hole` to take them all as clear without asking coal for each: 100 times the
scene's GJK tolerance, so no rounding of coal's turns a verdict."""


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
    candidates = rows[aligned[rows]]
    inside = depth_top[candidates] >= -line.mouth  # the whole bit is in the hole
    ok[candidates[inside]] = True
    exposed = candidates[~inside]
    if exposed.size == 0:
        return ok
    # Every row's exposed part is a stretch of the planned line (its ends are depths along the
    # line, not the bit's own pose), all with the bit's radius: each lies inside the one cylinder
    # spanning them all, whose distance to the bone is therefore at most theirs. When that one is
    # clear by more than coal's error (NESTED_MARGIN), so is every row: one query instead of one
    # a row. Otherwise each row is asked on its own (the reference, ``_exposed_clear``).
    stops = np.minimum(depth_tip[exposed], -line.mouth)
    hull = _exposed_distance(geom, line, radius, float(depth_top[exposed].min()), float(stops.max()))
    if hull > scene.clearance + NESTED_MARGIN:
        ok[exposed] = True
        return ok
    ok[exposed] = _exposed_clear(scene, line, radius, depth_top[exposed], stops)
    return ok


def _exposed_distance(geom, line: DrillLine, radius: float, start: float, end: float) -> float:
    """Distance [m] (coal) to the bone of the bit's cylinder on the line from depth ``start`` to ``end``."""
    u = np.asarray(line.direction, dtype=float)
    e = np.asarray(line.entry, dtype=float)
    Rb, tb = geom.bone.rotation, geom.bone.translation
    s_b, e_b = (e + start * u - tb) @ Rb, (e + end * u - tb) @ Rb
    rot = frame_z_along((e_b - s_b)[None])[0]
    exposed = coal.Cylinder(radius, float(np.linalg.norm(e_b - s_b)))
    return coal_distance(exposed, rot, 0.5 * (s_b + e_b), geom.bvh, distance_request(), coal.DistanceResult())


def _exposed_clear(
    scene: Scene, line: DrillLine, radius: float, starts: np.ndarray, ends: np.ndarray
) -> np.ndarray:
    """Whether each exposed part (depths ``starts`` to ``ends`` along the line) is clear: one query each."""
    geom = scene.bone
    clear = [
        _exposed_distance(geom, line, radius, float(a), float(b)) > scene.clearance
        for a, b in zip(starts, ends, strict=True)
    ]
    return np.array(clear, dtype=bool)


__all__ = ["DrillLine"]
