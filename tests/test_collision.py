"""Tests of the collision queries: every fast path against coal / Pinocchio on seeded random poses."""

from __future__ import annotations

import math

import coal
import numpy as np
import pinocchio as pin
import pytest
import trimesh

import puu_pin
from puu_pin.collision.bone import Bone, load_bone
from puu_pin.collision.drill_line import DrillLine
from puu_pin.collision.moving_parts import placements
from puu_pin.collision.queries import evaluate
from puu_pin.collision.reference import geometry_model
from puu_pin.collision.scene import build_scene
from puu_pin.collision.segments import (
    box_sdf,
    cylinder_sdf,
    frame_z_along,
    segment_convex_sdf,
    segment_segment_distance,
)
from puu_pin.kinematics import inverse as ik
from puu_pin.kinematics.jacobians import full_pose
from puu_pin.kinematics.manifold import configuration_from_pose


@pytest.fixture(scope="module")
def robot():
    return puu_pin.load()


@pytest.fixture(scope="module")
def scene(robot):
    return build_scene(robot.design, load_bone())


def random_poses(design, rng, n, check_limits=True):
    c = np.stack(
        [
            rng.uniform(-0.7, 0.7, n),
            rng.uniform(-0.7, 0.7, n),
            rng.uniform(design.home_height - design.stroke, design.home_height + design.stroke, n),
        ],
        1,
    )
    result = ik.solve(design, check_limits=check_limits, alpha=c[:, 0], beta=c[:, 1], z=c[:, 2])
    return c[result.ok], result.d[result.ok]


def tight_request():
    request = coal.DistanceRequest()
    request.gjk_tolerance = 1e-10
    request.epa_tolerance = 1e-10
    return request


def capsule_tf(p, q):
    rot = frame_z_along((q - p)[None])[0]
    return coal.Transform3s(rot, 0.5 * (p + q))


def test_segment_segment_against_coal_capsules():
    rng = np.random.default_rng(10)
    n = 300
    p1, q1, p2, q2 = (rng.normal(0, 0.05, (n, 3)) for _ in range(4))
    # A third of the cases parallel, a few collinear-overlapping and crossing.
    q2[:100] = p2[:100] + (q1[:100] - p1[:100]) * rng.uniform(-2, 2, (100, 1))
    p2[100:110] = p1[100:110] + 0.3 * (q1[100:110] - p1[100:110])
    q2[100:110] = p1[100:110] + 1.7 * (q1[100:110] - p1[100:110])
    ours = segment_segment_distance(p1, q1, p2, q2)
    request, result = tight_request(), coal.DistanceResult()
    ref = []
    for k in range(n):
        a = coal.Capsule(0.0, float(np.linalg.norm(q1[k] - p1[k])))
        b = coal.Capsule(0.0, float(np.linalg.norm(q2[k] - p2[k])))
        result.clear()
        ref.append(coal.distance(a, capsule_tf(p1[k], q1[k]), b, capsule_tf(p2[k], q2[k]), request, result))
    ref = np.maximum(np.array(ref), 0.0)
    np.testing.assert_allclose(ours, ref, atol=1e-9)
    # Brute force on the parameter square for a few.
    t = np.linspace(0, 1, 401)
    for k in range(5):
        a = p1[k] + t[:, None] * (q1[k] - p1[k])
        b = p2[k] + t[:, None] * (q2[k] - p2[k])
        brute = np.min(np.linalg.norm(a[:, None] - b[None], axis=2))
        assert ours[k] <= brute + 1e-15 and brute - ours[k] < 2e-4 * np.linalg.norm(q1[k] - p1[k])


@pytest.mark.parametrize("kind", ["box", "cylinder"])
def test_segment_against_convex_sdf_matches_coal(kind):
    rng = np.random.default_rng(11 if kind == "box" else 12)
    n = 300
    if kind == "box":
        half = np.array([0.03, 0.01, 0.005])
        shape_fn, shape, target = box_sdf, half, coal.Box(*(2 * half))
    else:
        shape = (0.05, 0.004)
        shape_fn, target = cylinder_sdf, coal.Cylinder(0.05, 0.008)
    p = rng.normal(0, 0.03, (n, 3))
    q = p + rng.normal(0, 0.04, (n, 3))
    radius = 0.003
    ours = segment_convex_sdf(p, q, shape_fn, shape) - radius
    request, result = tight_request(), coal.DistanceResult()
    ref = np.empty(n)
    for k in range(n):
        result.clear()
        capsule = coal.Capsule(radius, float(np.linalg.norm(q[k] - p[k])))
        ref[k] = coal.distance(capsule, capsule_tf(p[k], q[k]), target, coal.Transform3s(), request, result)
    apart = ref > 0
    assert apart.sum() > 100 and (~apart).sum() > 10
    np.testing.assert_allclose(ours[apart], ref[apart], atol=1e-8)
    assert np.all(ours[~apart] <= 0.0)
    # Overlapping: ours is minus the deepest axis penetration, never deeper than coal's EPA depth.
    assert np.all(ours[~apart] >= ref[~apart] - 1e-8)


