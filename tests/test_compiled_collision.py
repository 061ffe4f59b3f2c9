"""The compiled collision kernels and the cheaper broad-phase steps against the routes they replace.

Each fast path must give the same bits as its reference: the golden search and the grid lookup
against their numpy routes (kept in the library for other SDFs and non-finite rows), the written
out frame against ``np.cross``, and the base check of a placed bone against coal and the inside
test on every shape.
"""

from __future__ import annotations

import dataclasses

import coal
import numpy as np
import pinocchio as pin
import pytest

from puu_pin import Design
from puu_pin.collision import BoneError, build_scene, load_bone, place_bone
from puu_pin.collision.scene import base_shapes
from puu_pin.collision.segments import box_sdf, cylinder_sdf, frame_z_along, golden_search, segment_convex_sdf


def _segments(rng, n, scale=0.1):
    p0 = rng.normal(size=(n, 3)) * scale
    p1 = rng.normal(size=(n, 3)) * scale
    p1[: n // 10] = p0[: n // 10]  # zero-length segments
    p1[n // 10 : n // 5, :2] = p0[n // 10 : n // 5, :2]  # axis-parallel ones
    return p0, p1


@pytest.mark.parametrize("n", [1, 3, 257, 20_000])
def test_golden_search_box_and_cylinder_are_the_numpy_route_bit_for_bit(n):
    rng = np.random.default_rng(n)
    p0, p1 = _segments(rng, n)
    half = np.array([0.03, 0.01, 0.02])
    np.testing.assert_array_equal(
        segment_convex_sdf(p0, p1, box_sdf, half), golden_search(p0, p1, box_sdf, half)
    )
    for shape in [(0.02, 0.01), (rng.uniform(0.005, 0.05, n), rng.uniform(0.001, 0.04, n))]:
        np.testing.assert_array_equal(
            segment_convex_sdf(p0, p1, cylinder_sdf, shape), golden_search(p0, p1, cylinder_sdf, shape)
        )


def test_golden_search_non_finite_rows_take_the_numpy_route():
    rng = np.random.default_rng(2)
    p0, p1 = _segments(rng, 50)
    p0[3] = np.nan
    p1[7, 1] = np.inf
    p0[9, 2] = -np.inf
    half = np.array([0.03, 0.01, 0.02])
    with np.errstate(invalid="ignore"):
        fast = segment_convex_sdf(p0, p1, box_sdf, half)
        slow = golden_search(p0, p1, box_sdf, half)
        np.testing.assert_array_equal(fast, slow)
        assert np.isnan(fast[3])
        shape = (np.full(50, 0.02), np.full(50, 0.01))
        np.testing.assert_array_equal(
            segment_convex_sdf(p0, p1, cylinder_sdf, shape), golden_search(p0, p1, cylinder_sdf, shape)
        )
    assert segment_convex_sdf(np.zeros((0, 3)), np.zeros((0, 3)), box_sdf, half).shape == (0,)


def test_golden_search_finds_the_minimum_of_a_box():
    """Independent of both routes: a segment crossing a face at a known depth."""
    half = np.array([0.03, 0.01, 0.02])
    p0 = np.array([[-0.1, 0.0, 0.05], [-0.1, 0.0, 0.0]])
    p1 = np.array([[0.1, 0.0, 0.05], [0.1, 0.0, 0.0]])
    np.testing.assert_allclose(segment_convex_sdf(p0, p1, box_sdf, half), [0.03, -0.01], atol=1e-12)


def _grid():
    from puu_pin.collision import bone_geometry

    return bone_geometry(load_bone()).grid


@pytest.mark.parametrize("rows, k", [(1, 1), (7, 70), (300, 100), (2000, 8)])
def test_grid_part_bounds_are_the_numpy_route_bit_for_bit(rows, k):
    grid = _grid()
    rng = np.random.default_rng(rows + k)
    points = rng.uniform(grid.box_lo - 0.03, grid.box_hi + 0.03, size=(rows, k, 3))
    for interior in [rng.random(k) < 0.7, np.zeros(k, dtype=bool), np.ones(k, dtype=bool)]:
        fast = grid.part_bounds(points, interior)
        lower, upper = grid.bounds(points)
        np.testing.assert_array_equal(fast[0], lower.min(axis=1))
        expected = upper[:, interior].min(axis=1) if interior.any() else np.full(rows, np.inf)
        np.testing.assert_array_equal(fast[1], expected)


def test_grid_part_bounds_far_and_non_finite_points():
    grid = _grid()
    rng = np.random.default_rng(4)
    points = rng.uniform(grid.box_lo, grid.box_hi, size=(20, 5, 3))
    points[1, 0] = [1e300, 0.0, 0.0]  # an index no int64 holds: off the grid, as numpy says
    points[2, 3] = [-1e18, 0.0, 0.0]
    points[3, 1, 2] = np.nan
    points[4, 4, 0] = np.inf
    interior = np.array([True, False, True, True, False])
    with np.errstate(invalid="ignore", over="ignore"):
        fast = grid.part_bounds(points, interior)
        lower, upper = grid.bounds(points)
    np.testing.assert_array_equal(fast[0], lower.min(axis=1))
    np.testing.assert_array_equal(fast[1], upper[:, interior].min(axis=1))
    assert np.isnan(fast[0][3]) and np.isfinite(fast[0][1])


def test_frame_z_along_is_np_cross_bit_for_bit():
    rng = np.random.default_rng(6)
    direction = rng.normal(size=(50_000, 3))
    # The axes, both helpers, and the switch |z_x| = 0.9.
    special = [[1, 0, 0], [0, 0, 1], [0, 1, 0], [-1, 0, 0], [0, 0, -1], [0.9, 0.1, 0], [0, -1, 0]]
    direction[:8] = [*special, [0.9, 0.0, np.sqrt(1 - 0.81)]]
    z = direction / np.linalg.norm(direction, axis=1, keepdims=True)
    helper = np.where(np.abs(z[:, 0:1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    reference = np.stack([x, np.cross(z, x), z], axis=2)
    fast = frame_z_along(direction)
    np.testing.assert_array_equal(fast, reference)
    np.testing.assert_array_equal(np.signbit(fast), np.signbit(reference))
    gram = np.einsum("nji,njk->nik", fast, fast)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(3), gram.shape), atol=1e-15)


def _base_verdict_reference(scene, rotation, translation) -> bool:
    """Clear of the base with the bone at (rotation, translation): coal and the inside test on
    every base shape, with no shortcut."""
    bone = dataclasses.replace(scene.bone.bone, rotation=rotation, translation=translation)
    tf = coal.Transform3s(rotation, translation)
    for shape, placement in base_shapes(scene.dims).values():
        distance = coal.distance(
            shape,
            coal.Transform3s(placement.rotation, placement.translation),
            scene.bone.bvh,
            tf,
            coal.DistanceRequest(),
            coal.DistanceResult(),
        )
        if distance <= 0.0 or bone.contains(placement.translation[None, :])[0]:
            return False
    return True


def test_placed_bone_base_check_agrees_with_coal_on_every_shape():
    """Random bone placements near and through the base: place_bone refuses exactly those the
    full check refuses (the grid shortcut skips only shapes it proves clear)."""
    scene = build_scene(Design(), load_bone())
    rng = np.random.default_rng(8)
    bone = scene.bone.bone
    outcomes = {True: 0, False: 0}
    for _ in range(150):
        rotation = pin.exp3(rng.normal(size=3) * 0.3) @ bone.rotation
        translation = bone.translation + rng.uniform([-0.06, -0.06, -0.09], [0.06, 0.06, 0.04])
        try:
            place_bone(scene, rotation, translation, tabulate=False)
            verdict = True
        except BoneError:
            verdict = False
        assert verdict == _base_verdict_reference(scene, rotation, translation)
        outcomes[verdict] += 1
    assert outcomes[True] > 20 and outcomes[False] > 20  # both sides exercised
