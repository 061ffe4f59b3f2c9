"""The collision scene of a design: its shape sizes, the bone placed in it, and the pairs checked.

Built by :func:`build_scene` (the bone is checked clear of the fixed base); :func:`place_bone`
moves the bone and keeps its geometry. The parts, shapes and pairs are those of
:mod:`puu_pin.collision.parts`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import sys
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin
from tqdm.auto import tqdm

from puu_pin.collision.bone import Bone, BoneError
from puu_pin.collision.bone_model import BoneGeometry, bone_geometry
from puu_pin.collision.parts import BEAM_NAMES, PAIRS, RAIL_NAMES, pair_name
from puu_pin.collision.sizes import Dimensions, dimensions
from puu_pin.collision.sliders import SliderTable, slider_table
from puu_pin.design import Design
from puu_pin.kinematics import rail_point

MAX_CLEARANCE = 0.05
"""Largest safety clearance [m] (50 mm, the size of the robot's parts): beyond it no pose is clear."""

_GRID_KERNEL = "puu_pin.collision.compiled_bone_grid"

SAMPLE_CELL = 0.002
"""Largest spacing [m] of the samples of a base shape whose grid bounds the bone check reads."""

PROGRESS_FACES = 100_000
"""A bone of at least this many triangles shows a progress bar while its scene is built (seconds)."""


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
    _base_shapes: tuple | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._index = {p: k for k, p in enumerate(self.pairs)}

    @property
    def pair_names(self) -> tuple[str, ...]:
        return tuple(pair_name(p) for p in self.pairs)

    def index(self, pair: tuple[str, str] | str) -> int:
        """Column of a pair (tuple or ``"a-b"`` name) in the arrays of the query results."""
        if isinstance(pair, str):
            names = self.pair_names
            if pair not in names:
                raise KeyError(f"no pair {pair!r} in the scene; pairs are: {', '.join(names)}")
            return names.index(pair)
        return self._index[pair]


def build_scene(
    design: Design, bone: Bone | None = None, clearance: float = 0.0, progress: bool = True
) -> Scene:
    """The collision scene of a design with an optional bone.

    Args:
        design: The design.
        bone: The bone (see :func:`puu_pin.collision.bone.load_bone`), or None.
        clearance: Safety distance [m] below which a pair counts as colliding (0 to
            :data:`MAX_CLEARANCE`).
        progress: For a bone of :data:`PROGRESS_FACES` triangles or more, show the stages (its
            BVH and distance grid, the slider table) as a tqdm bar on stderr.

    Raises:
        BoneError: When the bone intersects or lies inside the fixed base (rails or beams).
        ValueError: For a negative or non-finite clearance, or one above :data:`MAX_CLEARANCE`.
    """
    if not (math.isfinite(clearance) and clearance >= 0.0):
        raise ValueError(f"clearance must be a finite distance >= 0 m; got {clearance!r}")
    if clearance > MAX_CLEARANCE:
        raise ValueError(
            f"clearance must be at most {MAX_CLEARANCE:g} m (no pose is that clear); got {clearance!r}"
        )
    dims = dimensions(design)
    large = bone is not None and progress and len(bone.mesh.faces) >= PROGRESS_FACES
    # No tqdm object at all for a small bone: its first one makes a multiprocessing lock, which a
    # sweep worker killed by Ctrl-C leaves behind (the resource tracker then warns at exit).
    # mininterval=0: the two stages can finish within tqdm's refresh interval, and both must show.
    bar = tqdm(total=2, desc="bone scene", unit="stage", leave=False, mininterval=0) if large else _NoBar()
    try:
        bar.set_postfix_str("BVH and distance grid")
        geometry = None if bone is None else bone_geometry(bone)
        bar.update()
        pairs = PAIRS if geometry is not None else tuple(p for p in PAIRS if p[1] != "bone")
        scene = Scene(design=design, dims=dims, bone=geometry, pairs=pairs, clearance=clearance)
        if geometry is not None:
            _check_bone_clear_of_base(scene)
            bar.set_postfix_str("slider table")
            scene.slider_table = slider_table(design, dims, geometry)
        bar.update()
    finally:
        bar.close()
    return scene


class _NoBar:
    """The part of tqdm's interface :func:`build_scene` uses, doing nothing."""

    def set_postfix_str(self, text: str) -> None:
        pass

    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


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
    bone = Bone(
        mesh=old.mesh,
        rotation=np.asarray(rotation, dtype=float),
        translation=np.asarray(translation, dtype=float),
        source=old.source,
        simplification=old.simplification,
    )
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


@dataclass(frozen=True)
class _BaseShape:
    """A base shape for the bone check: coal's shape, its world placement and grid samples.

    Every point of the shape lies within ``reach`` of one of ``samples`` ((K, 3) in the shape's
    frame), all of which lie in the shape.
    """

    name: str
    shape: coal.ShapeBase
    placement: pin.SE3
    samples: np.ndarray
    reach: float


@functools.lru_cache(maxsize=64)
def _shape_samples(half: tuple[float, float, float], radius: float) -> tuple[np.ndarray, float]:
    """Samples (K, 3) at most :data:`SAMPLE_CELL` apart in a box of half sizes ``half``, and their reach.

    A capsule (``radius`` > 0, ``half`` (0, 0, half length)) is sampled on its axis: each of its
    points within the radius and half a step of one. A box on a lattice of cell centres: each of
    its points within half a cell's diagonal of one.
    """
    h = np.array(half)
    counts = [max(1, math.ceil(2 * v / SAMPLE_CELL)) if v > 0 else 1 for v in half]
    axes = [((np.arange(n) + 0.5) / n * 2 - 1) * v for n, v in zip(counts, half, strict=True)]
    local = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    local.flags.writeable = False  # shared by every design of these sizes
    return local, float(np.linalg.norm(h / np.array(counts))) + radius


def _base_check_shapes(scene: Scene) -> tuple[_BaseShape, ...]:
    """The base shapes of ``scene``'s dimensions with their samples, built once per design.

    Kept on the scene and shared with the scenes :func:`place_bone` makes from it (a drilling
    plan places the bone a dozen times).
    """
    dims = scene.dims
    if scene._base_shapes is not None and scene._base_shapes[0] is dims:
        return scene._base_shapes[1]
    out = []
    for name, (shape, placement) in base_shapes(dims).items():
        shape.computeLocalAABB()
        if isinstance(shape, coal.Capsule):
            local, reach = _shape_samples((0.0, 0.0, float(dims.rail_half_length)), float(dims.rail_radius))
        else:
            local, reach = _shape_samples(tuple(float(v) for v in dims.beam_half_extents), 0.0)
        out.append(_BaseShape(name, shape, placement, local, reach))
    scene._base_shapes = (dims, tuple(out))  # dims: a scene given other dimensions builds its own
    return scene._base_shapes[1]


def _check_bone_clear_of_base(scene: Scene) -> None:
    geometry = scene.bone
    assert geometry is not None
    request = coal.DistanceRequest()
    result = coal.DistanceResult()
    bone_tf = coal.Transform3s(geometry.placement.rotation, geometry.placement.translation)
    shapes = _base_check_shapes(scene)
    Rb, tb = geometry.placement.rotation, geometry.placement.translation
    # The grid's lower bound of the signed distance at each shape's centre: when positive the
    # centre lies outside the bone (no inside test), and when it also exceeds the shape's
    # bounding radius no point of the shape reaches the bone (no coal query either). A drilling
    # plan tries a dozen placements.
    at_centres, _ = geometry.grid.bounds(np.array([(s.placement.translation - tb) @ Rb for s in shapes]))
    for base, lower in zip(shapes, at_centres, strict=True):
        name, shape, placement = base.name, base.shape, base.placement
        if lower - shape.aabb_radius > 1e-9:
            continue
        # Then the grid at the shape's samples: the smallest lower bound less their reach proves
        # the whole shape clear; a sample surely inside the bone (upper bound < 0) with the centre
        # surely outside means the shape crosses the surface, which coal would find (distance
        # <= 0, the bounds being millimetres from 0).
        # shape frame -> bone frame in one product: x_B = (R_p x + t_p - t_b) R_b
        points = (base.samples @ (placement.rotation.T @ Rb) + (placement.translation - tb) @ Rb)[None]
        # numba is not loaded for this check alone (its import, and a kernel to compile on a cold
        # cache, would cost more than the check saves and put the kernel on the study's path
        # before the compile-ahead process has it); the numpy route gives the same bits.
        compiled = _GRID_KERNEL in sys.modules
        low, up = geometry.grid.part_bounds(points, np.ones(points.shape[1], dtype=np.bool_), compiled)
        if low[0] - base.reach > 1e-9:
            continue
        if up[0] < 0.0 and lower > 0.0:
            distance, inside = 0.0, False
        else:
            result.clear()  # a reused DistanceResult keeps an old, smaller distance otherwise
            distance = coal.distance(
                shape,
                coal.Transform3s(placement.rotation, placement.translation),
                geometry.bvh,
                bone_tf,
                request,
                result,
            )
            inside = lower <= 0.0 and geometry.bone.contains(placement.translation[None, :])[0]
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


__all__ = ["MAX_CLEARANCE", "PROGRESS_FACES", "Scene", "base_shapes", "build_scene", "place_bone"]
