import base64
import math
import re

import numpy as np
import pinocchio as pin
import pytest
from browser import needs_chromium, render

import puu_pin
from puu_pin import viz
from puu_pin.description.mechanism import closure_residual
from puu_pin.viz import Viewer
from puu_pin.viz.overlays import colormap_rgb
from puu_pin.viz.paths import actuator_path
from puu_pin.viz.placements import configurations, geometry_placements


@pytest.fixture(scope="module")
def scene():
    robot = puu_pin.load()
    with Viewer(robot) as s:
        yield robot, s


def test_geometry_follows_closed_form_kinematics():
    robot = puu_pin.load()
    design = robot.design
    coords = np.array([0.25, -0.15, 0.07])
    d = robot.ik(alpha=coords[0], beta=coords[1], z=coords[2])
    q = robot.configuration(d)
    placements = geometry_placements(robot.mechanism, q)
    tip, rotation = robot.drill_tip(d)
    axis = rotation[:, 2]
    np.testing.assert_allclose(
        placements["drill_bit"].translation, tip - axis * design.bit_length / 2, atol=1e-14
    )
    jac = robot.jacobians(coords)
    for i in range(3):
        a, leg = jac.joints[0, i], jac.legs[0, i]
        M = placements[f"leg_{i + 1}"]
        np.testing.assert_allclose(M.translation, a - leg / 2, atol=1e-14)
        np.testing.assert_allclose(M.rotation[:, 2], leg / design.leg_length, atol=1e-13)
    with pytest.raises(ValueError, match="visual' or 'collision"):
        geometry_placements(robot.mechanism, q, kind="both")


def test_configurations_close_and_report_bad_samples():
    robot = puu_pin.load()
    t = np.linspace(0, 1, 20)
    d = np.stack([0.01 * np.sin(5 * t), -0.01 * t, 0.02 * t], -1)
    qs = configurations(robot.mechanism, d)
    assert qs.shape == (20, robot.model.nq)
    assert max(np.abs(closure_residual(robot.mechanism, q)).max() for q in qs) < 1e-12
    d[7, 1] = 0.2
    with pytest.raises(puu_pin.UnreachablePoseError) as info:
        configurations(robot.mechanism, d)
    assert info.value.index == 7


def test_scene_is_local_and_exports_self_contained_html(scene, tmp_path):
    robot, s = scene
    assert s.url.startswith("http://127.0.0.1:")
    q = s.show(robot.ik(alpha=0.2, beta=0.1, z=0.07))
    assert np.abs(closure_residual(robot.mechanism, q)).max() < 1e-12
    assert set(s.node_names()) == {g.name for g in robot.visual_model.geometryObjects}
    with pytest.raises(ValueError, match="dt"):
        s.animate(np.zeros((3, 3)), dt=0.0)
    qs = s.animate(np.zeros((5, 3)), dt=0.1)
    assert qs.shape == (5, robot.model.nq)
    path = s.save_html(tmp_path / "scene.html")
    html = path.read_text()
    assert html.lstrip().startswith("<!DOCTYPE html>")
    assert not re.search(r"<script[^>]+src=", html), "the page must not load scripts from elsewhere"
    blobs = re.findall(r'"data:application/octet-binary;base64,([^"]+)"', html)
    assert blobs, "the scene commands are embedded"
    # Every visual geometry was sent to the scene, at the path Pinocchio's visualizer gives it.
    decoded = b"".join(base64.b64decode(b) for b in blobs)
    nodes = s.node_names()
    for name in ("leg_1", "platform", "drill_bit"):
        assert nodes[name].encode() in decoded, nodes[name]


def _commands(html: str) -> bytes:
    blobs = re.findall(r'"data:application/octet-binary;base64,([^"]+)"', html)
    return b"".join(base64.b64decode(b) for b in blobs)


def _pairs_to_bodies(names):
    return {part.removesuffix("_shaft") for pair in names for part in pair.split("-")}


def test_colliding_bodies_are_the_collision_checks_pairs(scene):
    robot, s = scene
    low = robot.ik(alpha=0.0, beta=0.0, z=0.03)  # the bit is driven into the bone off any planned hole
    s.show(low)
    expected = _pairs_to_bodies(robot.collisions(low, s.collision_scene)[0])
    assert expected and "bone" in expected
    assert s._red_shown == expected
    s.show(robot.ik(alpha=0.2, beta=0.1, z=0.07))
    assert s._red_shown == set()
    with pytest.raises(ValueError, match="no bodies"):
        s.highlight({"femur"})


