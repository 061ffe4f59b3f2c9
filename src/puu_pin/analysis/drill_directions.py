"""Feasible drilling directions at one entry point: a plan per direction of a polar x azimuth grid."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from puu_pin.analysis.drilling_plan import (
    DrillingError,
    DrillingPlan,
    bone_point,
    bone_surface,
    line_frame,
    plan_drilling,
)
from puu_pin.collision import Scene, default_scene


@dataclass
class DirectionMap:
    """Which drilling directions at one entry point give a feasible plan.

    Directions are u = Rz(azimuth) Ry(polar) (-n), n the outward surface normal's frame at the
    entry (bone frame): polar 0 drills straight along the inward normal.

    Attributes:
        entry: (3,) entry point (bone frame) [m].
        depth: Hole depth [m].
        polar: (P,) angles from the inward normal [rad].
        azimuth: (A,) angles about the normal [rad].
        feasible: (P, A) bool.
        clearance: (P, A) smallest clearance to the bone of the feasible plans [m] (else NaN).
        reason: (P, A) object array of the plans' reasons.
    """

    entry: np.ndarray
    depth: float
    polar: np.ndarray
    azimuth: np.ndarray
    feasible: np.ndarray
    clearance: np.ndarray
    reason: np.ndarray


def direction_map(
    robot: Any,
    entry: Any,
    depth: float,
    polar_deg: Any = (0.0, 15.0, 30.0, 45.0),
    azimuth_deg: Any = tuple(range(0, 360, 45)),
    scene: Scene | None = None,
    **options: Any,
) -> DirectionMap:
    """Plan a hole of ``depth`` in each direction of a polar x azimuth grid at ``entry``.

    Args:
        robot: The robot.
        entry: (3,) entry on the bone surface (bone frame) [m].
        depth: Hole depth [m].
        polar_deg: Angles from the inward surface normal [deg].
        azimuth_deg: Angles about the normal [deg].
        scene: The scene (default: the procedural bone at its default pose).
        **options: Passed to :func:`plan_drilling` (``yaws``, ``heights``, ``step`` ...).

    Each distinct hole is planned once (at polar 0 every azimuth gives the same line), with
    ``best_only`` (the map shows the chosen placement's clearance alone): the plans are those
    of :func:`plan_drilling` with its defaults.
    """
    scene = default_scene(robot.design) if scene is None else scene
    e_b = bone_point("entry", entry)
    if scene.bone is None:
        raise DrillingError("direction_map needs a scene with a bone")
    _, normal = bone_surface(scene, e_b)
    polar = np.radians(np.atleast_1d(np.asarray(polar_deg, dtype=float)))
    azimuth = np.radians(np.atleast_1d(np.asarray(azimuth_deg, dtype=float)))
    if polar.size == 0 or azimuth.size == 0:
        raise DrillingError("polar_deg and azimuth_deg need at least one angle each")
    frame = line_frame(normal, 0.0)  # z axis = -normal (inward)
    feasible = np.zeros((polar.size, azimuth.size), dtype=bool)
    clearance = np.full(feasible.shape, np.nan)
    reason = np.empty(feasible.shape, dtype=object)
    options = {"best_only": True, **options}
    plans: dict[bytes, DrillingPlan | DrillingError] = {}  # by target point: one plan per line
    for i, p in enumerate(polar):
        for j, a in enumerate(azimuth):
            local = np.array([math.sin(p) * math.cos(a), math.sin(p) * math.sin(a), math.cos(p)])
            u = frame @ local
            target = e_b + depth * u
            key = target.tobytes()
            if key not in plans:
                try:
                    plans[key] = plan_drilling(robot, e_b, target, scene=scene, **options)
                except DrillingError as error:
                    plans[key] = error
            plan = plans[key]
            if isinstance(plan, DrillingError):
                reason[i, j] = str(plan)
                continue
            feasible[i, j] = plan.feasible
            reason[i, j] = plan.reason
            if plan.feasible:
                clearance[i, j] = plan.margins["bone_clearance_m"]
    return DirectionMap(e_b, float(depth), polar, azimuth, feasible, clearance, reason)


__all__ = ["DirectionMap", "direction_map"]