def test_placements_match_pinocchio_geometry(robot, scene):
    design = robot.design
    coords, d = random_poses(design, np.random.default_rng(13), 200)
    coords, d = coords[:30], d[:30]
    pl = placements(design, coords, d)
    gm = geometry_model(robot.mechanism, scene)
    gd = pin.GeometryData(gm)
    q = configuration_from_pose(robot.mechanism, full_pose(design, coords), d)
    seg = pl.segments(scene)
    for k in range(len(q)):
        pin.updateGeometryPlacements(robot.model, robot.data, gm, gd, q[k])
        for name in ("leg_1", "leg_2", "leg_3", "leg_2_shaft", "drill_body", "drill_bit"):
            placement = gd.oMg[gm.getGeometryId(name)]
            start, end, _ = seg[name]
            np.testing.assert_allclose(placement.translation, 0.5 * (start[k] + end[k]), atol=1e-12)
            axis = (end[k] - start[k]) / np.linalg.norm(end[k] - start[k])
            np.testing.assert_allclose(placement.rotation[:, 2], axis, atol=1e-12)
        platform = gd.oMg[gm.getGeometryId("platform")]
        np.testing.assert_allclose(platform.translation, pl.p[k], atol=1e-12)
        np.testing.assert_allclose(platform.rotation, pl.rot[k], atol=1e-12)
        for i in range(3):
            slider = gd.oMg[gm.getGeometryId(f"slider_{i + 1}")]
            np.testing.assert_allclose(slider.translation, pl.b[k, i], atol=1e-12)


def reference_distances(robot, scene, coords, d):
    gm = geometry_model(robot.mechanism, scene)
    gd = pin.GeometryData(gm)
    for request in gd.distanceRequests:
        request.gjk_tolerance = 1e-10
    q = configuration_from_pose(robot.mechanism, full_pose(robot.design, coords), d)
    out = np.empty((len(q), len(scene.pairs)))
    for k in range(len(q)):
        pin.computeDistances(robot.model, robot.data, gm, gd, q[k])
        out[k] = [r.min_distance for r in gd.distanceResults]
    return out


def test_distances_match_pin_compute_distances(robot, scene):
    coords, d = random_poses(robot.design, np.random.default_rng(14), 1000, check_limits=False)
    coords, d = coords[:300], d[:300]
    ours = evaluate(scene, coords, d, exact=True).distances.distance
    ref = reference_distances(robot, scene, coords, d)
    apart = ref > 1e-9
    np.testing.assert_allclose(ours[apart], ref[apart], atol=2e-8)
    assert np.array_equal(ours <= 0.0, ref <= 0.0)
    touching = np.sum(ref <= 0.0, axis=0)
    assert touching.sum() >= 8 and np.count_nonzero(touching) >= 3  # collisions of several pairs


def test_fast_verdict_equals_exact_verdict(robot, scene):
    coords, d = random_poses(robot.design, np.random.default_rng(15), 6000)
    fast = evaluate(scene, coords, d, exact=False)
    exact = evaluate(scene, coords, d, exact=True)
    assert np.array_equal(fast.colliding, exact.colliding)
    assert fast.colliding.sum() > 50
    # Where the fast path kept a bound it is on the right side of the clearance.
    kept = ~fast.distances.exact & fast.valid[:, None]
    assert kept.any()
    x, e = fast.distances.distance[kept], exact.distances.distance[kept]
    assert np.all((x > 0) == (e > 0))
    assert np.all(x[x > 0] <= e[x > 0] + 1e-9)


def test_clearance_turns_near_misses_into_collisions(robot):
    bone = load_bone()
    tight = build_scene(robot.design, bone)
    loose = build_scene(robot.design, bone, clearance=0.003)
    coords, d = random_poses(robot.design, np.random.default_rng(16), 3000)
    a = evaluate(tight, coords, d, exact=False)
    b = evaluate(loose, coords, d, exact=False)
    exact = evaluate(tight, coords, d, exact=True).distances.distance
    np.testing.assert_array_equal(b.colliding, exact <= 0.003)
    assert b.colliding.sum() > a.colliding.sum()