def test_play_closes_the_loop_in_every_frame_and_records_it(scene, tmp_path):
    robot, s = scene
    from puu_pin.dynamics.trajectory import drilling_feed

    traj = drilling_feed(robot.design, rate=50)
    qs = s.play(traj, realtime=False)
    assert qs.shape == (len(traj), robot.model.nq)
    assert max(np.abs(closure_residual(robot.mechanism, q)).max() for q in qs) < 1e-12
    d = robot.ik(**dict(zip(robot.coordinates, traj.coords.T, strict=True)))
    np.testing.assert_allclose(qs, configurations(robot.mechanism, d), atol=0)
    assert b"set_animation" in _commands(s.static_html())
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        s.play(np.zeros((4, 2)), realtime=False)
    with pytest.raises(ValueError, match="dt"):
        s.play(np.zeros((4, 3)), dt=-1.0, realtime=False)


def test_closure_frames_coincide_on_screen(scene):
    robot, s = scene
    s.show(robot.ik(alpha=-0.25, beta=0.3, z=0.068))
    s.show_closure_frames(axis_length=0.02)
    data = s._viz.data
    for a, b in zip(viz.CLOSURE_FRAMES[::2], viz.CLOSURE_FRAMES[1::2], strict=True):
        Ma = data.oMf[robot.model.getFrameId(a)]
        Mb = data.oMf[robot.model.getFrameId(b)]
        assert np.abs(pin.log6(Ma.inverse() * Mb).vector).max() < 1e-12
    commands = _commands(s.static_html())
    for name in viz.CLOSURE_FRAMES:
        assert f"puu_pin/frames/{name}".encode() in commands
    s.show_closure_frames(False)


def test_workspace_cloud_is_coloured_by_inverse_condition(scene):
    robot, s = scene
    from puu_pin.analysis.workspace_grid import workspace

    result = workspace(robot, grid=(9, 9, 5), collisions=False, progress=False)
    n = s.show_workspace(result)
    assert n == int((result.reachable & np.isfinite(result.tip).all(axis=1)).sum()) > 10
    assert s.show_workspace(result, max_points=7) == 7
    rgb = colormap_rgb(np.array([0.0, 0.5, 1.0, 2.0]))
    np.testing.assert_allclose(rgb[:, 0], [0.267004, 0.004874, 0.329415], atol=1e-5)  # viridis(0)
    np.testing.assert_allclose(rgb[:, 3], rgb[:, 2])  # values above 1 are clipped
    result.status[:] = -1
    with pytest.raises(ValueError, match="no reachable"):
        s.show_workspace(result)
    s.clear_overlays()


def test_a_planned_hole_is_drilling_not_a_collision(scene):
    robot, s = scene
    top = np.array([0.0, 0.0, 0.010])
    direction = np.array([math.sin(math.radians(20)), 0.0, -math.cos(math.radians(20))])
    plan = puu_pin.plan_drilling(robot, top, top + 0.012 * direction)
    assert plan.feasible
    s.show_plan(plan)
    assert not any(s.colliding_bodies(plan.d)), "the feasible plan collides nowhere"
    s.drill = None
    bit_in_bone = [("drill_bit" in b and "bone" in b) for b in s.colliding_bodies(plan.d)]
    assert any(bit_in_bone), "without the planned line the bit in the bone counts as a collision"
    with pytest.raises(ValueError, match="same point"):
        s.show_drill_line(top, top)
    s.clear_overlays()


def test_viewer_rejects_bad_bones_and_infeasible_plans():
    robot = puu_pin.load()
    with pytest.raises(ValueError, match="bone must be"):
        Viewer(robot, bone="femur")
    plan = puu_pin.plan_drilling(robot, [0.0, 0.0, 0.010], [0.0, 0.0, 0.0])
    plan.feasible, plan.reason = False, "made infeasible by the test"
    with pytest.raises(ValueError, match="not feasible"):
        actuator_path(robot, plan)


