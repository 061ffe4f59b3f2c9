"""The meshcat viewer of the closed-loop robot with its bone: poses, trajectories, overlays, export.

The viewer is Pinocchio's :class:`pinocchio.visualize.MeshcatVisualizer` on the tree model; every
displayed frame is a closed configuration (:func:`~puu_pin.viz.placements.configurations`), so the
loop never opens on screen. The meshcat server binds to 127.0.0.1 only; it starts with a
:class:`Viewer` and stops with :meth:`Viewer.close` (or at interpreter exit).

Overlays: the closure frames (``platform_anchor_i`` and ``leg_i_tip``, which coincide when the
loop is closed), a planned drill line, the workspace cloud coloured by 1/kappa, and colliding
bodies drawn red (live, and as visibility tracks in a recorded animation).
"""

from __future__ import annotations

import contextlib
import io
import subprocess
import time
from pathlib import Path
from typing import Any

import meshcat
import meshcat.geometry as g
import meshcat.transformations as tf
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from puu_pin.analysis import DrillingPlan, WorkspaceResult
from puu_pin.collision import Bone, Collisions, DrillLine, Scene, build_scene, default_scene
from puu_pin.description import Mechanism
from puu_pin.output_files import write_text
from puu_pin.robot import Robot
from puu_pin.viz.overlays import (
    BONE_COLOR,
    BONE_OPACITY,
    COLLIDING_BONE_COLOR,
    COLLISION_RGBA,
    DRILL_LINE_COLOR,
    drill_line,
    workspace_points,
)
from puu_pin.viz.paths import actuator_path
from puu_pin.viz.placements import configurations, placements_along
from puu_pin.viz.server import LOCALHOST, launch_server, server_addresses, stop_server

CLOSURE_FRAMES = ("platform_anchor_2", "leg_2_tip", "platform_anchor_3", "leg_3_tip")
"""The frames each loop closure welds together (pairs), shown by :meth:`Viewer.show_closure_frames`."""

_ROOT = "puu_pin"
_RED_ROOT = "puu_pin_collisions"
_BONE_NODE = "puu_pin_static/bone"
_RED_BONE_NODE = "puu_pin_static/bone_colliding"
_OVERLAYS = "puu_pin_overlays"


def _visual_of_part(part: str) -> str:
    """Visual geometry (or ``"bone"``) that shows a part of the collision scene."""
    return part.removesuffix("_shaft")


