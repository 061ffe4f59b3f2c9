"""The collision scene: the pair list, the exclusions, the bone checks and the conservative bounds."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import trimesh

import puu_pin
from puu_pin.collision.bone import Bone, BoneError, load_bone
from puu_pin.collision.bone_model import signed_bone_distance
from puu_pin.collision.parts import EXCLUDED, PAIRS
from puu_pin.collision.reference import geometry_model
from puu_pin.collision.scene import build_scene
from puu_pin.collision.sliders import slider_pose
from puu_pin.kinematics import inverse as ik
from puu_pin.kinematics.jacobians import full_pose
from puu_pin.kinematics.manifold import configuration_from_pose


@pytest.fixture(scope="module")
def robot():
    return puu_pin.load()


@pytest.fixture(scope="module")
def scene(robot):
    return build_scene(robot.design, load_bone())


def random_poses(design, rng, n):
    c = np.stack(
        [
            rng.uniform(-0.6, 0.6, n),
            rng.uniform(-0.6, 0.6, n),
            rng.uniform(design.home_height - design.stroke, design.home_height + design.stroke, n),
        ],
        1,
    )
    result = ik.solve(design, check_limits=True, alpha=c[:, 0], beta=c[:, 1], z=c[:, 2])
    return c[result.ok], result.d[result.ok]


def test_pair_list(scene):
    assert len(PAIRS) == 42 and len(set(PAIRS)) == 42
    assert scene.pairs == PAIRS
    issue = {
        ("drill_body", "bone"),
        ("drill_bit", "bone"),
        ("platform", "bone"),
        *{(f"leg_{k}", "bone") for k in (1, 2, 3)},
        *{(f"slider_{k}", "bone") for k in (1, 2, 3)},
        ("leg_1", "leg_2"),
        ("leg_1", "leg_3"),
        ("leg_2", "leg_3"),
    }
    assert issue <= set(PAIRS)
    for pair in EXCLUDED:
        assert pair not in PAIRS and pair[::-1] not in PAIRS
    assert scene.index("leg_1-leg_2") == PAIRS.index(("leg_1", "leg_2"))
    with pytest.raises(KeyError, match=r"no pair 'leg_1-moon'"):
        scene.index("leg_1-moon")
    no_bone = build_scene(scene.design)
    assert all(b != "bone" for _, b in no_bone.pairs) and len(no_bone.pairs) == 33


def test_excluded_pairs_always_touch(robot, scene):
    """Each exclusion is justified: at random reachable poses those shapes overlap (coal, via Pinocchio)."""
    gm = geometry_model(robot.mechanism, scene)
    gm.removeAllCollisionPairs()
    pairs = [p for p in EXCLUDED if p != ("drill_bit", "drill_body")] + [("drill_bit", "drill_body")]
    for a, b in pairs:
        gm.addCollisionPair(pin.CollisionPair(gm.getGeometryId(a), gm.getGeometryId(b)))
    gd = pin.GeometryData(gm)
    coords, d = random_poses(robot.design, np.random.default_rng(5), 400)
    q = configuration_from_pose(robot.mechanism, full_pose(robot.design, coords[:40]), d[:40])
    for qk in q:
        pin.computeDistances(robot.model, robot.data, gm, gd, qk)
        values = np.array([r.min_distance for r in gd.distanceResults])
        assert np.all(values <= 1e-9), dict(zip(pairs, values, strict=True))


def test_geometry_model_places_the_scene_shapes(robot, scene):
    gm = geometry_model(robot.mechanism, scene)
    assert len(gm.collisionPairs) == len(scene.pairs)
    gd = pin.GeometryData(gm)
    pin.updateGeometryPlacements(robot.model, robot.data, gm, gd, robot.neutral())
    design = robot.design
    leg = gd.oMg[gm.getGeometryId("leg_1")]
    middle = [(design.R + design.r) / 2, 0, design.home_height / 2]
    np.testing.assert_allclose(leg.translation, middle, atol=1e-12)
    bit = gd.oMg[gm.getGeometryId("drill_bit")]
    mid = design.home_height - design.drill_body_length - design.bit_length / 2
    np.testing.assert_allclose(bit.translation, [0, 0, mid], atol=1e-12)
    np.testing.assert_allclose(bit.rotation[:, 2], [0, 0, -1], atol=1e-12)


def test_bone_through_the_base_is_refused(robot):
    with pytest.raises(BoneError, match=r"through the base: (rail|base_beam)_[123] intersects the bone"):
        build_scene(robot.design, load_bone(pose=(0, 0, -0.075, 0, 0, 0)))
    # A bone swallowing a rail entirely: the rail lies inside the volume, no surface contact.
    block = trimesh.creation.box(extents=[0.05, 0.05, 0.4])
    bone = Bone(mesh=block, rotation=np.eye(3), translation=np.array([robot.design.R, 0.0, 0.0]))
    with pytest.raises(BoneError, match=r"rail_1 lies inside the bone"):
        build_scene(robot.design, bone)
    with pytest.raises(ValueError, match=r"clearance must be a finite distance >= 0 m; got -0.001"):
        build_scene(robot.design, clearance=-0.001)


def test_default_bone_is_clear_of_the_base_and_reached_by_the_drill(robot, scene):
    """The documented default placement: the drill tip at home is above the bone, and below the shaft top
    within the stroke."""
    design = robot.design
    top = scene.bone.bone.world_mesh().bounds[1, 2]
    tip_home = design.home_height - design.drill_offset
    assert tip_home > top
    assert tip_home - design.stroke < top - 0.02  # at least 20 mm of feed into the bone at zero tilt


def test_distance_grid_bounds_hold(scene):
    grid = scene.bone.grid
    mesh = scene.bone.bone.mesh
    rng = np.random.default_rng(6)
    lo, hi = mesh.bounds
    points = rng.uniform(lo - 0.01, hi + 0.01, (1500, 3))
    _, dist, _ = trimesh.proximity.closest_point(mesh, points)
    signed = np.where(mesh.contains(points), -dist, dist)
    lower, upper = grid.bounds(points)
    assert np.all(lower <= signed + 1e-12) and np.all(signed <= upper + 1e-12)
    inside = np.isfinite(upper)
    # The bounds are useful: within the slack of the truth where the grid covers the point.
    assert np.all(upper[inside] - lower[inside] <= 2 * grid.slack + 1e-6)
    assert np.median((signed - lower)[inside]) < 1.5 * grid.slack


def test_slider_table_bounds_hold(scene):
    table = scene.slider_table
    geometry = scene.bone
    rng = np.random.default_rng(7)
    import coal

    box = coal.Box(*(2 * scene.dims.slider_half_extents))
    for leg in range(3):
        d = rng.uniform(-scene.design.stroke, scene.design.stroke, 30)
        truth = np.array([signed_bone_distance(geometry, box, *slider_pose(scene.dims, leg, x)) for x in d])
        lower, upper = table.bounds(leg, d)
        assert np.all(lower <= truth + 1e-12) and np.all(truth <= upper + 1e-12)
