"""Work done once or only when needed, against the full computations they replace (issue: speed)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from puu_pin import Design


@pytest.fixture(scope="module")
def scene():
    from puu_pin.collision import build_scene, load_bone

    return build_scene(Design(), load_bone())


def _eager_slider_table(scene, step):
    """The reference: every entry computed up front, as the table was built before it went lazy."""
    import coal

    from puu_pin.collision.bone_model import coal_distance, distance_request
    from puu_pin.collision.sliders import slider_pose

    geometry, dims = scene.bone, scene.dims
    d = np.arange(-scene.design.stroke - step, scene.design.stroke + 1.5 * step, step)
    box = coal.Box(*(2 * dims.slider_half_extents))
    Rb, tb = geometry.bone.rotation, geometry.bone.translation
    table = np.empty((3, d.size))
    centres = np.empty((3, d.size, 3))
    for leg in range(3):
        for j, dj in enumerate(d):
            rot, pos = slider_pose(dims, leg, float(dj))
            centres[leg, j] = pos
            table[leg, j] = coal_distance(
                box, Rb.T @ rot, (pos - tb) @ Rb, geometry.bvh, distance_request(), coal.DistanceResult()
            )
    outside = table > 0.0
    values = table[outside]
    values[geometry.bone.contains(centres[outside])] *= -1.0
    table[outside] = values
    return float(d[0]), table


def test_lazy_slider_table_equals_the_full_table(scene):
    from puu_pin.collision.sliders import slider_table

    step = 0.002
    d0, reference = _eager_slider_table(scene, step)
    lazy = slider_table(scene.design, scene.dims, scene.bone, step=step)
    assert lazy.computed == 0 and lazy.d0 == d0
    rng = np.random.default_rng(5)
    stroke = scene.design.stroke
    for leg in range(3):
        d = rng.uniform(-stroke, stroke, 7)
        lower, upper = lazy.bounds(leg, d)
        # The bounds the full table gives, by its own arithmetic.
        pos = (d - d0) / step
        j = np.rint(pos).astype(np.int64)
        slack = np.abs(pos - j) * step + 1e-12
        np.testing.assert_array_equal(lower, reference[leg, j] - slack)
        np.testing.assert_array_equal(upper, reference[leg, j] + slack)
    assert 0 < lazy.computed <= 21 < reference.size  # only the entries read were computed
    outside = lazy.bounds(0, np.array([-1.0, 1.0]))  # off the table: no bound, nothing computed
    assert np.all(outside[0] == -np.inf) and np.all(outside[1] == np.inf)
    np.testing.assert_array_equal(lazy.distance, reference)  # the rest on demand, the same values
    assert lazy.computed == reference.size


# ---------------------------------------------------------------------------------------------
# The bone's distance grid: built once per bone, shared by the processes through the disk
# ---------------------------------------------------------------------------------------------
def _grids_equal(a, b) -> None:
    assert a.pitch == b.pitch and a.slack == b.slack
    for name in ("origin", "sdf", "box_lo", "box_hi"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        np.testing.assert_array_equal(x, y, err_msg=name)


def test_cached_grid_is_the_built_grid_and_is_read_not_rebuilt(tmp_path, monkeypatch):
    from puu_pin.collision import bone_grid, grid_cache, load_bone

    monkeypatch.setenv(grid_cache.CACHE_ENV, str(tmp_path))
    mesh = load_bone().mesh
    reference = bone_grid.distance_grid(mesh)  # the slow route: built from the mesh
    built = grid_cache.cached_distance_grid(mesh)
    _grids_equal(built, reference)
    files = list(tmp_path.glob("grid-*.npz"))
    assert [f.name for f in files] == [f"grid-{grid_cache.grid_key(mesh)}.npz"]

    def no_build(*args, **kwargs):
        raise AssertionError("the grid was rebuilt instead of read")

    monkeypatch.setattr(grid_cache, "distance_grid", no_build)
    _grids_equal(grid_cache.cached_distance_grid(mesh), reference)  # read back, bit for bit

    # Another mesh (one vertex moved by 1 um) has another key: never the first mesh's grid.
    other = mesh.copy()
    other.vertices[0] += 1e-6
    assert grid_cache.grid_key(other) != grid_cache.grid_key(mesh)
    with pytest.raises(AssertionError, match="rebuilt"):
        grid_cache.cached_distance_grid(other)


def test_a_damaged_cache_file_is_rebuilt_and_an_unwritable_one_only_costs_the_build(tmp_path, monkeypatch):
    from puu_pin.collision import bone_grid, grid_cache, load_bone

    monkeypatch.setenv(grid_cache.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(grid_cache, "SHIPPED_GRIDS", tmp_path / "none")  # built here, not the package's
    mesh = load_bone().mesh
    reference = grid_cache.cached_distance_grid(mesh)
    path = tmp_path / f"grid-{grid_cache.grid_key(mesh)}.npz"
    whole = path.stat().st_size
    path.write_bytes(path.read_bytes()[:1000])  # a file cut short
    _grids_equal(grid_cache.cached_distance_grid(mesh), reference)
    assert path.stat().st_size == whole  # rewritten whole (the same arrays, the same writer)
    # A folder that cannot be created (a file is in its place): built, nothing raised.
    blocked = tmp_path / "blocked"
    blocked.write_text("a file")
    monkeypatch.setenv(grid_cache.CACHE_ENV, str(blocked / "sub"))
    _grids_equal(grid_cache.cached_distance_grid(mesh), reference)
    # Off: built every time, nothing written.
    monkeypatch.setenv(grid_cache.CACHE_ENV, "off")
    assert grid_cache.cache_dir() is None
    calls = []
    monkeypatch.setattr(grid_cache, "distance_grid", lambda m: calls.append(1) or bone_grid.distance_grid(m))
    grid_cache.cached_distance_grid(mesh)
    assert calls == [1]


def test_a_grid_being_built_by_another_process_is_waited_for_and_read(tmp_path, monkeypatch):
    """The lock beside the grid: the second process reads the first one's file, builds nothing."""
    import threading

    from puu_pin.collision import bone_grid, grid_cache, load_bone

    monkeypatch.setenv(grid_cache.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(grid_cache, "SHIPPED_GRIDS", tmp_path / "none")  # built here, not the package's
    mesh = load_bone().mesh
    key = grid_cache.grid_key(mesh)
    reference = bone_grid.distance_grid(mesh)
    builds, got = [], []
    monkeypatch.setattr(grid_cache, "distance_grid", lambda m: builds.append(1) or bone_grid.distance_grid(m))
    with grid_cache._building(tmp_path, key):  # another builder holds the lock (its own descriptor)
        waiter = threading.Thread(target=lambda: got.append(grid_cache.cached_distance_grid(mesh)))
        waiter.start()
        waiter.join(0.3)
        assert waiter.is_alive() and not got  # waiting, not building
        grid_cache._write(tmp_path, tmp_path / f"grid-{key}.npz", key, reference)
    waiter.join(30)
    assert builds == [] and len(got) == 1
    _grids_equal(got[0], reference)
    # A builder that never finishes: after LOCK_WAIT_S this process builds the grid itself.
    (tmp_path / f"grid-{key}.npz").unlink()
    monkeypatch.setattr(grid_cache, "LOCK_WAIT_S", 0.1)
    with grid_cache._building(tmp_path, key):
        _grids_equal(grid_cache.cached_distance_grid(mesh), reference)
    assert builds == [1]


def test_sweep_workers_read_the_grid_the_client_built(tmp_path, monkeypatch):
    """A 2-worker LocalCluster: the grid file written once (by the client), never rewritten."""
    from puu_pin.collision import grid_cache
    from puu_pin.studies import CRITERIA, Options, needs_bone, prepare_bone, run_sweep

    cache = tmp_path / "cache"
    monkeypatch.setenv(grid_cache.CACHE_ENV, str(cache))  # the workers inherit it
    assert needs_bone(["drilling_coverage"], Options()) and not needs_bone(["gci"], Options(collisions=False))
    from puu_pin.studies import criteria

    criteria._bone.cache_clear()  # this process may hold the bone, with its grid, from other tests
    prepare_bone(Options())  # what run_sweep does on the client while the cluster starts
    (path,) = cache.glob("grid-*.npz")
    before = path.stat()
    designs = [{}, {"leg_length": 0.07}, {"theta0": 1.3}, {"stroke": 0.04}]
    criteria = ("drilling_coverage", "workspace_volume")
    cluster = run_sweep(designs, criteria, chunk_size=1, workers=2, progress=False)
    serial = run_sweep(designs, criteria, chunk_size=1, scheduler="serial", progress=False)
    assert os.getpid() not in set(cluster.chunk_pids.values())  # the workers built the scenes
    for name in criteria:
        assert name in CRITERIA
        np.testing.assert_array_equal(cluster.column(name), serial.column(name))
    after = path.stat()
    assert (after.st_ino, after.st_mtime_ns) == (before.st_ino, before.st_mtime_ns)  # never rewritten
    assert list(cache.glob("grid-*.npz")) == [path] and not list(cache.glob(".grid-*"))


# ---------------------------------------------------------------------------------------------
# Golden-section searches gathered into fewer calls: the values of one search per shape
# ---------------------------------------------------------------------------------------------
def _random_placements(design, n, seed):
    from puu_pin.collision.moving_parts import placements
    from puu_pin.kinematics import solve

    rng = np.random.default_rng(seed)
    coords = np.column_stack(
        [
            rng.uniform(-0.5, 0.5, n),
            rng.uniform(-0.5, 0.5, n),
            design.home_height + rng.uniform(-0.03, 0.03, n),
        ]
    )
    sol = solve(design, alpha=coords[:, 0], beta=coords[:, 1], z=coords[:, 2])
    return placements(design, coords[sol.ok], sol.d[sol.ok])


@pytest.mark.parametrize("exact", [True, False])
def test_one_search_for_the_cylinders_equals_one_search_per_cylinder(scene, exact):
    from puu_pin.collision.robot_pairs import (
        _ROBOT_PAIRS,
        _cylinders,
        _segment_shape,
        _to_frame,
        robot_distances,
    )
    from puu_pin.collision.segments import cylinder_sdf

    pl = _random_placements(scene.design, 400, 2)
    n = pl.p.shape[0]
    fast = robot_distances(scene, pl, exact=exact)
    capsules = pl.segments(scene)
    from puu_pin.collision.parts import BEAM_NAMES, RAIL_NAMES
    from puu_pin.kinematics import rail_point

    dims = scene.dims
    for k, name in enumerate(RAIL_NAMES):
        bottom = rail_point(dims.base_radius, k, -dims.rail_half_length)
        top = bottom + np.array([0.0, 0.0, 2 * dims.rail_half_length])
        capsules[name] = (np.broadcast_to(bottom, (n, 3)), np.broadcast_to(top, (n, 3)), dims.rail_radius)
    checked = 0
    for name, (centre, rot, shape) in _cylinders(scene, pl).items():  # the reference: one search each
        group = [(a, b) for a, b in _ROBOT_PAIRS if name in (a, b) and b not in BEAM_NAMES]
        others = [b if a == name else a for a, b in group]
        starts = np.concatenate([_to_frame(capsules[o][0], centre, rot) for o in others])
        ends = np.concatenate([_to_frame(capsules[o][1], centre, rot) for o in others])
        radius = max(capsules[o][2] for o in others)
        sdf = _segment_shape(starts, ends, cylinder_sdf, shape, exact, scene.clearance + radius).reshape(
            len(group), n
        )
        for k, (pair, other) in enumerate(zip(group, others, strict=True)):
            np.testing.assert_array_equal(fast[pair], sdf[k] - capsules[other][2], err_msg=str(pair))
            checked += 1
    assert checked == 18


def test_one_search_for_the_bone_parts_equals_one_search_per_part(scene):
    from puu_pin.collision.bone_pairs import _bone_parts
    from puu_pin.collision.segments import box_sdf, segment_convex_sdf

    pl = _random_placements(scene.design, 400, 3)
    names = tuple(a for a, b in scene.pairs if b == "bone")
    parts = _bone_parts(scene, pl, names)
    geom = scene.bone
    Rb, tb, centre, half = geom.bone.rotation, geom.bone.translation, geom.box_centre, geom.box_half
    L, dims = scene.design.leg_length, scene.dims
    lengths = {
        **{f"leg_{k}": L for k in (1, 2, 3)},
        **{f"leg_{k}_shaft": L - dims.shaft_cut for k in (1, 2, 3)},
        "drill_body": dims.body_length,
        "drill_bit": dims.drill_offset - dims.body_length,
    }
    searched = 0
    for name, (start, end, radius) in pl.segments(scene).items():
        if name not in parts:
            continue
        s_b, e_b = (start - tb) @ Rb, (end - tb) @ Rb
        # The reference: this part's own search where its sphere bound is near.
        reference = box_sdf(*(0.5 * (s_b + e_b) - centre).T, half) - 0.5 * lengths[name] - radius
        near = reference <= scene.clearance
        if near.any():
            reference[near] = (
                segment_convex_sdf(s_b[near] - centre, e_b[near] - centre, box_sdf, half) - radius
            )
            searched += int(near.sum())
        np.testing.assert_array_equal(parts[name].lower, reference, err_msg=name)
    assert searched > 100  # the search did run, on several parts


def test_imaging_surface_is_kept_per_bone_and_point(scene):
    import trimesh

    from puu_pin.analysis import STUDY_HOLE
    from puu_pin.analysis.drilling_plan import bone_surface

    entry = np.asarray(STUDY_HOLE[0], dtype=float)
    mesh = scene.bone.bone.mesh
    _, distance, face = trimesh.proximity.closest_point(mesh, entry[None, :])  # the reference
    first = bone_surface(scene, entry)
    # The study's entry lies on the surface (2e-10 m off it), where trimesh's inside test can
    # answer either way from run to run: the magnitude is checked here, the sign off the surface.
    assert abs(first[0]) == float(distance[0])
    np.testing.assert_array_equal(first[1], mesh.face_normals[face[0]])
    again = bone_surface(scene, entry.copy())
    assert again[1] is first[1] and not again[1].flags.writeable  # from the bone's cache
    above = entry + np.array([0.0, 0.0, 0.004])
    _, distance_above, _ = trimesh.proximity.closest_point(mesh, above[None, :])
    sign = -1.0 if mesh.contains(above[None, :])[0] else 1.0
    other = bone_surface(scene, above)
    assert other[0] == sign * float(distance_above[0]) and abs(other[0]) > 1e-4
