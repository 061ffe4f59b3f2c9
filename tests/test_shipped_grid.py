"""The default bone's distance grid shipped with the package: the grid it replaces, byte for byte."""

from __future__ import annotations

import warnings
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

FIELDS = ("origin", "pitch", "sdf", "slack", "box_lo", "box_hi")


@pytest.fixture(scope="module")
def default_bone():
    """The procedural femur's mesh and its grid built from scratch (the route the file replaces)."""
    from puu_pin.collision import bone_grid, load_bone

    mesh = load_bone().mesh
    return mesh, bone_grid.distance_grid(mesh)


def _bytes(array) -> bytes:
    """The bytes of ``array`` with -0.0 as 0.0.

    trimesh's inside test gives a node it finds ambiguous a second ray in a random direction, so
    a node on the surface (distance 0) comes out 0.0 or -0.0 from one build to the next (seen in
    separate processes: 60 of 552 636 nodes, no other difference); the two are the same number
    in every use of the grid.
    """
    array = np.asarray(array)
    return (array + array.dtype.type(0)).tobytes()


def _same_bytes(grid, reference) -> None:
    for name in FIELDS:
        got, want = np.asarray(getattr(grid, name)), np.asarray(getattr(reference, name))
        assert (got.dtype, got.shape) == (want.dtype, want.shape), name
        assert _bytes(got) == _bytes(want), name


MESH_LIBRARIES = ("trimesh", "manifold3d", "numpy")
"""What the procedural femur's vertices and faces come from besides this package (its key hashes them)."""


def _pinned(name: str) -> str | None:
    """The version constraints.txt pins for ``name`` (the set CI tested and the grid was made with)."""
    path = Path(__file__).resolve().parents[1] / "constraints.txt"
    for line in path.read_text().splitlines() if path.is_file() else ():
        if line.split("==")[0].strip().lower() == name:
            return line.split("==")[1].split(";")[0].strip()
    return None


def _package_grid(mesh) -> Path:
    """The package's shipped grid file for ``mesh``.

    A file for another key is stale. When this environment's mesh libraries are not the pinned ones,
    that can be theirs (a release that changes one bit of the femur's union changes the key): the
    package then builds the grid as before (the other tests here check that route), and this
    test says so as an expected failure instead of turning a new release's CI red. With the
    pinned libraries a stale file is ours, and the test fails.
    """
    from puu_pin.collision import grid_cache

    key = grid_cache.grid_key(mesh)
    files = sorted(p.name for p in grid_cache.SHIPPED_GRIDS.glob("grid-*.npz"))
    assert len(files) == 1, f"the package ships one grid, not {files}"
    if files != [f"grid-{key}.npz"]:
        versions = {n: (metadata.version(n), _pinned(n)) for n in MESH_LIBRARIES}
        other = {n: v for n, v in versions.items() if v[0] != v[1]}
        if other:
            pytest.xfail(f"the femur's mesh differs with {other} (installed, pinned): the grid is built")
        pytest.fail("the shipped grid is stale: run tools/ship_bone_grid.py")
    return grid_cache.SHIPPED_GRIDS / files[0]


@pytest.fixture(scope="module")
def shipped_here(default_bone, tmp_path_factory):
    """A folder holding the grid the tool writes for this environment's femur (fresh, never stale)."""
    from puu_pin.collision import grid_cache

    folder = tmp_path_factory.mktemp("shipped")
    grid_cache.write_shipped_grid(default_bone[0], folder)
    return folder


def test_the_shipped_grid_is_the_default_bones_grid_byte_for_byte(default_bone):
    from puu_pin.collision import grid_cache

    mesh, reference = default_bone
    path = _package_grid(mesh)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a failed check is a GridCacheWarning
        shipped = grid_cache._read(path, grid_cache.grid_key(mesh), mesh)
    assert shipped is not None
    _same_bytes(shipped, reference)
    assert path.stat().st_size < 400_000  # compressed (2.2 MB raw)


def test_a_first_use_reads_the_shipped_grid_and_fills_the_cache(
    default_bone, shipped_here, tmp_path, monkeypatch
):
    from puu_pin.collision import grid_cache

    mesh, reference = default_bone
    monkeypatch.setattr(grid_cache, "SHIPPED_GRIDS", shipped_here)

    def no_build(*args, **kwargs):
        raise AssertionError("built instead of read from the package")

    monkeypatch.setattr(grid_cache, "distance_grid", no_build)
    monkeypatch.setenv(grid_cache.CACHE_ENV, str(tmp_path))
    _same_bytes(grid_cache.cached_distance_grid(mesh), reference)  # read from the package
    (written,) = tmp_path.glob("grid-*.npz")
    assert written.name == f"grid-{grid_cache.grid_key(mesh)}.npz"
    monkeypatch.setenv(grid_cache.CACHE_ENV, "off")  # no disk cache: the package's file still
    _same_bytes(grid_cache.cached_distance_grid(mesh), reference)
    monkeypatch.setenv(grid_cache.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(grid_cache, "SHIPPED_GRIDS", tmp_path / "none")
    _same_bytes(grid_cache.cached_distance_grid(mesh), reference)  # the file written to the cache
    # Another mesh (one vertex moved by 1 um) has another key: never the shipped grid.
    other = mesh.copy()
    other.vertices[0] += 1e-6
    with pytest.raises(AssertionError, match="built instead"):
        grid_cache.cached_distance_grid(other)


def test_a_damaged_shipped_grid_is_ignored_with_one_line_and_built(
    default_bone, shipped_here, tmp_path, monkeypatch
):
    from puu_pin.collision import GridCacheWarning, bone_grid, grid_cache

    mesh, reference = default_bone
    key = grid_cache.grid_key(mesh)
    folder = tmp_path / "shipped"
    folder.mkdir()
    source = shipped_here / f"grid-{key}.npz"
    with np.load(source, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["sdf"] = np.roll(arrays["sdf"], 1, axis=0)  # shifted: the checksum no longer matches
    np.savez_compressed(folder / source.name, **arrays)
    monkeypatch.setattr(grid_cache, "SHIPPED_GRIDS", folder)
    monkeypatch.setenv(grid_cache.CACHE_ENV, "off")
    builds = []
    monkeypatch.setattr(grid_cache, "distance_grid", lambda m: builds.append(1) or bone_grid.distance_grid(m))
    with pytest.warns(GridCacheWarning, match="checksum") as told:
        grid = grid_cache.cached_distance_grid(mesh)
    assert len(told) == 1 and builds == [1]
    _same_bytes(grid, reference)


def test_the_tool_writes_the_file_the_package_ships(default_bone, tmp_path):
    from puu_pin.collision import grid_cache

    mesh, reference = default_bone
    (tmp_path / "grid-old.npz").write_bytes(b"stale")
    path = grid_cache.write_shipped_grid(mesh, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]
    assert path.name == f"grid-{grid_cache.grid_key(mesh)}.npz"
    _same_bytes(grid_cache._read(path, grid_cache.grid_key(mesh), mesh), reference)
    with np.load(path) as mine, np.load(_package_grid(mesh)) as shipped:
        assert sorted(mine.files) == sorted(shipped.files)
        assert str(mine["key"]) == str(shipped["key"])
        for name in FIELDS:  # the same arrays (not the checksum: it holds the zeros' signs)
            assert _bytes(mine[name]) == _bytes(shipped[name]), name
