"""Collision verdicts with exact minimum distances: exact only where an entry can be the minimum.

A drilling plan needs, at every sample of its feed, the collision verdict of every pair, and then
the smallest distance over all pairs and over the bone pairs, with where they are. The verdicts
come from the broad phase (as :func:`puu_pin.collision.queries.evaluate` with ``exact=False``,
here with the robot pairs exact): its bone distances are exact or lower bounds. An entry whose
lower bound is above the smallest exact value of its column set cannot be that set's minimum, so
coal is asked only for the others, smallest bound first, until no bound is at or below the exact
minimum. The minima, and the entries holding them, are those of ``evaluate(..., exact=True)``
(the same coal queries; the tests compare them); the other entries stay bounds.

A drilling plan asks for many placements of the base along few feeds (its direction map: 88
placements reaching the IK, 3 distinct feeds): the moving parts' placements and the robot pairs'
distances depend on the feed alone, not on where the bone is, so they are kept for the last
:data:`ROBOT_CACHE_SIZE` feeds (see :func:`_robot_part` for the key).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence

import coal
import numpy as np

from puu_pin.collision.bone_model import coal_distance, distance_request
from puu_pin.collision.bone_pairs import _bone_parts, grid_bounds
from puu_pin.collision.drill_line import DrillLine
from puu_pin.collision.moving_parts import Placements, placements
from puu_pin.collision.queries import assemble
from puu_pin.collision.results import Collisions
from puu_pin.collision.robot_pairs import robot_distances
from puu_pin.collision.scene import Scene

ROBOT_CACHE_SIZE = 8
"""Feeds whose placements and robot-pair distances :func:`evaluate_minima` keeps (least recent out)."""

_robot_cache: OrderedDict[tuple, tuple] = OrderedDict()
_robot_lock = threading.Lock()  # a sweep's threads may plan at once


def _robot_part(
    scene: Scene, coords: np.ndarray, d: np.ndarray, exact: bool
) -> tuple[Placements, dict[tuple[str, str], np.ndarray]]:
    """The placements at a feed and its robot pairs' distances, computed once a feed.

    ``placements`` reads the design, the coordinates and the displacements; ``robot_distances``
    those placements and the scene's dimensions, design (its leg length), clearance and
    ``exact``. The key holds every one of them: the design, clearance and ``exact`` by value,
    the coordinates and displacements by their bytes and shapes, the dimensions (a frozen
    dataclass of arrays, not hashable by value) by identity, checked on a hit. The bone is not
    read. The arrays handed out are read-only (shared by every placement of the feed).
    """
    coords = np.array(coords, dtype=float, order="C")  # own copies: frozen below, keyed by bytes
    d = np.array(d, dtype=float, order="C")
    key = (
        scene.design,
        float(scene.clearance),
        bool(exact),
        coords.shape,
        d.shape,
        coords.tobytes(),
        d.tobytes(),
    )
    with _robot_lock:
        hit = _robot_cache.get(key)
        if hit is not None and hit[0] is scene.dims:
            _robot_cache.move_to_end(key)
            return hit[1], hit[2]
    pl = placements(scene.design, coords, d)
    with np.errstate(invalid="ignore"):
        robot = robot_distances(scene, pl, exact)
    for value in (*vars(pl).values(), *robot.values()):
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    with _robot_lock:
        _robot_cache[key] = (scene.dims, pl, robot)
        _robot_cache.move_to_end(key)
        while len(_robot_cache) > ROBOT_CACHE_SIZE:
            _robot_cache.popitem(last=False)
    return pl, robot


def evaluate_minima(
    scene: Scene,
    coords: np.ndarray,
    d: np.ndarray,
    column_sets: list[list[int]],
    drill: DrillLine | None = None,
    ignore: tuple[int, ...] = (),
    stop_at: float | Sequence[float] = -np.inf,
) -> tuple[Collisions, np.ndarray | None]:
    """Exact verdicts and distances (N, P) exact wherever they can be a minimum of a column set.

    Args:
        scene: The scene.
        coords: (N, 3) independent coordinates of valid poses (SI).
        d: (N, 3) their actuator displacements [m].
        column_sets: Lists of pair columns whose smallest distance is wanted exactly.
        drill: A planned hole (see :func:`~puu_pin.collision.queries.evaluate`).
        ignore: Columns left out of the minima: set to +inf in the returned distances.
        stop_at: A set's search stops once its minimum is proven at or below this [m] (a caller
            that needs a minimum only if it exceeds a value: a drilling plan's placement against
            the best clearance so far); the set's smallest returned value is then at or below
            ``stop_at`` and need not be exact. One value for every set or one a set. Default:
            no stop, every minimum exact.

    Returns:
        The verdicts (``evaluate(..., exact=False)``) and, when no pair collides, the distances
        [m]: exact for the robot pairs and for every bone entry that could hold a minimum, lower
        bounds above those minima elsewhere; None when a pair collides. With no column set (the
        verdicts only) the distances are those of the broad phase: lower bounds wherever it
        proved a pair beyond the clearance, robot pairs included.
    """
    pl, robot = _robot_part(scene, coords, d, bool(column_sets))
    bone_col = {j: pair[0] for j, pair in enumerate(scene.pairs) if pair[1] == "bone"}
    parts = _bone_parts(scene, pl, tuple(bone_col.values())) if scene.bone is not None else {}
    # Bone pairs by the broad phase: exact verdicts. Robot pairs exact (closed form, cheap) when a
    # minimum is wanted; for the verdicts only, a pair proved beyond the clearance keeps its bound
    # (the same verdict: the exact distance is at least the bound).
    report = assemble(scene, pl, bool(column_sets), False, drill, parts, robot)
    if report.colliding.any():
        return report, None
    dist = report.distances.distance.copy()
    known = report.distances.exact.copy()
    for j in ignore:
        dist[:, j] = np.inf
        known[:, j] = True
    if not column_sets:  # the verdicts only: no minimum wanted, no distance asked of coal
        return report, dist
    geom = scene.bone
    request, result = distance_request(), coal.DistanceResult()
    # No pair collides and the clearance is >= 0, so every bone distance is positive: coal's
    # surface distance is the signed distance, with no inside test.
    assert scene.clearance >= 0.0
    p = dist.shape[1]
    # Where the bounding box alone proved a pair clear, the broad phase kept its bound: the
    # grid's is tighter (fewer coal queries below), and its upper bounds cap each set's minimum.
    upper = np.full_like(dist, np.inf)
    for j, name in bone_col.items():
        rows = np.flatnonzero(~known[:, j] & np.isfinite(parts[name].lower))
        if rows.size:
            lower, upper[rows, j] = grid_bounds(parts[name], geom.grid, rows)
            dist[rows, j] = np.maximum(dist[rows, j], lower)
    stops = np.broadcast_to(np.asarray(stop_at, dtype=float), (len(column_sets),))
    for cols, stop in zip(column_sets, stops, strict=True):
        sub = np.zeros(p, dtype=bool)
        sub[cols] = True
        exact_values = dist[:, sub][known[:, sub]]
        # At or above the set's minimum: the smallest exact value, or an upper bound below it.
        best = min(exact_values.min() if exact_values.size else np.inf, upper[:, sub].min())
        # Best first: the open entry with the smallest lower bound goes to coal next, until
        # every open bound is above ``best`` (then none of them can be the minimum; an entry
        # whose bound equals it is still asked, so ties end as with exact=True). The entry
        # holding the minimum is always asked, its bound being at most the minimum, so
        # ``best`` ends as that exact value.
        bound = np.where(~known & sub[None, :], dist, np.inf).ravel()
        # The open entries in one stable sort: the order of repeated argmins (ties by position);
        # a NaN bound, which argmin would take first and stop at, asks nothing either.
        order = np.argsort(bound, kind="stable") if not np.isnan(bound).any() else ()
        for flat in order:
            if not (best > stop and bound[flat] <= best):
                break
            i, j = divmod(int(flat), p)
            known[i, j] = True
            part = parts[bone_col[j]]
            if not np.isfinite(part.lower[i]):
                continue  # as bone_distances: keep the bound
            dist[i, j] = coal_distance(part.shape, part.rot[i], part.pos[i], geom.bvh, request, result)
            best = min(best, dist[i, j])
    return report, dist


__all__ = ["evaluate_minima"]
