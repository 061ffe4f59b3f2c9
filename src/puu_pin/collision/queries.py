"""The collision queries: batched verdicts and signed distances of the scene pairs at given poses.

Fast path, in numpy over whole batches of poses (:func:`evaluate`): the placements of the moving
parts in closed form (:mod:`puu_pin.collision.moving_parts`), the robot-robot pairs in closed form
(:mod:`puu_pin.collision.robot_pairs`), the bone pairs by a broad phase then coal
(:mod:`puu_pin.collision.bone_pairs`), and a bit in its planned hole counted as drilling
(:mod:`puu_pin.collision.drill_line`). :func:`collisions` and :func:`distances` take actuator
displacements; :func:`distances` skips the broad phase and asks coal for every valid pose.

The slow reference is :func:`puu_pin.collision.reference.geometry_model` with
``pin.computeDistances``.
"""

from __future__ import annotations

import functools

import numpy as np

from puu_pin.collision.bone import Bone, load_bone
from puu_pin.collision.bone_pairs import bone_distances
from puu_pin.collision.drill_line import DrillLine, bit_in_hole
from puu_pin.collision.moving_parts import Placements, placements, placements_of
from puu_pin.collision.parts import pair_name
from puu_pin.collision.results import Collisions, Distances
from puu_pin.collision.robot_pairs import robot_distances
from puu_pin.collision.scene import Scene, build_scene
from puu_pin.design import Design
from puu_pin.exceptions import InvalidValueError
from puu_pin.kinematics import kinematic_model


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
    return assemble(scene, placements(scene.design, coords, d), exact, exact, drill)


def assemble(
    scene: Scene,
    pl: Placements,
    robot_exact: bool,
    bone_exact: bool,
    drill: DrillLine | None = None,
    parts: dict | None = None,
    robot: dict | None = None,
) -> Collisions:
    """:func:`evaluate` from the placements, with the robot and the bone pairs' exactness apart.

    ``parts`` are the bone parts of :func:`~puu_pin.collision.bone_pairs.bone_distances`, and
    ``robot`` the robot pairs' distances (:func:`~puu_pin.collision.robot_pairs.robot_distances`
    of ``pl`` with ``robot_exact``), when the caller has them already.
    """
    n = pl.p.shape[0]
    valid = np.all(np.isfinite(pl.d), axis=1) & np.all(np.isfinite(pl.p), axis=1)
    pairs = scene.pairs
    distance = np.full((n, len(pairs)), np.nan)
    known = np.ones((n, len(pairs)), dtype=bool)
    if robot is None:
        with np.errstate(invalid="ignore"):
            robot = robot_distances(scene, pl, robot_exact)
    rows = np.flatnonzero(valid)
    bone = bone_distances(scene, pl, bone_exact, rows, parts) if scene.bone is not None else {}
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
            inside = bit_in_hole(scene, pl, drill, hit)
            drilling[hit[inside[hit]]] = True
            colliding[hit[inside[hit]], j] = False
    names = tuple(pair_name(p) for p in pairs)
    report = Distances(pairs=names, distance=distance, exact=known, valid=valid)
    return Collisions(pairs=names, colliding=colliding, drilling=drilling, valid=valid, distances=report)


@functools.lru_cache(maxsize=1)
def _default_bone() -> Bone:
    """The procedural bone at its default pose, once per process.

    Its BVH and distance grid (about 0.5 s to build, 12 MB) live in the bone's cache and depend
    only on the bone, so the default scenes of every design share them.
    """
    return load_bone()


@functools.lru_cache(maxsize=4)
def default_scene(design: Design) -> Scene:
    """The scene of a design with the procedural bone at its default pose (cached per design).

    Every design's default scene shares one bone, with its distance grid (built once per process).
    """
    return build_scene(design, _default_bone())


def _scene_of(design: Design, scene: Scene | None) -> Scene:
    """``scene`` (default: the procedural bone), checked to be of this design or its nominal one.

    Raises:
        InvalidValueError: A scene built for another design.
    """
    if scene is None:
        return default_scene(design.nominal)
    if scene.design.nominal != design.nominal:
        raise InvalidValueError(
            "scene", f"a scene of another design ({scene.design})", f"a scene of {design.nominal}"
        )
    return scene


def _placements_at_readings(design: Design, d: np.ndarray, scene: Scene, on_failure: str) -> Placements:
    """Placements at readings d (3,) or (N, 3) from the design's kinematic model's forward map.

    Rows whose forward kinematics fails get the home coordinates and NaN readings (invalid).
    """
    dd = np.atleast_2d(np.asarray(d, dtype=float))
    if dd.shape[-1] != 3 or dd.ndim != 2:
        raise ValueError(f"d must have shape (3,) or (N, 3) [m]; got {np.shape(d)}")
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_unreachable must be 'raise' or 'nan'; got {on_failure!r}")
    model = kinematic_model(design)
    # "raise": fk's own typed error (stroke exceeded, no assembly), with the index in a batch.
    pose = model.fk(dd if np.ndim(d) == 2 else dd[0], on_failure=on_failure)
    coords = np.atleast_2d(pose.coordinates(design.coordinates))
    mask = np.atleast_1d(pose.mask if pose.mask is not None else np.ones(len(dd), dtype=bool))
    coords = np.where(mask[:, None], coords, 0.0)
    readings = np.where(mask[:, None], dd, np.nan)
    return placements_of(model, coords, readings, scene.dims.rail_half_length, pose)


def collisions(
    design: Design, d: np.ndarray, scene: Scene | None = None, drill: DrillLine | None = None
) -> Collisions:
    """Colliding pairs at actuator displacements d (3,) or (N, 3) [m].

    Args:
        design: The design; with deviations, the queries are on its as-built placements.
        d: Actuator readings; the platform pose comes from the design's forward kinematics.
        scene: The scene; default: the procedural bone at its default pose.
        drill: A planned hole (world frame): a bit in it is reported as drilling.

    Returns:
        A :class:`Collisions`; ``result[k]`` lists the pair names colliding at pose k. Poses
        whose FK fails are marked invalid and collide with nothing.
    """
    scene = _scene_of(design, scene)
    return assemble(scene, _placements_at_readings(design, d, scene, "nan"), False, False, drill)


def distances(
    design: Design, d: np.ndarray, scene: Scene | None = None, on_unreachable: str = "raise"
) -> Distances:
    """Signed minimum distance of every scene pair at actuator displacements d (3,) or (N, 3) [m].

    Args:
        design: The design; with deviations, the distances are of its as-built placements.
        d: Actuator readings; the platform pose comes from the design's forward kinematics.
        scene: The scene; default: the procedural bone at its default pose.
        on_unreachable: ``"raise"`` (default): the :class:`~puu_pin.UnreachablePoseError` of
            the forward kinematics for a displacement outside the stroke or a pose that does not
            assemble; ``"nan"``: NaN distances there (``valid`` False).

    Raises:
        UnreachablePoseError: In ``"raise"`` mode, for the first such pose (its index in a batch).
    """
    scene = _scene_of(design, scene)
    pl = _placements_at_readings(design, d, scene, on_unreachable)
    return assemble(scene, pl, True, True).distances


__all__ = [
    "collisions",
    "default_scene",
    "distances",
    "evaluate",
]
