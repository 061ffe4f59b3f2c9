"""The bone along the drill line: what the tip meets, from a bone mesh or from CT numbers.

A :class:`BoneLine` is a piecewise-constant bone along the line from the entry point, depth s
[m] along the unit direction u (s = 0 at the entry): ``edges`` (M + 1,) and one ``bone`` per
interval, a material name of :func:`puu_pin.process.materials`, a CT number [HU], or None (no
bone: air, soft tissue, marrow). Two sources:

- :func:`line_from_mesh`: the crossings of the line with a watertight bone mesh. A mesh without
  an inner surface is solid: each stretch inside it is cortex of ``cortical_thickness`` at both
  ends and ``inner`` (default None, the marrow canal of a long bone's shaft) between.
- :func:`line_from_ct`: CT numbers sampled every ``step`` along the line from any object with a
  ``sample(points (N, 3) [m]) -> (N,) HU`` method (``puu_pin.imaging.CTVolume``), points given to
  it in the image frame through the registration (image -> robot, 4 x 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puu_pin.exceptions import InvalidValueError
from puu_pin.process import DEFAULT_BONE, DensityRelation, forces, materials

DEFAULT_CORTICAL_THICKNESS = 2.5e-3
"""ASSUMPTION: cortical wall thickness for a solid mesh [m] (an ovine/human femoral shaft's cortex is
of the order of 2-5 mm; give the patient's from CT)."""

DEFAULT_RELATION = DensityRelation()

REFERENCE_CUT = (2e-3, 1000.0, 3.2e-3)
"""Feed [m/s], speed [rpm] and diameter [m] at which the strengths along a line are compared."""

BEYOND = 0.010
"""How far past the target the line is described [m], so a plunge past it meets what is there."""


@dataclass(frozen=True)
class BoneLine:
    """Piecewise-constant bone along the drill line.

    Attributes:
        entry: (3,) entry point [m] (robot or world frame, as given).
        direction: (3,) unit drill direction u.
        length: Entry-to-target distance [m].
        edges: (M + 1,) increasing depths [m].
        bone: M entries: material name, CT number [HU] or None (no bone).
        density_relation: For CT numbers.
    """

    entry: np.ndarray
    direction: np.ndarray
    length: float
    edges: np.ndarray
    bone: tuple
    density_relation: DensityRelation = DEFAULT_RELATION

    def in_bone(self) -> np.ndarray:
        """(M,) True where the interval is bone."""
        out = []
        for b in self.bone:
            if b is None:
                out.append(False)
            elif isinstance(b, str):
                out.append(True)
            else:
                out.append(bool(self.density_relation.in_bone(b)))
        return np.array(out, dtype=bool)

    def segments(self) -> list[tuple[float, float]]:
        """The stretches of bone (start, end) [m] along the line, in order."""
        inside = self.in_bone()
        out: list[tuple[float, float]] = []
        for i in np.flatnonzero(inside):
            if out and out[-1][1] == self.edges[i]:
                out[-1] = (out[-1][0], float(self.edges[i + 1]))
            else:
                out.append((float(self.edges[i]), float(self.edges[i + 1])))
        return out

    @property
    def far_exit(self) -> float:
        """Depth of the far surface [m].

        Where the last stretch of bone's strength falls for good below half its peak: a CT's
        blurred edge at its half-maximum, a mesh's surface where it is.
        """
        segs = self.segments()
        if not segs:
            raise InvalidValueError("bone line", "no bone", "a line that crosses the bone")
        start, end = segs[-1]
        thrust, _ = self.layer_forces(*REFERENCE_CUT)
        last = np.flatnonzero((self.edges[:-1] >= start) & (self.edges[1:] <= end))
        strong = last[thrust[last] >= 0.5 * thrust[last].max()]
        return float(self.edges[strong[-1] + 1])

    @property
    def far_entry(self) -> float:
        """Depth where the tip enters the last stretch of bone (the far cortex) [m]."""
        return self.segments()[-1][0]

    def layer_forces(self, feed: float, speed_rpm: float, diameter: float) -> tuple[np.ndarray, np.ndarray]:
        """(M,) thrust [N] and torque [N m] of each interval at full engagement."""
        thrust, torque = np.zeros(len(self.bone)), np.zeros(len(self.bone))
        hu = [i for i, b in enumerate(self.bone) if b is not None and not isinstance(b, str)]
        if hu:
            values = np.array([self.bone[i] for i in hu], dtype=float)
            t, q = forces(feed, speed_rpm, diameter, values, self.density_relation)
            thrust[hu], torque[hu] = t, q
        for name in {b for b in self.bone if isinstance(b, str)}:
            idx = [i for i, b in enumerate(self.bone) if b == name]
            t, q = forces(feed, speed_rpm, diameter, name)
            thrust[idx], torque[idx] = float(t), float(q)
        return thrust, torque

    def engaged(self, depth, values: np.ndarray, point_height: float) -> np.ndarray:
        """Mean of a per-interval value over the drill point [depth - point_height, depth].

        The lips cut over the point's height, so the thrust ramps in at every entry and out at
        every exit over ``point_height`` [m] (the tip at ``depth``).
        """
        s = np.asarray(depth, dtype=float)
        cum = np.concatenate([[0.0], np.cumsum(values * np.diff(self.edges))])
        lo, hi = s - point_height, s
        return (np.interp(hi, self.edges, cum) - np.interp(lo, self.edges, cum)) / point_height


def line_direction(entry, target) -> tuple[np.ndarray, np.ndarray, float]:
    """Entry (3,), unit direction u (3,) and length [m] of the line from ``entry`` to ``target``.

    Raises:
        InvalidValueError: Non-finite points, or a target less than 0.1 mm from the entry.
    """
    e = np.asarray(entry, dtype=float).reshape(3)
    g = np.asarray(target, dtype=float).reshape(3)
    if not (np.all(np.isfinite(e)) and np.all(np.isfinite(g))):
        raise InvalidValueError("entry/target", (entry, target), "finite (3,) points [m]")
    length = float(np.linalg.norm(g - e))
    if length < 1e-4:
        raise InvalidValueError("target", target, "a point at least 0.1 mm from the entry")
    return e, (g - e) / length, length


def _check_material(name: str, value) -> None:
    if value is not None and value not in materials():
        raise InvalidValueError(name, value, f"one of {', '.join(materials())}, or None (no bone)")


def line_from_mesh(
    mesh,
    entry,
    target,
    cortical_thickness: float = DEFAULT_CORTICAL_THICKNESS,
    material: str = DEFAULT_BONE,
    inner: str | None = None,
) -> BoneLine:
    """The bone along the line from the crossings of a watertight mesh (same frame as the points).

    Args:
        mesh: A ``trimesh.Trimesh`` or a :class:`puu_pin.collision.Bone` (its world mesh).
        entry: (3,) entry point [m].
        target: (3,) target point [m].
        cortical_thickness: Wall thickness at every crossing [m].
        material: The cortex's material.
        inner: Material between the two walls of a stretch (None: marrow, no cutting force).

    Raises:
        InvalidValueError: Bad points, thickness or material; a line that misses the bone.
    """
    e, u, length = line_direction(entry, target)
    if not (math.isfinite(cortical_thickness) and cortical_thickness > 0):
        raise InvalidValueError("cortical_thickness", cortical_thickness, "a positive length [m]")
    _check_material("material", material)
    _check_material("inner", inner)
    tri = mesh.world_mesh() if hasattr(mesh, "world_mesh") else mesh
    start = e - 0.05 * u  # from well before the entry, so a surface at the entry is crossed
    hits, _, _ = tri.ray.intersects_location([start], [u], multiple_hits=True)
    depth = np.sort((np.asarray(hits).reshape(-1, 3) - e) @ u)
    depth = depth[depth <= length + BEYOND]
    # deduplicate hits on shared edges, then pair (in, out): the start is outside the mesh
    depth = depth[np.concatenate([[True], np.diff(depth) > 1e-9])] if depth.size else depth
    if depth.size < 2:
        raise InvalidValueError("entry/target", (entry, target), "a line that crosses the bone mesh")
    edges: list[float] = [min(float(depth[0]) - 1e-3, 0.0)]
    bone: list = []
    for a, b in zip(depth[0:-1:2], depth[1::2], strict=False):
        wall = min(cortical_thickness, 0.5 * (b - a))
        pieces = (
            (edges[-1], a, None),
            (a, a + wall, material),
            (a + wall, b - wall, inner),
            (b - wall, b, material),
        )
        for lo, hi, what in pieces:
            if hi > lo:
                edges.append(float(hi))
                bone.append(what)
    edges.append(max(length + BEYOND, edges[-1] + 1e-3))
    bone.append(None)
    return BoneLine(e, u, length, np.array(edges), tuple(bone))


def line_from_ct(
    volume,
    entry,
    target,
    step: float = 0.2e-3,
    registration: np.ndarray | None = None,
    density_relation: DensityRelation | None = None,
) -> BoneLine:
    """The bone along the line from CT numbers sampled every ``step``.

    Args:
        volume: Any object with ``sample(points (N, 3) [m], image frame) -> (N,) HU``.
        entry: (3,) entry point [m] in the robot frame (the registration's target frame).
        target: (3,) target point [m], robot frame.
        step: Sampling step along the line [m].
        registration: (4, 4) image -> robot transform; None = the identity.
        density_relation: HU -> density (default :class:`puu_pin.process.DensityRelation`).

    Raises:
        InvalidValueError: Bad points, step, registration; samples that are not finite or off the
            scan's CT range.
    """
    e, u, length = line_direction(entry, target)
    if not (math.isfinite(step) and 1e-6 <= step <= 5e-3):
        raise InvalidValueError("step", step, "a length in [1e-6, 5e-3] m")
    t = np.eye(4) if registration is None else np.asarray(registration, dtype=float)
    if t.shape != (4, 4) or not np.all(np.isfinite(t)):
        raise InvalidValueError("registration", registration, "a finite (4, 4) image -> robot transform")
    edges = np.arange(-1e-3, length + BEYOND + step, step)
    mid = 0.5 * (edges[1:] + edges[:-1])
    robot_pts = e + mid[:, None] * u
    inv = np.linalg.inv(t)
    image_pts = robot_pts @ inv[:3, :3].T + inv[:3, 3]
    hu = np.asarray(volume.sample(image_pts), dtype=float).reshape(-1)
    relation = density_relation or DensityRelation()
    if hu.shape != mid.shape:
        raise InvalidValueError("volume.sample", hu.shape, f"one CT number per point, shape {mid.shape}")
    if not np.all(np.isfinite(hu)):
        first = float(mid[np.flatnonzero(~np.isfinite(hu))[0]])
        raise InvalidValueError(
            "volume.sample",
            f"no CT number at depth {first * 1e3:.2f} mm",
            f"a line inside the scan from 1 mm before the entry to {BEYOND * 1e3:g} mm past the target",
        )
    relation.density(hu)  # raises on numbers off the CT range
    bone = tuple(float(h) if relation.in_bone(h) else None for h in hu)
    return BoneLine(e, u, length, edges, bone, relation)
