"""The bone's distance grid, built once per bone: kept on disk under the hash of the mesh.

Building a :class:`~puu_pin.collision.bone_grid.DistanceGrid` takes about 0.5-0.7 s (most of it
the inside-the-mesh test of every node). A process keeps it with its bone; this module also keeps
it on disk, so that the other processes that need the same bone (the workers of a sweep, the
next ``puu-pin`` command) read it in a few milliseconds instead of building it again.

The file is named by a SHA-256 of everything the grid depends on: the mesh's vertices and faces
(bytes, in the bone frame B), the pitch, the margin, the node limit and :data:`FORMAT`. The
contents are not trusted: every field is checked (types, shapes, finite values, the layout that
the mesh gives: origin, pitch, node counts, slack, box) and a SHA-256 of the key and every array,
written with the file, must match. A file that fails any check is ignored and rebuilt, with one
:class:`GridCacheWarning` line naming the file and the check; a file that does not load is
rebuilt silently (an interrupted writer), and a folder that cannot be written only costs the
rebuild. Two processes that need the same missing grid at once build it once: the second waits
for the first's file (a lock file beside it). The checksum catches damage and stale or foreign
files, not a forger: a folder that any user can write (the others' write bit) or that another
user owns is not used at all (a group write bit is allowed: with one group per user it is the
common default). The grid read back is
the one that was built, bit for bit (tested).

Where: ``$PUU_PIN_CACHE_DIR`` if set (``off`` or an empty value: no disk cache), else
``$XDG_CACHE_HOME/puu_pin`` or ``~/.cache/puu_pin``.

The default bone's grid ships with the package (:data:`SHIPPED_GRIDS`, about 0.2 MB compressed,
made by ``tools/ship_bone_grid.py``): where a grid would be built, a shipped file of the same key
is read instead (checked as any cache file) and written to the disk cache. Its name is the key,
so it serves only a mesh whose vertices and faces are those it was built from, bit for bit, and
this package version; on a machine whose procedural femur differs in one bit the grid is built
as before. tests/test_shipped_grid.py builds the grid again and compares it byte for byte.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import stat
import tempfile
import time
import warnings
import zipfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from puu_pin.cache_folder import CACHE_ENV, cache_dir
from puu_pin.collision.bone_grid import (
    GRID_MARGIN,
    GRID_NODES,
    GRID_PITCH,
    DistanceGrid,
    distance_grid,
    grid_layout,
)
from puu_pin.version import __version__

FORMAT = 2
"""Version of the cached file's layout and of the grid's construction (part of the hash)."""

SHIPPED_GRIDS = Path(__file__).with_name("data")
"""The package's folder of shipped grids, ``grid-<key>.npz`` (read only)."""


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


class GridCacheWarning(UserWarning):
    """A cached bone grid was ignored (and rebuilt), or the cache folder was not used; one line says why."""


def _checksum(key: str, values: dict[str, np.ndarray]) -> str:
    """SHA-256 (hex) of the key and of every field's dtype, shape and bytes, in :data:`_FIELDS` order."""
    h = hashlib.sha256(key.encode())
    for name in _FIELDS:
        array = np.ascontiguousarray(values[name])
        h.update(f"{name} {array.dtype.str} {array.shape}".encode())
        h.update(array.tobytes())
    return h.hexdigest()


def _problem(values: dict[str, np.ndarray], stored_sum: str, key: str, mesh) -> str | None:
    """Why the fields read from a file cannot be the grid of ``mesh`` (None when they can)."""
    expected = {"origin": (np.float64, (3,)), "pitch": (np.float64, ()), "slack": (np.float64, ())}
    expected.update(box_lo=(np.float64, (3,)), box_hi=(np.float64, (3,)))
    for name, (dtype, shape) in expected.items():
        array = values[name]
        if array.dtype != dtype or array.shape != shape:
            return f"{name} is {array.dtype} of shape {array.shape}, not {np.dtype(dtype)} of shape {shape}"
        if not np.all(np.isfinite(array)):
            return f"{name} is not finite"
    origin, pitch, shape, slack = grid_layout(mesh)
    lo, hi = mesh.bounds
    sdf = values["sdf"]
    if sdf.dtype != np.float32 or sdf.shape != shape:
        return f"sdf is {sdf.dtype} of shape {sdf.shape}, not float32 of shape {shape}"
    layout = {"origin": origin, "pitch": pitch, "slack": slack, "box_lo": lo, "box_hi": hi}
    for name, value in layout.items():
        if not np.array_equal(values[name], np.asarray(value, dtype=np.float64)):
            return f"{name} {values[name].tolist()} is not the mesh's {np.asarray(value).tolist()}"
    if not np.all(np.isfinite(sdf)):
        return "sdf holds non-finite values"
    if stored_sum != _checksum(key, values):
        return "its checksum does not match its arrays"
    return None


def _read(path: Path, key: str, mesh) -> DistanceGrid | None:
    try:
        with np.load(path, allow_pickle=False) as data:
            names = set(data.files)
            missing = sorted({"key", "checksum", *_FIELDS} - names)
            stored_key = str(data["key"]) if "key" in names else None
            values = {name: data[name] for name in _FIELDS if name in names}
            stored_sum = str(data["checksum"]) if "checksum" in names else ""
    except FileNotFoundError:
        return None
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        return None  # partial (a writer stopped) or not an npz: rebuilt without a word
    problem = None
    if missing:
        problem = f"it lacks {', '.join(missing)}"
    elif stored_key != key:
        problem = "its key is not the one it is named for"
    else:
        problem = _problem(values, stored_sum, key, mesh)
    if problem is not None:
        warnings.warn(
            GridCacheWarning(f"bone grid cache file {str(path)!r} ignored ({problem}); the grid is rebuilt"),
            stacklevel=3,
        )
        return None
    return DistanceGrid(
        origin=values["origin"],
        pitch=float(values["pitch"]),
        sdf=values["sdf"],
        slack=float(values["slack"]),
        box_lo=values["box_lo"],
        box_hi=values["box_hi"],
    )


