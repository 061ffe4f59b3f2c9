"""A path played without a live view (``Viewer.play(..., live=False)``, the study's scene and
``puu-pin view --export``) ends in the state that sending every frame ends in (the reference:
``live=True``), with the same recorded animation."""

import base64
import re

import numpy as np
import pytest

import puu_pin
from puu_pin.viz import Viewer


def _final_state(commands):
    """The last value of every transform and property each path received (what a page shows)."""
    state = {}
    for c in commands:
        if c["type"] == "set_transform":
            state[(c["path"], "transform")] = np.asarray(c["matrix"]).tolist()
        elif c["type"] == "set_property":
            state[(c["path"], c["property"])] = c["value"]
        elif c["type"] == "set_animation":
            state[("animation", "")] = c["animations"]
    return state


def _page_commands(html):
    """The scene commands a page embeds, decoded, with meshcat's random object ids blanked."""
    blobs = re.findall(r'"data:application/octet-binary;base64,([^"]+)"', html)
    uuid = rb"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}"
    return [re.sub(uuid, b"uuid", base64.b64decode(b)) for b in blobs]


def _played(robot, d, live):
    with Viewer(robot, announce=False) as viewer:
        sent = []
        send = viewer.viewer.window.send

        def spy(command):
            sent.append(command.lower())
            send(command)

        viewer.viewer.window.send = spy
        qs = viewer.play(d, dt=1.0 / 30, realtime=False, live=live)
        return qs, sent, viewer.static_html(), viewer._red_shown, viewer.q


@pytest.fixture(scope="module")
def robot():
    return puu_pin.load()


@pytest.mark.parametrize("ends_in_the_bone", [True, False])
def test_a_path_through_collisions_ends_as_every_frame_would(robot, ends_in_the_bone):
    free = robot.ik(alpha=0.2, beta=0.1, z=0.07)
    hit = robot.ik(alpha=0.0, beta=0.0, z=0.03)  # the bit in the bone, off any planned hole
    legs = [np.linspace(free, hit, 12), np.linspace(hit, free, 12)[1:], np.linspace(free, hit, 12)[1:]]
    d = np.concatenate(legs if ends_in_the_bone else legs[:2])
    slow = _played(robot, d, live=True)
    fast = _played(robot, d, live=False)
    np.testing.assert_array_equal(fast[0], slow[0])
    assert fast[3] == slow[3] and bool(fast[3]) == ends_in_the_bone
    np.testing.assert_array_equal(fast[4], slow[4])
    assert _final_state(fast[1]) == _final_state(slow[1])
    assert len(fast[1]) < len(slow[1]) / 5


def test_a_path_without_collision_changes_exports_the_same_page(robot):
    d = np.linspace(robot.ik(alpha=0.2, beta=0.1, z=0.07), robot.ik(alpha=-0.1, beta=0.2, z=0.075), 20)
    slow = _played(robot, d, live=True)
    fast = _played(robot, d, live=False)
    # command for command: meshcat's server keeps the last transform of each node
    assert _page_commands(fast[2]) == _page_commands(slow[2])


def _sent_paths(html):
    """The node paths of the objects a page's scene sets (set_object), lower case."""
    return [c for c in _page_commands(html) if b"set_object" in c[:40]]


def test_the_red_copies_are_sent_only_once_a_collision_is_shown(robot):
    free = np.linspace(robot.ik(alpha=0.2, beta=0.1, z=0.07), robot.ik(alpha=-0.1, beta=0.2, z=0.075), 10)
    hit = robot.ik(alpha=0.0, beta=0.0, z=0.03)  # the bit in the bone
    with Viewer(robot, announce=False) as viewer:
        viewer.play(free, dt=1.0 / 30, realtime=False, live=False)
        objects = _sent_paths(viewer.static_html())
        assert objects and not any(b"puu_pin_collisions" in c or b"bone_colliding" in c for c in objects)
        viewer.show(hit)  # now red: the copies are sent, the colliding ones shown
        assert {"bone", "drill_bit"} <= viewer._red_shown
        objects = _sent_paths(viewer.static_html())
        assert any(b"puu_pin_collisions/visuals/drill_bit" in c for c in objects)
        assert any(b"bone_colliding" in c for c in objects)
        viewer.show(free[0])  # free again: the copies stay, hidden
        assert viewer._red_shown == set()


def test_an_animation_through_a_collision_sends_the_red_copies_it_shows(robot):
    z = np.linspace(0.07, 0.03, 6)  # down into the bone: the last frames collide
    d = robot.ik(alpha=np.zeros(6), beta=np.zeros(6), z=z)
    with Viewer(robot, announce=False) as viewer:
        viewer.animate(d, dt=0.1)
        objects = _sent_paths(viewer.static_html())
        assert any(b"puu_pin_collisions/visuals/drill_bit" in c for c in objects)
        assert any(b"bone_colliding" in c for c in objects)
