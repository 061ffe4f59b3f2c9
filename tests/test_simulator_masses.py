"""Every simulator weighs the rendered URDF the same: every link has an explicit inertial."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pinocchio as pin
import pybullet
import pytest
import yourdfpy

import puu_pin
from puu_pin.description import write_description, write_mjcf

TOTAL_MASS = 0.62989
"""Mass of the paper's design [kg]: sliders, legs, U-joint parts, platform, drill body and bit."""

FRAME_LINKS = ("base", "platform_anchor_2", "platform_anchor_3", "leg_2_tip", "leg_3_tip", "drill_tip")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    out = tmp_path_factory.mktemp("masses")
    paths = write_description(puu_pin.Design(), out)
    paths["mjcf"] = write_mjcf(puu_pin.Design(), out)
    return paths


def test_every_link_has_an_inertial(files):
    root = ET.parse(files["urdf"]).getroot()
    links = root.findall("link")
    assert len(links) == 24
    for link in links:
        assert link.find("inertial/mass") is not None, link.get("name")
    masses = {link.get("name"): float(link.find("inertial/mass").get("value")) for link in links}
    assert all(masses[name] == 0.0 for name in FRAME_LINKS)
    assert all(mass > 0.0 for name, mass in masses.items() if name not in FRAME_LINKS)


def test_pinocchio(files):
    model = pin.buildModelFromUrdf(str(files["urdf"]))
    assert sum(inertia.mass for inertia in model.inertias) == pytest.approx(TOTAL_MASS, abs=1e-6)
    assert pin.computeTotalMass(model) == pytest.approx(TOTAL_MASS, abs=1e-6)


def test_yourdfpy(files):
    robot = yourdfpy.URDF.load(str(files["urdf"]), load_meshes=False)
    assert all(link.inertial is not None for link in robot.link_map.values())
    assert sum(link.inertial.mass for link in robot.link_map.values()) == pytest.approx(TOTAL_MASS, abs=1e-6)


def test_mujoco_urdf_and_mjcf(files):
    for path in (files["urdf"], files["mjcf"]):
        model = mujoco.MjModel.from_xml_path(str(path))
        assert float(np.sum(model.body_mass)) == pytest.approx(TOTAL_MASS, abs=1e-6), path.name


def test_pybullet(files):
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(files["urdf"]), useFixedBase=False, physicsClientId=client)
        masses = {"base": pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0]}
        for j in range(pybullet.getNumJoints(body, physicsClientId=client)):
            name = pybullet.getJointInfo(body, j, physicsClientId=client)[12].decode()
            masses[name] = pybullet.getDynamicsInfo(body, j, physicsClientId=client)[0]
    finally:
        pybullet.disconnect(client)
    assert len(masses) == 24
    assert all(masses[name] == 0.0 for name in FRAME_LINKS)
    assert sum(masses.values()) == pytest.approx(TOTAL_MASS, abs=1e-6)
