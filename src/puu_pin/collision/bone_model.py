"""The bone as coal sees it: its BVH, bounding box and distance grid, and signed distances to it.

Everything lives in the bone frame B, so moving the bone (:func:`puu_pin.collision.scene.place_bone`)
changes only its placement.
"""

from __future__ import annotations

from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from puu_pin.collision.bone import Bone
from puu_pin.collision.bone_grid import DistanceGrid
from puu_pin.collision.grid_cache import cached_distance_grid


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
    """The BVH, bounding box and distance grid of a bone (frame B), built once (the grid also on disk)."""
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
        grid=cached_distance_grid(mesh),  # built once per bone, shared by processes through the disk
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


def coal_distance(
    shape_a: coal.ShapeBase,
    rot_a: np.ndarray,
    pos_a: np.ndarray,
    shape_b: coal.CollisionGeometry,
    request: coal.DistanceRequest,
    result: coal.DistanceResult,
) -> float:
    """Distance [m] (coal) of ``shape_a`` placed at (rot_a, pos_a) in the frame of ``shape_b``.

    ``result`` is cleared first, so one result can serve a loop of queries.
    """
    result.clear()  # a reused DistanceResult keeps an old, smaller distance otherwise
    placement = coal.Transform3s(rot_a, pos_a)
    return coal.distance(shape_a, placement, shape_b, coal.Transform3s(), request, result)


def signed_bone_distance(
    geometry: BoneGeometry,
    shape: coal.ShapeBase,
    rot: np.ndarray,
    pos: np.ndarray,
    probe: np.ndarray | None = None,
) -> float:
    """Signed distance of a shape placed in the world (rot, pos) to the bone, with coal.

    The BVH distance, made negative when the shape does not touch the surface but a point of it
    (``probe``, default its origin) lies inside the bone volume (a BVH is only a surface).
    """
    Rb, tb = geometry.bone.rotation, geometry.bone.translation
    value = coal_distance(
        shape, Rb.T @ rot, (pos - tb) @ Rb, geometry.bvh, distance_request(), coal.DistanceResult()
    )
    if value > 0.0:
        point = pos if probe is None else probe
        if geometry.bone.contains(np.asarray(point)[None, :])[0]:
            return -value
    return value


__all__ = ["BoneGeometry", "bone_geometry", "distance_request"]
