"""The bone's distance grid: conservative signed-distance bounds to its volume, in the bone frame B."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

GRID_PITCH = 0.001
"""Spacing of the bone's distance grid [m] (raised for large bones to keep :data:`GRID_NODES`)."""

GRID_NODES = 1_500_000
"""Largest number of nodes of a distance grid."""

GRID_MARGIN = 0.006
"""How far the distance grid extends beyond the bone's bounding box [m]."""


@dataclass
class DistanceGrid:
    """Conservative signed-distance bounds to the bone volume on a regular grid in the frame B.

    Surface samples are taken at most ``pitch / 2`` apart on every triangle and each marks its
    nearest node. ``sdf[n]`` is the exact distance from node n to the nearest marked node,
    negated for nodes inside the (watertight) mesh. Every surface point lies within
    ``pitch / 2 + pitch * sqrt(3) / 2`` of a marked node and every marked node within
    ``pitch * sqrt(3) / 2`` of the surface, so for a point x whose nearest node is n the signed
    distance SD(x) to the bone surface (negative inside) satisfies

        sdf[n] - slack <= SD(x) <= sdf[n] + slack,   slack = pitch / 2 + pitch * sqrt(3).

    The broad phase of :mod:`puu_pin.collision.bone_pairs` uses these bounds and leaves only the
    poses between them to coal.

    Attributes:
        origin: (3,) position of node (0, 0, 0) in B [m].
        pitch: Node spacing [m].
        sdf: (nx, ny, nz) float32 signed distances [m].
        slack: Bound slack [m] (float32 rounding included).
        box_lo: (3,) lower corner of the mesh's bounding box in B [m].
        box_hi: (3,) upper corner [m].
    """

    origin: np.ndarray
    pitch: float
    sdf: np.ndarray
    slack: float
    box_lo: np.ndarray
    box_hi: np.ndarray

    def bounds(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds (...,) of the signed distance to the bone of points (..., 3) in B.

        Outside the grid the lower bound is the distance to the bounding box and the upper +inf.
        """
        idx = np.rint((points - self.origin) / self.pitch).astype(np.int64)
        shape = np.array(self.sdf.shape)
        inside = np.all((idx >= 0) & (idx < shape), axis=-1)
        clipped = np.clip(idx, 0, shape - 1)
        value = self.sdf[clipped[..., 0], clipped[..., 1], clipped[..., 2]].astype(float)
        gap = np.maximum(np.maximum(self.box_lo - points, points - self.box_hi), 0.0)
        lower = np.where(inside, value - self.slack, np.sqrt(np.sum(gap * gap, axis=-1)))
        upper = np.where(inside, value + self.slack, np.inf)
        return lower, upper

    def part_bounds(
        self, points: np.ndarray, interior: np.ndarray, compiled: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """The smallest lower bound and smallest interior upper bound per row of points [m].

        ``points`` (R, K, 3) in B; the upper minimum runs over the samples ``interior`` (K,)
        (+inf if none). These are the minima of :meth:`bounds` over K, the same bits: rows whose
        samples are all finite are looked up by :mod:`puu_pin.collision.compiled_bone_grid`, the rest
        by :meth:`bounds`; everything by :meth:`bounds` with ``compiled`` False (no numba).
        """
        points = np.ascontiguousarray(points, dtype=float)
        interior = np.ascontiguousarray(interior, dtype=np.bool_)
        rows = points.shape[0]
        if rows == 0 or points.shape[1] == 0 or not compiled:
            return self._part_bounds_numpy(points, interior)
        from puu_pin.collision import compiled_bone_grid  # numba: loaded on the first lookup only

        finite = np.isfinite(points).all(axis=(1, 2))
        args = (self.sdf, self.origin, self.pitch, self.slack, self.box_lo, self.box_hi)
        if finite.all():
            return compiled_bone_grid.part_bounds(*args, points, interior)
        lower, upper = np.empty(rows), np.empty(rows)
        lower[finite], upper[finite] = compiled_bone_grid.part_bounds(*args, points[finite], interior)
        lower[~finite], upper[~finite] = self._part_bounds_numpy(points[~finite], interior)
        return lower, upper

    def _part_bounds_numpy(self, points: np.ndarray, interior: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lower, upper = self.bounds(points)
        hi = upper[:, interior].min(axis=1) if interior.any() else np.full(points.shape[0], np.inf)
        return lower.min(axis=1), hi


def _surface_samples(vertices: np.ndarray, faces: np.ndarray, spacing: float) -> np.ndarray:
    """Points on every triangle, every point of the surface within ``spacing`` of one of them."""
    tri = vertices[faces]  # (F, 3, 3)
    edges = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
    # n divisions per edge make sub-triangles with edges <= spacing; any point of a triangle is
    # within its longest edge of each of its vertices.
    divisions = np.maximum(1, np.ceil(edges / spacing)).astype(int)
    out = [vertices]
    for n in np.unique(divisions):
        sel = tri[divisions == n]
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        keep = (i + j) <= n
        wa, wb = (i[keep] / n), (j[keep] / n)
        wc = 1.0 - wa - wb
        pts = (
            wa[None, :, None] * sel[:, None, 0]
            + wb[None, :, None] * sel[:, None, 1]
            + wc[None, :, None] * sel[:, None, 2]
        )
        out.append(pts.reshape(-1, 3))
    return np.concatenate(out)


def grid_layout(
    mesh, pitch: float = GRID_PITCH, margin: float = GRID_MARGIN
) -> tuple[np.ndarray, float, tuple[int, int, int], float]:
    """Where the nodes of ``mesh``'s grid lie: ``(origin [m], pitch [m], shape, slack [m])``.

    The pitch grows above ``pitch`` when the box would need more than :data:`GRID_NODES` nodes.
    """
    lo, hi = mesh.bounds
    extent = hi - lo + 2 * margin
    pitch = max(pitch, float(np.prod(extent) / GRID_NODES) ** (1 / 3))
    shape = np.ceil(extent / pitch).astype(int) + 1
    # float32 rounding of distances below 1 m is < 1e-7 m; added to the slack.
    slack = pitch / 2 + pitch * math.sqrt(3.0) + 1e-7
    return lo - margin, pitch, (int(shape[0]), int(shape[1]), int(shape[2])), slack


def distance_grid(mesh, pitch: float = GRID_PITCH, margin: float = GRID_MARGIN) -> DistanceGrid:
    """Build the :class:`DistanceGrid` of a watertight mesh (in its own frame)."""
    lo, hi = mesh.bounds
    origin, pitch, shape, slack = grid_layout(mesh, pitch, margin)
    shape = np.array(shape)
    axes = [origin[k] + pitch * np.arange(shape[k]) for k in range(3)]
    nodes = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = np.asarray(mesh.contains(nodes), dtype=bool).reshape(tuple(shape))
    samples = _surface_samples(np.asarray(mesh.vertices), np.asarray(mesh.faces), pitch / 2)
    idx = np.clip(np.rint((samples - origin) / pitch).astype(np.int64), 0, shape - 1)
    marked = np.zeros(tuple(shape), dtype=bool)
    marked[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    # scipy.ndimage (about 0.3 s to import) only where a grid is built: a process that reads one
    # (the disk cache, the shipped grid) or looks it up (the compile-ahead process) does without it
    from scipy import ndimage

    sdf = ndimage.distance_transform_edt(~marked, sampling=pitch)
    sdf[inside] *= -1.0
    return DistanceGrid(
        origin=origin,
        pitch=pitch,
        sdf=sdf.astype(np.float32),
        slack=slack,
        box_lo=np.array(lo, dtype=float),
        box_hi=np.array(hi, dtype=float),
    )