@needs_chromium
def test_exported_page_renders_the_robot_in_headless_chromium(scene, tmp_path):
    robot, s = scene
    s.show(robot.ik(alpha=0.0, beta=0.0, z=robot.design.home_height))
    page = render(viz.export_html(tmp_path / "robot.html", s), tmp_path / "robot.png")
    assert page.errors == []
    assert page.canvases and all(c["webgl"] and c["width"] >= 600 for c in page.canvases)
    shot = page.screenshot
    assert shot.std() > 0.05, "the screenshot is not a blank page"
    s.set_visible(False)
    try:
        without = render(viz.export_html(tmp_path / "empty.html", s), tmp_path / "empty.png").screenshot
    finally:
        s.set_visible(True)
    changed = np.abs(shot - without).max(axis=-1) > 0.1
    # The robot covers a visible part of the frame, around the centre of the picture.
    assert 0.01 < changed.mean() < 0.6
    rows, cols = np.nonzero(changed)
    assert (
        abs(rows.mean() / changed.shape[0] - 0.5) < 0.25 and abs(cols.mean() / changed.shape[1] - 0.5) < 0.25
    )


def _red(image):
    return (image[..., 0] > 0.7) & (image[..., 1] < 0.3) & (image[..., 2] < 0.3)


@needs_chromium
def test_colliding_bodies_are_drawn_red_in_the_browser(scene, tmp_path):
    robot, s = scene
    s.show(robot.ik(alpha=0.2, beta=0.1, z=0.07))
    clear = render(viz.export_html(tmp_path / "clear.html", s), tmp_path / "clear.png").screenshot
    s.show(robot.ik(alpha=0.0, beta=0.0, z=0.03))
    hit = render(viz.export_html(tmp_path / "hit.html", s), tmp_path / "hit.png").screenshot
    s.show(np.zeros(3))
    assert _red(clear).mean() < 1e-4
    assert _red(hit).mean() > 2e-3, "the bone and the drill bit are drawn red"


def test_the_recorded_animation_follows_the_closed_path_and_its_collisions(scene, monkeypatch):
    robot, s = scene
    recorded = []
    monkeypatch.setattr(
        type(s.viewer), "set_animation", lambda self, animation, **options: recorded.append(animation)
    )
    z = np.linspace(0.07, 0.03, 9)  # down into the bone: the last frames collide
    d = robot.ik(alpha=np.zeros(9), beta=np.zeros(9), z=z)
    qs = s.animate(d, dt=0.1)
    (animation,) = recorded
    assert animation.default_framerate == 10
    clips = {path.lower(): clip for path, clip in animation.clips.items()}

    def clip(node):  # keyed as meshcat keys it, from the node's path (not a spelled-out string)
        return clips[s.viewer[node].path.lower()]

    position = clip(s.node_names()["platform"]).tracks["position"]
    assert position.frames == list(range(9))
    for k, q in enumerate(qs):
        np.testing.assert_allclose(
            position.values[k], geometry_placements(robot.mechanism, q)["platform"].translation, atol=1e-15
        )
    hits = s.colliding_bodies(d)
    assert not hits[0] and "bone" in hits[-1]
    red_bit = clip(s._red_node("drill_bit")).tracks["visible"]
    assert red_bit.values == ["drill_bit" in h for h in hits]
    bone = clip("puu_pin_static/bone").tracks["visible"]
    assert bone.values == ["bone" not in h for h in hits]


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
def test_the_demo_tilt_sweep_is_a_closed_loop_from_home(mobility):
    robot = puu_pin.load(mobility=mobility)
    d = viz.tilt_sweep(robot, 61)
    assert d.shape == (61, 3)
    np.testing.assert_allclose(d[0], 0.0, atol=1e-12)  # home: every slider at zero
    np.testing.assert_allclose(d[-1], d[0], atol=1e-12)
    coords = robot.fk(d).coordinates(robot.coordinates)
    span = 0.3 if mobility == "2R1T" else 0.01
    assert np.abs(coords[:, :2]).max() == pytest.approx(2 * span, rel=1e-3)


def test_the_viewer_names_load_meshcat_on_first_use_and_are_the_modules_own():
    import subprocess
    import sys

    from puu_pin.viz import shortcuts, viewer

    code = (
        "import sys\n"
        "from puu_pin.viz import launch_server, stop_server, tilt_sweep\n"
        "print('meshcat' in sys.modules)\n"
        "from puu_pin.viz import Viewer\n"
        "print('meshcat' in sys.modules)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.split() == ["False", "True"]  # the server's functions without meshcat
    assert viz.Viewer is viewer.Viewer and viz.CLOSURE_FRAMES is viewer.CLOSURE_FRAMES
    assert (viz.show, viz.play, viz.export_html) == (shortcuts.show, shortcuts.play, shortcuts.export_html)
    assert set(viz.__all__) >= {"Viewer", "CLOSURE_FRAMES", "show", "play", "export_html", "launch_server"}
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = viz.nope