class Viewer:
    """A meshcat scene of one robot and its bone, served on 127.0.0.1.

    Args:
        robot: A :class:`~puu_pin.Robot`.
        bone: ``"default"`` (the procedural femur at its default pose), a
            :class:`~puu_pin.collision.Bone`, a collision :class:`~puu_pin.collision.Scene` (its
            bone is shown and its pairs are checked), or None (no bone; robot pairs only).
        open_browser: Open the page in the system browser.
        highlight_collisions: Draw colliding bodies red in :meth:`show` and :meth:`play`.
        announce: Print the page's address (meshcat's own message is always silenced).
        server: A server from :func:`~puu_pin.viz.server.launch_server` to use (launched
            earlier, so that its start overlaps other work); the viewer owns it from then on and
            stops it in :meth:`close`. None launches one.
    """

    def __init__(
        self,
        robot: Robot,
        bone: str | Bone | Scene | None = "default",
        open_browser: bool = False,
        highlight_collisions: bool = True,
        announce: bool = True,
        server: subprocess.Popen | None = None,
    ) -> None:
        self.robot = robot
        self.mechanism: Mechanism = robot.mechanism
        self.highlight_collisions = bool(highlight_collisions)
        self.collision_scene = self._collision_scene(bone)
        self._own_scene = self.collision_scene
        self.drill: DrillLine | None = None
        # Our own server (puu_pin.viz.server): web and zmq on 127.0.0.1, ended with its parent.
        self._server = launch_server() if server is None else server
        zmq_url, _ = server_addresses(self._server)
        with contextlib.redirect_stdout(io.StringIO()):
            self.viewer = meshcat.Visualizer(zmq_url=zmq_url)
        if not self.viewer.url().startswith(f"http://{LOCALHOST}:"):
            self.close()
            raise RuntimeError(f"meshcat server is not on {LOCALHOST}: {self.viewer.url()}")
        mech = self.mechanism
        self._viz = MeshcatVisualizer(mech.model, mech.collision_model, mech.visual_model)
        self._viz.initViewer(viewer=self.viewer, open=open_browser)
        self._viz.loadViewerModel(rootNodeName=_ROOT)
        # A colliding body swaps visibility with a red copy of itself. The copies (of every body
        # and of the bone) are sent when a collision is first shown or recorded (_load_red): a
        # scene without one, as the study's usually is, never has them (they were a third of
        # its exported scene's data, and work for this process and the server).
        self._red: MeshcatVisualizer | None = None
        self._red_shown: set[str] = set()
        self._displayed: np.ndarray | None = None
        self._bone_shape: g.TriangularMeshGeometry | None = None
        self._draw_bone()
        # The default grid and axes are metres-sized; at this robot's scale they only clutter.
        self.viewer["/Grid"].set_property("visible", False)
        self.viewer["/Axes"].set_property("visible", False)
        self.frame_camera()
        self.q = self.show(np.zeros(3))
        if announce:
            print(f"meshcat: the 3D view is at {self.url}")

    # -- set-up ------------------------------------------------------------------------------
    def _collision_scene(self, bone: str | Bone | Scene | None) -> Scene:
        design = self.robot.design
        if isinstance(bone, Scene):
            return bone
        if isinstance(bone, Bone):
            return build_scene(design, bone)
        if bone is None:
            return build_scene(design, None)
        if bone == "default":
            return default_scene(self.robot.design)
        raise ValueError(f"bone must be 'default', a Bone, a collision Scene or None; got {bone!r}")

    def _draw_bone(self) -> None:
        self.viewer[_BONE_NODE].delete()
        self.viewer[_RED_BONE_NODE].delete()
        self._bone_shape = None
        geometry = self.collision_scene.bone
        if geometry is None:
            return
        mesh = geometry.bone.world_mesh()
        vertices = np.asarray(mesh.vertices, dtype=np.float32)
        faces = np.asarray(mesh.faces, dtype=np.uint32)
        self._bone_shape = g.TriangularMeshGeometry(vertices, faces)
        self.viewer[_BONE_NODE].set_object(
            self._bone_shape, g.MeshLambertMaterial(color=BONE_COLOR, opacity=BONE_OPACITY)
        )
        if self._red is not None:
            self._draw_red_bone()

    def _draw_red_bone(self) -> None:
        """The bone's red copy, hidden (with the red copies of the bodies: :meth:`_load_red`)."""
        if self._bone_shape is None:
            return
        red = g.MeshLambertMaterial(color=COLLIDING_BONE_COLOR, opacity=BONE_OPACITY)
        self.viewer[_RED_BONE_NODE].set_object(self._bone_shape, red)
        self.viewer[_RED_BONE_NODE].set_property("visible", False)

    def _load_red(self) -> None:
        """Send the red copy of every body and of the bone, hidden, at the displayed pose (once)."""
        if self._red is not None:
            return
        mech = self.mechanism
        self._red = MeshcatVisualizer(mech.model, mech.collision_model, mech.visual_model)
        self._red.initViewer(viewer=self.viewer)
        self._red.loadViewerModel(rootNodeName=_RED_ROOT, visual_color=list(COLLISION_RGBA))
        for name in self.node_names():
            self.viewer[self._red_node(name)].set_property("visible", False)
        if self._displayed is not None:
            self._red.display(self._displayed)
        self._draw_red_bone()

    def frame_camera(self, distance: float | None = None) -> None:
        """Aim the camera at the robot from the front-right, at ``distance`` [m] (default: fit)."""
        design = self.mechanism.design
        size = distance or 2.2 * (design.R + design.leg_length)
        # The camera orbits the point above the base centre; its "rotated" node is y-up.
        self.viewer["/Cameras/default"].set_transform(
            tf.translation_matrix([0.0, 0.0, 0.3 * design.home_height])
        )
        self.viewer["/Cameras/default/rotated/<object>"].set_property(
            "position", [0.8 * size, 0.45 * size, 0.6 * size]
        )

    @property
    def url(self) -> str:
        """Address of the live scene (127.0.0.1)."""
        return self.viewer.url()

    def node_names(self) -> dict[str, str]:
        """Meshcat path of every visual geometry, by geometry name."""
        return {
            g.name: self._viz.getViewerNodeName(g, pin.GeometryType.VISUAL)
            for g in self.mechanism.visual_model.geometryObjects
        }

    def _red_node(self, name: str) -> str:
        return f"{_RED_ROOT}/visuals/{name}"

    def set_visible(self, visible: bool) -> None:
        """Show or hide the robot (the bone and the overlays stay)."""
        self.viewer[_ROOT].set_property("visible", bool(visible))
        self.viewer[_RED_ROOT].set_property("visible", bool(visible))

    # -- poses and overlays ------------------------------------------------------------------
    def colliding_bodies(self, d: np.ndarray) -> list[set[str]]:
        """Visual bodies (and ``"bone"``) in a colliding pair, per pose of d (N, 3) [m].

        A drill bit inside its planned hole (:meth:`show_drill_line`) is drilling, not colliding.
        """
        result: Collisions = self.robot.collisions(np.atleast_2d(d), self.collision_scene, drill=self.drill)
        bodies = []
        for k in range(len(result)):
            names: set[str] = set()
            for pair in result[k]:
                names.update(_visual_of_part(part) for part in pair.split("-"))
            bodies.append(names)
        return bodies

    def highlight(self, bodies: set[str]) -> None:
        """Draw these bodies (visual geometry names, or ``"bone"``) red and every other one normally."""
        unknown = set(bodies) - set(self.node_names()) - {"bone"}
        if unknown:
            raise ValueError(
                f"no bodies {sorted(unknown)} in the scene; bodies are: {sorted(self.node_names())}"
            )
        if bodies:
            self._load_red()
        red = self._red is not None  # else nothing is red, and there are no copies to hide
        for name, node in self.node_names().items():
            hit = name in bodies
            self.viewer[node].set_property("visible", not hit)
            if red:
                self.viewer[self._red_node(name)].set_property("visible", hit)
        if self.collision_scene.bone is not None:
            self.viewer[_BONE_NODE].set_property("visible", "bone" not in bodies)
            if red:
                self.viewer[_RED_BONE_NODE].set_property("visible", "bone" in bodies)
        self._red_shown = set(bodies)

    def show(self, d: np.ndarray) -> np.ndarray:
        """Display the closed pose with actuator displacements d (3,) [m]; returns its q (nq,).

        Colliding bodies are drawn red when ``highlight_collisions`` is on. A recorded animation
        is dropped: it would otherwise override the pose in the viewer and in the export.
        """
        q = configurations(self.mechanism, np.atleast_2d(d))[0]
        self.viewer.set_animation(Animation(), play=False)
        self._display(q)
        if self.highlight_collisions:
            self.highlight(self.colliding_bodies(np.atleast_2d(d))[0])
        self.q = q
        return q

    def _display(self, q: np.ndarray) -> None:
        self._viz.display(q)
        if self._red is not None:
            self._red.display(q)
        self._displayed = q

    def show_closure_frames(self, visible: bool = True, axis_length: float = 0.02) -> None:
        """Show the frames each closure welds (:data:`CLOSURE_FRAMES`) as RGB axis triads [m]."""
        ids = [self.mechanism.model.getFrameId(name) for name in CLOSURE_FRAMES]
        self._viz.displayFrames(bool(visible), frame_ids=ids, axis_length=axis_length, axis_width=3)
        self._viz.display(self.q)

    def show_drill_line(self, entry: Any, target: Any, overshoot: float = 0.01) -> None:
        """Draw the planned hole from ``entry`` to ``target`` (world frame [m]), extended outwards.

        The line also becomes the scene's planned hole: a bit inside it is drilling, not a
        collision, in :meth:`show` and :meth:`play`.
        """
        points, self.drill = drill_line(entry, target, overshoot)
        self.viewer[f"{_OVERLAYS}/drill_line"].set_object(
            g.Line(g.PointsGeometry(points), g.LineBasicMaterial(color=DRILL_LINE_COLOR, linewidth=3))
        )

    def show_plan(self, plan: DrillingPlan) -> None:
        """Show a :class:`~puu_pin.analysis.drilling_plan.DrillingPlan`: its placed bone and its drill line.

        The plan's scene is expressed in the placed robot base frame, which is this viewer's
        world frame, so the bone is moved there.
        """
        if plan.scene is None or plan.scene.bone is None:
            raise ValueError(
                f"the drilling plan has no placed scene (feasible={plan.feasible}: {plan.reason})"
            )
        self.collision_scene = plan.scene
        self._draw_bone()
        bone = plan.scene.bone.bone
        self.show_drill_line(bone.to_world(plan.entry), bone.to_world(plan.target))

    def show_workspace(
        self, result: WorkspaceResult, max_points: int = 50_000, point_size: float = 0.0015
    ) -> int:
        """Draw the drill-tip cloud of a workspace result's reachable samples, coloured by 1/kappa.

        Args:
            result: A :class:`~puu_pin.analysis.WorkspaceResult`.
            max_points: Draw at most this many (an even subsample beyond).
            point_size: Point size [m].

        Returns:
            The number of points drawn.
        """
        points, colours = workspace_points(result, max_points)
        self.viewer[f"{_OVERLAYS}/workspace"].set_object(g.PointCloud(points, colours, size=point_size))
        return int(points.shape[1])

    def clear_overlays(self) -> None:
        """Remove the drill line and the workspace cloud, and put back the viewer's own bone.

        (:meth:`show_plan` replaces the bone by the plan's placed one.)
        """
        self.viewer[_OVERLAYS].delete()
        self.drill = None
        if self.collision_scene is not self._own_scene:
            self.collision_scene = self._own_scene
            self._draw_bone()

    # -- trajectories ------------------------------------------------------------------------
    def animate(self, d: np.ndarray, dt: float, play: bool = False) -> np.ndarray:
        """Record an animation along actuator displacements d (N, 3) [m] sampled every dt [s].

        Colliding bodies turn red in the frames where they collide (when ``highlight_collisions``
        is on). The animation is stored in the scene (and in :meth:`static_html`). Returns the
        closed configurations (N, nq).
        """
        if not dt > 0:
            raise ValueError(f"dt must be a positive number of seconds; got {dt!r}")
        d = np.atleast_2d(np.asarray(d, dtype=float))
        qs = configurations(self.mechanism, d)
        hits = self.colliding_bodies(d) if self.highlight_collisions else [set() for _ in qs]
        self._record(qs, hits, dt, play)
        return qs

    def _record(self, qs: np.ndarray, hits: list[set[str]], dt: float, play: bool = False) -> None:
        """Store closed configurations and their colliding bodies as the scene's animation."""
        ever = set().union(*hits)
        if ever:  # the red copies the animation shows
            self._load_red()
        animation = Animation(default_framerate=max(1, round(1.0 / dt)))
        nodes = self.node_names()
        frame_ids = self._viz.frame_ids if self._viz.display_frames else []
        data = self.mechanism.model.createData()
        for k, (q, placements) in enumerate(zip(qs, placements_along(self.mechanism, qs), strict=True)):
            with animation.at_frame(self.viewer, k) as frame:
                for name, node in nodes.items():
                    frame[node].set_transform(placements[name].homogeneous)
                    if name in ever:
                        red = frame[self._red_node(name)]
                        red.set_transform(placements[name].homogeneous)
                        red.set_property("visible", "boolean", name in hits[k])
                        frame[node].set_property("visible", "boolean", name not in hits[k])
                if "bone" in ever:
                    frame[_BONE_NODE].set_property("visible", "boolean", "bone" not in hits[k])
                    frame[_RED_BONE_NODE].set_property("visible", "boolean", "bone" in hits[k])
                if frame_ids:
                    pin.framesForwardKinematics(self.mechanism.model, data, q)
                    for fid in frame_ids:
                        path = f"{self._viz.viewerFramesGroupName}/{self.mechanism.model.frames[fid].name}"
                        frame[path].set_transform(data.oMf[fid].homogeneous)
        self.viewer.set_animation(animation, play=play)

    def play(
        self,
        trajectory: Any,
        dt: float | None = None,
        realtime: bool = True,
        record: bool = True,
        live: bool | None = None,
    ) -> np.ndarray:
        """Play a path live, closed in every frame, and (by default) record it as an animation.

        Args:
            trajectory: A :class:`~puu_pin.dynamics.trajectory.Trajectory`, a
                :class:`~puu_pin.analysis.drilling_plan.DrillingPlan` or actuator displacements (N, 3) [m].
            dt: Frame period [s]; default the trajectory's sample period, else 1/30 s.
            realtime: Wait between frames so the live view runs at 1/dt frames per second.
            record: Also store the path as a meshcat animation (exported by :meth:`static_html`).
            live: Send every frame to the live view (default: when ``realtime``). Else the view
                goes straight to the last frame, with the colliding bodies it would have ended
                with: the state (and the recorded animation) that every frame sent as fast as
                possible ends in, at a fraction of the messages (an export, the study's scene).

        Returns:
            The closed configurations (N, nq).
        """
        d, period = actuator_path(self.robot, trajectory)
        dt = dt if dt is not None else (period or 1.0 / 30.0)
        if not dt > 0:
            raise ValueError(f"dt must be a positive number of seconds; got {dt!r}")
        qs = configurations(self.mechanism, d)
        hits = self.colliding_bodies(d) if self.highlight_collisions else [set() for _ in qs]
        if realtime if live is None else live:
            for k, q in enumerate(qs):
                start = time.perf_counter()
                self._display(q)
                if hits[k] != self._red_shown:
                    self.highlight(hits[k])
                if realtime:
                    time.sleep(max(0.0, dt - (time.perf_counter() - start)))
        else:
            self._display(qs[-1])
            # every frame would have ended on the last change of the red bodies, hits[-1]
            if any(hit != self._red_shown for hit in hits):
                self.highlight(hits[-1])
        self.q = qs[-1]
        if record:
            self._record(qs, hits, dt)
        return qs

    # -- export ------------------------------------------------------------------------------
    def static_html(self) -> str:
        """A self-contained HTML page of the scene and its animation (no network needed)."""
        return self.viewer.static_html()

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`static_html` to a file (its folder created if needed) and return its path.

        The page embeds meshcat's JavaScript and the scene commands: it opens offline, from a
        file, with no server.
        """
        return write_text(path, self.static_html())

    def close(self) -> None:
        """Stop the meshcat server process (idempotent)."""
        server = getattr(self, "_server", None)
        if server is not None:
            stop_server(server)

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


__all__ = ["CLOSURE_FRAMES", "LOCALHOST", "Viewer"]
