"""The bone-grid cache does not trust its files (issue 25): every field checked, and a checksum.

Before: a file with the right key and a malformed ``pitch`` crashed every command with a
traceback; a shifted ``sdf`` silently changed collision verdicts (3 drill-bone collisions became
0). Now any mismatch is one warning line, the grid is rebuilt, and the rebuilt grid is used.
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest

from puu_pin.cli.main import main


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    """The procedural femur's mesh, its grid built from scratch, and its cache file's bytes."""
    from puu_pin.collision import bone_grid, grid_cache, load_bone

    folder = tmp_path_factory.mktemp("cache")
    mesh = load_bone().mesh
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv(grid_cache.CACHE_ENV, str(folder))
        grid_cache.cached_distance_grid(mesh)
    (path,) = folder.glob("grid-*.npz")
    return mesh, bone_grid.distance_grid(mesh), path.name, path.read_bytes()


@pytest.fixture
def cached(pristine, tmp_path, monkeypatch):
    """A fresh cache folder holding the pristine file; a rebuild returns the reference, counted."""
    from puu_pin.collision import grid_cache

    mesh, reference, name, data = pristine
    folder = tmp_path / "cache"
    folder.mkdir()
    (folder / name).write_bytes(data)
    monkeypatch.setenv(grid_cache.CACHE_ENV, str(folder))
    monkeypatch.setattr(grid_cache, "SHIPPED_GRIDS", tmp_path / "none")  # a rebuild builds
    builds = []
    monkeypatch.setattr(grid_cache, "distance_grid", lambda m: builds.append(1) or reference)
    return mesh, reference, folder / name, builds


def _rewrite(path, **changes):
    """Write ``path`` again with some arrays changed, the key and the stored checksum kept."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    arrays.update(changes)
    arrays = {k: v for k, v in arrays.items() if v is not None}
    with open(path, "wb") as handle:
        np.savez(handle, **arrays)


def _read_back(mesh):
    from puu_pin.collision import GridCacheWarning, grid_cache

    with warnings.catch_warnings(record=True) as told:
        warnings.simplefilter("always")
        grid = grid_cache.cached_distance_grid(mesh)
    return grid, [str(w.message) for w in told if issubclass(w.category, GridCacheWarning)]


def _same(grid, reference):
    for name in ("origin", "pitch", "sdf", "slack", "box_lo", "box_hi"):
        np.testing.assert_array_equal(getattr(grid, name), getattr(reference, name), err_msg=name)


def _tampered(path):
    with np.load(path, allow_pickle=False) as data:
        sdf, origin, pitch = data["sdf"], data["origin"], data["pitch"]
    return {
        "pitch as text": ({"pitch": np.array("0.001")}, "pitch is <U5"),
        "pitch of shape (2,)": ({"pitch": np.array([0.001, 0.001])}, "pitch is float64 of shape (2,)"),
        "pitch NaN": ({"pitch": np.array(np.nan)}, "pitch is not finite"),
        "pitch doubled": ({"pitch": pitch * 2}, "pitch"),
        "origin moved 1 mm": ({"origin": origin + 1e-3}, "origin"),
        "sdf shifted one node": ({"sdf": np.roll(sdf, 1, axis=0)}, "checksum"),
        "sdf one value changed": ({"sdf": np.where(sdf == sdf.min(), np.float32(1.0), sdf)}, "checksum"),
        "sdf of another shape": ({"sdf": sdf[:-1]}, "sdf is float32 of shape"),
        "sdf float64": ({"sdf": sdf.astype(np.float64)}, "sdf is float64"),
        "sdf with a NaN": ({"sdf": np.where(sdf == sdf.max(), np.float32(np.nan), sdf)}, "non-finite"),
        "no checksum": ({"checksum": None}, "lacks checksum"),
        "another key": ({"key": np.array("0" * 64)}, "key"),
    }


CASES = [
    "pitch as text",
    "pitch of shape (2,)",
    "pitch NaN",
    "pitch doubled",
    "origin moved 1 mm",
    "sdf shifted one node",
    "sdf one value changed",
    "sdf of another shape",
    "sdf float64",
    "sdf with a NaN",
    "no checksum",
    "another key",
]


@pytest.mark.parametrize("case", CASES)
def test_a_tampered_cache_file_is_ignored_with_one_line_and_rebuilt(cached, case):
    mesh, reference, path, builds = cached
    grid, told = _read_back(mesh)
    assert builds == [] and told == []  # the pristine file is read
    _same(grid, reference)
    change, reason = _tampered(path)[case]
    _rewrite(path, **change)
    grid, told = _read_back(mesh)
    assert builds == [1]  # rebuilt, and the rebuilt grid is the one used, never the file's
    _same(grid, reference)
    assert len(told) == 1 and reason in told[0] and str(path) in told[0] and "\n" not in told[0], told
    grid, told = _read_back(mesh)  # rewritten whole: read back without a word
    assert builds == [1] and told == []
    _same(grid, reference)


def test_the_cli_with_a_malformed_pitch_runs_with_one_warning_line(cached, tmp_path, capsys):
    """Before: a 32-line traceback from every command that builds a scene."""
    _mesh, _reference, path, _builds = cached
    _rewrite(path, pitch=np.array("x"))
    assert main(["workspace", "--grid", "3,3,3", "--no-progress", "--no-plots"]) == 0
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if "cache" in line]
    assert len(lines) == 1 and "ignored" in lines[0] and "Traceback" not in err


def test_a_cache_folder_anyone_can_write_is_not_used(cached):
    mesh, reference, path, builds = cached
    os.chmod(path.parent, 0o777)
    _rewrite(path, sdf=np.roll(np.load(path)["sdf"], 1, axis=0))  # what another user could plant
    planted = path.read_bytes()
    grid, told = _read_back(mesh)
    assert builds == [1] and len(told) == 1 and "every user can write" in told[0]
    _same(grid, reference)
    assert path.read_bytes() == planted  # not read, not written
