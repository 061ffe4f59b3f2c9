"""The description: URDF rendering, loading by Pinocchio and yourdfpy, closures sidecar, masses."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
import yaml
import yourdfpy
from pinocchio.robot_wrapper import RobotWrapper
from support import MOBILITIES, random_design

import puu_pin
from puu_pin.description import (
    ACTUATED_JOINTS,
    CLOSURES,
    CLOSURES_NAME,
    URDF_NAME,
    closures_document,
    link_masses,
    read_closures,
    render_urdf,
    write_description,
)

NON_FINITE = re.compile(r"(?<![\w.])[-+]?(?:nan|inf)(?!\w)", re.IGNORECASE)


def _designs() -> list[puu_pin.Design]:
    rng = np.random.default_rng(11)
    return [puu_pin.Design(mobility=m) for m in MOBILITIES] + [random_design(rng) for _ in range(6)]


DESIGNS = _designs()


@pytest.fixture(scope="module", params=range(len(DESIGNS)), ids=lambda k: f"design{k}")
def written(request, tmp_path_factory):
    design = DESIGNS[request.param]
    paths = write_description(design, tmp_path_factory.mktemp(f"d{request.param}"))
    return design, paths


def test_renders_without_non_finite_numbers(written):
    design, paths = written
    text = paths["urdf"].read_text()
    assert text == render_urdf(design)
    assert not NON_FINITE.search(text)
    root = ET.fromstring(text)
    joints = {j.get("name"): j for j in root.findall("joint")}
    assert [j.get("type") for name, j in joints.items() if name in ACTUATED_JOINTS] == ["prismatic"] * 3
    for link in ("base", "platform", "drill_tip", "slider_1", "leg_2", "yoke_3"):
        assert root.find(f"link[@name='{link}']") is not None
    # The joint layout decides the mobility (xacro comment; CONVENTIONS.md).
    prox_b = joints["proximal_1b"].find("axis").get("xyz")
    assert prox_b == ("0 0 1" if design.mobility == "2R1T" else "1 0 0")
    assert not root.findall(".//capsule")


def test_loads_in_pinocchio_and_yourdfpy(written):
    _, paths = written
    model, collision, visual = pin.buildModelsFromUrdf(str(paths["urdf"]))
    assert (model.nq, model.nv) == (15, 15)
    assert collision.ngeoms > 10 and visual.ngeoms >= collision.ngeoms
    wrapper = RobotWrapper.BuildFromURDF(str(paths["urdf"]))
    assert wrapper.model.nq == 15 and wrapper.collision_model.ngeoms == collision.ngeoms
    robot = yourdfpy.URDF.load(str(paths["urdf"]), load_meshes=False)
    assert len(robot.actuated_joint_names) == 15
    assert robot.base_link == "base"


def test_yourdfpy_and_pinocchio_kinematics_agree(written):
    _, paths = written
    model = pin.buildModelFromUrdf(str(paths["urdf"]))
    data = model.createData()
    robot = yourdfpy.URDF.load(str(paths["urdf"]), load_meshes=False)
    rng = np.random.default_rng(5)
    links = list(robot.link_map)
    assert len(links) == 24
    for _ in range(4):
        q = rng.uniform(-0.7, 0.7, model.nq)
        # yourdfpy orders its configuration by actuated_joint_names; map from Pinocchio's q.
        cfg = np.array([q[model.joints[model.getJointId(name)].idx_q] for name in robot.actuated_joint_names])
        robot.update_cfg(cfg)
        pin.framesForwardKinematics(model, data, q)
        for link in links:
            expected = robot.get_transform(link)
            placement = data.oMf[model.getFrameId(link, pin.FrameType.BODY)]
            np.testing.assert_allclose(placement.homogeneous, expected, rtol=0, atol=1e-12, err_msg=link)


def test_closure_sidecar_round_trips(written):
    design, paths = written
    assert paths["closures"].name == CLOSURES_NAME and paths["urdf"].name == URDF_NAME
    assert read_closures(paths["closures"]) == list(CLOSURES)
    content = yaml.safe_load(paths["closures"].read_text())
    assert content == closures_document(design)
    assert content["name_mot"] == list(ACTUATED_JOINTS)
    assert content["type"] == ["6d", "6d"]
    assert content["puu_pin"]["urdf"] == URDF_NAME
    assert content["puu_pin"]["base_radius_m"] == pytest.approx(design.R, rel=1e-15)
    assert puu_pin.Design.from_params(**content["puu_pin"]["design"]) == design
    model = pin.buildModelFromUrdf(str(paths["urdf"]))
    for frame1, frame2 in content["closed_loop"]:
        assert model.existFrame(frame1) and model.existFrame(frame2)


def test_urdf_masses_equal_model_masses(written):
    design, paths = written
    text = paths["urdf"].read_text()
    masses = link_masses(text)
    robot = yourdfpy.URDF.load(str(paths["urdf"]), load_meshes=False)
    for name, link in robot.link_map.items():
        expected = link.inertial.mass if link.inertial is not None else 0.0
        assert masses[name] == pytest.approx(expected, rel=1e-15)
    model = puu_pin.load(design).model
    per_joint = np.zeros(model.njoints)
    for frame in model.frames:
        if frame.type == pin.FrameType.BODY:
            per_joint[frame.parentJoint] += masses[frame.name]
    for j in range(model.njoints):
        assert model.inertias[j].mass == pytest.approx(per_joint[j], rel=1e-13, abs=1e-15)
    assert sum(masses.values()) == pytest.approx(sum(i.mass for i in model.inertias), rel=1e-13)
    assert masses["drill_body"] == design.drill_mass


def test_read_closures_of_a_plain_example_parallel_robots_file(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text("closed_loop: [[a1, b1]]\ntype: [6D]\nname_mot: [m1]\njoint_name: []\njoint_type: []\n")
    closures = read_closures(path)
    assert [(c.frame1, c.frame2, c.type) for c in closures] == [("a1", "b1", "6d")]