def _arrays(grid: DistanceGrid) -> dict[str, np.ndarray]:
    """The fields a file holds, by name, in the dtypes it holds them in."""
    types = {name: np.float32 if name == "sdf" else np.float64 for name in _FIELDS}
    return {name: np.asarray(getattr(grid, name), dtype=types[name]) for name in _FIELDS}


def _shared_with_others(folder: Path) -> str | None:
    """Why ``folder`` may hold another user's files (None when only this user can write it)."""
    try:
        info = folder.stat()
    except OSError:
        return None  # not there yet: created below with this user's umask
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        return f"it belongs to user id {info.st_uid}"
    if info.st_mode & stat.S_IWOTH:
        return "every user can write in it"
    return None


def _write(folder: Path, path: Path, key: str, grid: DistanceGrid) -> None:
    """Write atomically (a temporary file renamed), so a reader never sees half a file."""
    values = _arrays(grid)
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".grid-", suffix=".npz")
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(handle, key=np.array(key), checksum=np.array(_checksum(key, values)), **values)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError:
        pass  # a cache that cannot be written costs a rebuild next time, nothing else


def cached_distance_grid(mesh) -> DistanceGrid:
    """:func:`~puu_pin.collision.bone_grid.distance_grid` of ``mesh``, read from the disk cache when there.

    Otherwise (the cache off, empty for this mesh, or unreadable) the shipped grid of the same key
    if there is one, else built; either is written to the cache.
    """
    key = grid_key(mesh)
    folder = cache_dir()
    if folder is None:
        return _shipped_or_built(mesh, key)
    shared = _shared_with_others(folder)
    if shared is not None:
        warnings.warn(
            GridCacheWarning(f"bone grid cache folder {str(folder)!r} not used ({shared})"), stacklevel=2
        )
        return _shipped_or_built(mesh, key)
    path = folder / f"grid-{key}.npz"
    seen = _stamp(path)
    grid = _read(path, key, mesh)
    if grid is None:
        with _building(folder, key):
            if _stamp(path) != seen:  # written by another process while this one waited
                grid = _read(path, key, mesh)
            if grid is None:
                grid = _shipped_or_built(mesh, key)
                _write(folder, path, key, grid)
    return grid


def _shipped_or_built(mesh, key: str) -> DistanceGrid:
    """The shipped grid named ``key`` (checked as a cache file), else the grid built from ``mesh``."""
    shipped = SHIPPED_GRIDS / f"grid-{key}.npz"
    grid = _read(shipped, key, mesh) if shipped.is_file() else None
    return distance_grid(mesh) if grid is None else grid


def write_shipped_grid(mesh, folder: Path = SHIPPED_GRIDS) -> Path:
    """Build the grid of ``mesh`` and write it into ``folder`` as the shipped grid (compressed).

    Every other ``grid-*.npz`` of ``folder`` is removed (a package ships the default bone's grid
    only). Returns the file's path. Run by ``tools/ship_bone_grid.py`` when the grid's key changes
    (the package version, :data:`FORMAT`, the procedural femur); tests/test_shipped_grid.py fails
    until then (or reports an expected failure when the mesh libraries are not the pinned ones
    and their femur differs: the package then builds the grid, as it did before it shipped one).
    """
    key = grid_key(mesh)
    values = _arrays(distance_grid(mesh))
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"grid-{key}.npz"
    for old in folder.glob("grid-*.npz"):
        if old != path:
            old.unlink()
    with open(path, "wb") as handle:
        np.savez_compressed(handle, key=np.array(key), checksum=np.array(_checksum(key, values)), **values)
    return path


LOCK_WAIT_S = 60.0
"""The longest a process waits for another one building the same grid before it builds it too [s]."""


def _stamp(path: Path) -> tuple[int, int] | None:
    try:
        info = path.stat()
    except OSError:
        return None
    return info.st_mtime_ns, info.st_size


@contextlib.contextmanager
def _building(folder: Path, key: str) -> Iterator[None]:
    """Held while this process builds the grid ``key``: one process builds it, the others wait.

    An exclusive ``flock`` on a lock file beside the grid (released by the system if the builder
    dies). Without ``fcntl`` (not POSIX), when the lock file cannot be made, or after
    :data:`LOCK_WAIT_S`, the grid is built without it: two processes may then both build it.
    """
    try:
        import fcntl
    except ImportError:  # not POSIX
        yield
        return
    try:
        folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd = os.open(folder / f"grid-{key}.lock", os.O_RDWR | os.O_CREAT, 0o600)
    except OSError:
        yield
        return
    try:
        deadline = time.monotonic() + LOCK_WAIT_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                if time.monotonic() > deadline:
                    break
                time.sleep(0.02)
            except OSError:  # a file system without locks
                break
        yield
    finally:
        os.close(fd)  # releases the lock


__all__ = [
    "CACHE_ENV",
    "SHIPPED_GRIDS",
    "GridCacheWarning",
    "cache_dir",
    "cached_distance_grid",
    "grid_key",
    "write_shipped_grid",
]
