"""The bone's distance grid, built once per bone: kept on disk under the hash of the mesh.

Building a :class:`~puu_pin.collision.bone_grid.DistanceGrid` takes about 0.5-0.7 s (most of it
the inside-the-mesh test of every node). A process keeps it with its bone; this module also keeps
it on disk, so that the other processes that need the same bone (the workers of a sweep, the
next ``puu-pin`` command) read it in a few milliseconds instead of building it again.

The file is named by a SHA-256 of everything the grid depends on: the mesh's vertices and faces
(bytes, in the bone frame B), the pitch, the margin, the node limit and :data:`FORMAT`. A file
that does not load, or whose arrays do not match what it was named for, is ignored and rebuilt;
a folder that cannot be written only costs the rebuild. The grid read back is the one that was
built, bit for bit (tested).

Where: ``$PUU_PIN_CACHE_DIR`` if set (``off`` or an empty value: no disk cache), else
``$XDG_CACHE_HOME/puu_pin`` or ``~/.cache/puu_pin``.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from puu_pin.collision.bone_grid import GRID_MARGIN, GRID_NODES, GRID_PITCH, DistanceGrid, distance_grid
from puu_pin.version import __version__

FORMAT = 1
"""Version of the cached file's layout and of the grid's construction (part of the hash)."""

CACHE_ENV = "PUU_PIN_CACHE_DIR"
"""Environment variable naming the cache folder (``off`` or empty: no disk cache)."""


def cache_dir() -> Path | None:
    """The folder of the cached grids, or None when the disk cache is off."""
    value = os.environ.get(CACHE_ENV)
    if value is not None:
        return None if value.strip() in ("", "off") else Path(value).expanduser()
    base = os.environ.get("XDG_CACHE_HOME")
    if not base:
        try:
            base = str(Path.home() / ".cache")
        except RuntimeError:  # no home folder to be found: no disk cache
            return None
    return Path(base) / "puu_pin"


def grid_key(mesh, pitch: float = GRID_PITCH, margin: float = GRID_MARGIN) -> str:
    """SHA-256 (hex) of what the distance grid of ``mesh`` depends on."""
    h = hashlib.sha256()
    # The package version too: a release that changes how grids are built must not read old files.
    head = f"distance-grid v{FORMAT} puu_pin {__version__} pitch={pitch!r} margin={margin!r}"
    head += f" nodes={GRID_NODES}"
    h.update(head.encode())
    for array in (np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)):
        h.update(str(array.shape).encode())
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


_FIELDS = ("origin", "pitch", "sdf", "slack", "box_lo", "box_hi")


def _read(path: Path, key: str) -> DistanceGrid | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data["key"]) != key:
                return None
            values = {name: data[name] for name in _FIELDS}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None  # missing, partial or foreign: rebuild
    sdf = values["sdf"]
    if sdf.dtype != np.float32 or sdf.ndim != 3 or values["origin"].shape != (3,):
        return None
    return DistanceGrid(
        origin=values["origin"],
        pitch=float(values["pitch"]),
        sdf=sdf,
        slack=float(values["slack"]),
        box_lo=values["box_lo"],
        box_hi=values["box_hi"],
    )


def _write(folder: Path, path: Path, key: str, grid: DistanceGrid) -> None:
    """Write atomically (a temporary file renamed), so a reader never sees half a file."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".grid-", suffix=".npz")
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(handle, key=np.array(key), **{name: getattr(grid, name) for name in _FIELDS})
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError:
        pass  # a cache that cannot be written costs a rebuild next time, nothing else


def cached_distance_grid(mesh) -> DistanceGrid:
    """:func:`~puu_pin.collision.bone_grid.distance_grid` of ``mesh``, read from the disk cache when there.

    Built (and written to the cache) when the cache is off, empty for this mesh, or unreadable.
    """
    folder = cache_dir()
    if folder is None:
        return distance_grid(mesh)
    key = grid_key(mesh)
    path = folder / f"grid-{key}.npz"
    grid = _read(path, key)
    if grid is None:
        grid = distance_grid(mesh)
        _write(folder, path, key, grid)
    return grid


__all__ = ["CACHE_ENV", "cache_dir", "cached_distance_grid", "grid_key"]