def test_part_fully_inside_the_bone_is_a_collision(robot):
    """A BVH alone reports a part inside the bone at positive distance; the scene's value is negative."""
    design = robot.design
    # A disk of bone around the home platform (clear of the rails: radius 55 mm < R - rail radius).
    disk = trimesh.creation.cylinder(radius=0.055, height=0.02, sections=64)
    bone = Bone(mesh=disk, rotation=np.eye(3), translation=np.array([0.0, 0.0, design.home_height]))
    scene = build_scene(design, bone)
    coords = np.array([[0.0, 0.0, design.home_height]])
    ours = evaluate(scene, coords, exact=True).distances["platform-bone"][0]
    ref = reference_distances(robot, scene, coords, np.zeros((1, 3)))[0, scene.index("platform-bone")]
    assert ref > 0.004  # the BVH: 5 mm to the rim, 6 mm to the faces
    assert ours == pytest.approx(-ref)
    fast = evaluate(scene, coords, exact=False)
    assert "platform-bone" in fast[0]


def test_robot_collisions_and_distances_api(robot):
    d = np.array([[0.0, 0.0, 0.0], [-0.04, -0.04, -0.04], [0.05, 0.05, 0.05]])
    result = robot.collisions(d)
    assert result.valid.all()
    assert result[0] == []
    # 90 mm feed: the tip at z = -0.0742 m is 29 mm into the mid-shaft (top at -0.045 m).
    assert result[1] == ["drill_bit-bone"]  # the body's end stays 11 mm above the shaft top
    assert result.first[1] == result.pairs.index("drill_bit-bone") and result.first[0] == -1
    dist = robot.distances(d)
    assert dist["drill_bit-bone"][0] == pytest.approx(design_gap(robot), abs=2e-4)
    assert np.all(dist.distance[2] > 0)
    one = robot.collisions(np.zeros(3))
    assert len(one) == 1 and one[0] == []
    with pytest.raises(ValueError, match=r"d must have shape \(3,\) or \(N, 3\)"):
        robot.collisions(np.zeros(4))


def design_gap(robot):
    # Tip at home above the top of the shaft under it (shaft radius 10 mm, axis at -55 mm).
    return robot.design.home_height - robot.design.drill_offset - (-0.045)


def test_bit_in_its_planned_hole_is_drilling(robot):
    design = robot.design
    scene = build_scene(design, load_bone())
    z = np.array([0.045, 0.040, 0.030])  # tip 10, 15 and 25 mm below the shaft top
    coords = np.stack([np.zeros(3), np.zeros(3), z], 1)
    line = DrillLine(entry=np.array([0.0, 0.0, -0.045]), direction=np.array([0.0, 0.0, -1.0]), depth=0.02)
    plain = evaluate(scene, coords, exact=False)
    assert all("drill_bit-bone" in plain[k] for k in range(3))
    drilled = evaluate(scene, coords, exact=False, drill=line)
    assert drilled.drilling.tolist() == [True, True, False]  # the last one is 5 mm past the depth
    assert drilled[0] == [] and drilled[1] == [] and drilled[2] == ["drill_bit-bone"]
    off = DrillLine(entry=np.array([0.001, 0.0, -0.045]), direction=np.array([0.0, 0.0, -1.0]), depth=0.02)
    assert not evaluate(scene, coords, exact=False, drill=off).drilling.any()
    # A tilted bit is not on a vertical line.
    tilted = evaluate(scene, np.array([[math.radians(3), 0.0, 0.045]]), exact=False, drill=line)
    assert not tilted.drilling[0] and "drill_bit-bone" in tilted[0]


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
def test_random_designs_match_pinocchio(mobility):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from support import random_design

    rng = np.random.default_rng(21 if mobility == "2R1T" else 22)
    design = random_design(rng, mobility)
    robot = puu_pin.load(design)
    scene = build_scene(design)  # robot pairs only: the default bone may not clear another base
    if mobility == "2R1T":
        coords, d = random_poses(design, rng, 800, check_limits=False)
    else:
        n = 800
        c = np.column_stack(
            [
                rng.uniform(-0.5, 0.5, (n, 2)) * design.leg_length,
                rng.uniform(design.home_height - design.stroke, design.home_height + design.stroke, n),
            ]
        )
        result = ik.solve(design, check_limits=False, x=c[:, 0], y=c[:, 1], z=c[:, 2])
        coords, d = c[result.ok], result.d[result.ok]
    coords, d = coords[:120], d[:120]
    ours = evaluate(scene, coords, d, exact=True).distances.distance
    ref = reference_distances(robot, scene, coords, d)
    apart = ref > 1e-9
    np.testing.assert_allclose(ours[apart], ref[apart], atol=2e-8)
    assert np.array_equal(ours <= 0.0, ref <= 0.0)
