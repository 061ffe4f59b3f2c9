"""Tests of puu_pin.collision.bone: the procedural femur, mesh files in mm and m, poses, every bad input."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import trimesh

from puu_pin.collision.bone import (
    DEFAULT_POSE,
    BoneError,
    FemurShape,
    femur_mesh,
    load_bone,
    load_mesh,
    parse_pose,
    rotation_rpy,
)


def test_procedural_femur_is_a_closed_volume_of_the_stated_size():
    shape = FemurShape()
    mesh = femur_mesh(shape)
    assert mesh.is_watertight and mesh.is_winding_consistent
    lo, hi = mesh.bounds
    # Along the shaft: the shaft, the condyles past its distal end and the head past its proximal end.
    assert hi[0] == pytest.approx(shape.shaft_length / 2 + 1.3 * shape.condyle_radius, abs=2e-4)
    assert lo[0] < -shape.shaft_length / 2 - shape.head_radius / 2
    # Across: the condyles (spacing + 2 radii) are the widest part at the distal end.
    assert hi[2] - lo[2] == pytest.approx(2 * shape.distal_radius, abs=1e-3)
    # Mid-shaft cross-section is the shaft radius (polygon of `sections` sides inscribed).
    section = mesh.section(plane_origin=[0, 0, 0], plane_normal=[1, 0, 0])
    radius = np.linalg.norm(section.vertices[:, 1:], axis=1)
    assert radius.max() == pytest.approx(shape.shaft_radius, rel=1e-6)
    assert radius.min() > shape.shaft_radius * math.cos(math.pi / shape.sections) - 1e-9
    # The volume lies between the shaft cylinder alone and its bounding box.
    assert math.pi * shape.shaft_radius**2 * shape.shaft_length < mesh.volume < np.prod(hi - lo)
    assert mesh.contains([[0.0, 0.0, 0.0]])[0] and not mesh.contains([[0.0, 0.0, 0.02]])[0]


def test_femur_mesh_returns_independent_copies():
    a = femur_mesh()
    a.apply_translation([1.0, 0.0, 0.0])
    b = femur_mesh()
    assert b.bounds[0][0] < 0.0


def test_rotation_rpy_matches_pinocchio():
    rng = np.random.default_rng(3)
    for _ in range(20):
        rpy = rng.uniform(-math.pi, math.pi, 3)
        np.testing.assert_allclose(rotation_rpy(*rpy), pin.rpy.rpyToMatrix(*rpy), atol=1e-14)


def test_pose_and_frames_round_trip():
    rng = np.random.default_rng(4)
    pose = (*rng.uniform(-0.1, 0.1, 3), *rng.uniform(-math.pi, math.pi, 3))
    bone = load_bone(pose=pose)
    pts = rng.uniform(-0.05, 0.05, (50, 3))
    np.testing.assert_allclose(bone.to_bone(bone.to_world(pts)), pts, atol=1e-15)
    np.testing.assert_allclose(bone.world_mesh().vertices, bone.to_world(bone.mesh.vertices), atol=1e-15)
    # contains() works in world coordinates.
    centre_world = bone.to_world(np.zeros(3))
    assert bone.contains(centre_world[None])[0]
    assert not bone.contains((centre_world + 0.2)[None])[0]


def test_default_pose_and_string_pose():
    bone = load_bone()
    rot, pos = parse_pose(DEFAULT_POSE)
    np.testing.assert_allclose(bone.rotation, rot)
    np.testing.assert_allclose(bone.translation, pos)
    rot2, pos2 = parse_pose("0.01, -0.02, 0.03, 0.1, 0.2, 0.3")
    np.testing.assert_allclose(pos2, [0.01, -0.02, 0.03])
    np.testing.assert_allclose(rot2, rotation_rpy(0.1, 0.2, 0.3))


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj"])
def test_mesh_files_in_mm_load_in_metres(tmp_path, suffix):
    mesh = femur_mesh(FemurShape(sections=16))
    path = tmp_path / f"bone{suffix}"
    scaled = mesh.copy()
    scaled.apply_scale(1000.0)
    scaled.export(path)
    loaded = load_mesh(path, units="mm")
    assert loaded.is_watertight
    assert loaded.volume == pytest.approx(mesh.volume, rel=1e-5)
    np.testing.assert_allclose(loaded.bounds, mesh.bounds, atol=1e-6)
    in_m = load_mesh(path, units="m")
    assert in_m.volume == pytest.approx(mesh.volume * 1e9, rel=1e-5)


def test_user_bone_keeps_its_frame_unless_posed(tmp_path):
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=[0.02, 0.03, 0.04]).export(path)
    bone = load_bone(path)
    np.testing.assert_allclose(bone.translation, 0.0)
    bone = load_bone(path, pose="0,0,-0.1,0,0,0")
    assert bone.source == str(path)
    np.testing.assert_allclose(bone.world_mesh().bounds[:, 2], [-0.12, -0.08], atol=1e-12)


def test_bad_unit(tmp_path):
    with pytest.raises(BoneError, match=r"units 'cm'.*one of m, mm"):
        load_mesh(tmp_path / "x.stl", units="cm")
    with pytest.raises(BoneError, match=r"units"):
        load_bone(units="inch")


def test_missing_file(tmp_path):
    with pytest.raises(BoneError, match=r"no file at this path"):
        load_mesh(tmp_path / "nothing.stl")


def test_wrong_suffix(tmp_path):
    path = tmp_path / "bone.step"
    path.write_text("solid")
    with pytest.raises(BoneError, match=r"ending in \.stl, \.obj, \.ply"):
        load_mesh(path)


def test_empty_file(tmp_path):
    path = tmp_path / "empty.stl"
    path.write_bytes(b"")
    with pytest.raises(BoneError, match=r"0 bytes"):
        load_mesh(path)


def test_file_without_triangles(tmp_path):
    path = tmp_path / "nothing.obj"
    path.write_text("# an OBJ with a comment and no geometry\n")
    with pytest.raises(BoneError, match=r"mesh .*nothing.obj"):
        load_mesh(path)


def test_unreadable_file(tmp_path):
    path = tmp_path / "garbage.ply"
    path.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99999\nend_header\n\x00\x01")
    with pytest.raises(BoneError, match=r"garbage.ply"):
        load_mesh(path)


def test_non_manifold_mesh(tmp_path):
    box = trimesh.creation.box(extents=[0.01, 0.01, 0.01])
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-2], process=False)
    path = tmp_path / "open.stl"
    open_box.export(path)
    with pytest.raises(BoneError, match=r"watertight.*edges used by one face only"):
        load_mesh(path)


@pytest.mark.parametrize("pose", ["1,2,3", "a,b,c,d,e,f", (0, 0, 0, 0, 0, float("nan")), None])
def test_bad_pose(pose):
    with pytest.raises(BoneError, match=r"pose"):
        parse_pose(pose)
