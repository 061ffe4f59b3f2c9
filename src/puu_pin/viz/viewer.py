"""Meshcat views of the closed-loop robot with the bone: poses, trajectories, overlays, HTML export.

Layer: visualization (above collision/workspace; imports nothing from the report or the CLI).
The viewer is Pinocchio's :class:`pinocchio.visualize.MeshcatVisualizer` on the tree model; every
displayed frame is a closed configuration (:func:`configurations`), so the loop never opens on
screen. The meshcat server binds to 127.0.0.1 only; it starts with a :class:`Viewer` and stops
with :meth:`Viewer.close` (or at interpreter exit).

Overlays: the closure frames (``platform_anchor_i`` and ``leg_i_tip``, which coincide when the
loop is closed), a planned drill line, the workspace cloud coloured by 1/kappa, and colliding
bodies drawn red (live, and as visibility tracks in a recorded animation).

Example:
    >>> viewer = puu_pin.viz.show(robot, d)                 # doctest: +SKIP
    >>> puu_pin.viz.play(robot, trajectory, viewer=viewer)  # doctest: +SKIP
    >>> puu_pin.viz.viewer.export_html("robot.html", viewer)       # doctest: +SKIP
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from puu_pin.collision import Bone, Collisions, DrillLine, Scene, build_scene, default_scene
from puu_pin.description import Mechanism
from puu_pin.kinematics import check_actuators, configuration_from_pose, fk

LOCALHOST = "127.0.0.1"
CLOSURE_FRAMES = ("platform_anchor_2", "leg_2_tip", "platform_anchor_3", "leg_3_tip")
"""The frames each loop closure welds together (pairs), shown by :meth:`Viewer.show_closure_frames`."""
COLLISION_RGBA = (0.9, 0.1, 0.1, 1.0)
BONE_COLOR = 0xE8DCC0
DRILL_LINE_COLOR = 0xD62728

_ROOT = "puu_pin"
_RED_ROOT = "puu_pin_collisions"
_BONE_NODE = "puu_pin_static/bone"
_RED_BONE_NODE = "puu_pin_static/bone_colliding"


def _visual_of_part(part: str) -> str:
    """Visual geometry (or ``"bone"``) that shows a part of the collision scene."""
    return part.removesuffix("_shaft")


def geometry_placements(mechanism: Mechanism, q: np.ndarray, kind: str = "visual") -> dict[str, pin.SE3]:
    """World placement of every geometry object at configuration q, by geometry name.

    Args:
        mechanism: The Pinocchio model.
        q: Configuration (nq,).
        kind: ``"visual"`` or ``"collision"``.
    """
    return _placements_along(mechanism, np.asarray(q, dtype=float)[None], kind)[0]


def _placements_along(mechanism: Mechanism, qs: np.ndarray, kind: str = "visual") -> list[dict[str, pin.SE3]]:
    """:func:`geometry_placements` for every configuration of qs (N, nq), one Pinocchio data for all."""
    if kind not in ("visual", "collision"):
        raise ValueError(f"kind must be 'visual' or 'collision'; got {kind!r}")
    geometry = mechanism.visual_model if kind == "visual" else mechanism.collision_model
    data = mechanism.model.createData()
    geometry_data = geometry.createData()
    names = [g.name for g in geometry.geometryObjects]
    out = []
    for q in qs:
        pin.updateGeometryPlacements(mechanism.model, data, geometry, geometry_data, q)
        out.append({name: geometry_data.oMg[k].copy() for k, name in enumerate(names)})
    return out


def configurations(mechanism: Mechanism, d: np.ndarray) -> np.ndarray:
    """Closed configurations (N, nq) along a path of actuator displacements d (N, 3) [m].

    Every sample is solved on the home assembly branch. Raises as :func:`puu_pin.kinematics.forward.fk` for
    the first bad sample (its index is in the error).
    """
    dd = check_actuators(mechanism.design, d)
    pose = fk(mechanism.design, dd)
    return configuration_from_pose(mechanism, pose, dd)


def _actuator_path(robot: Any, trajectory: Any) -> tuple[np.ndarray, float | None]:
    """Actuator displacements (N, 3) [m] and the sample period [s] (None if unknown) of a path.

    Accepts a :class:`~puu_pin.dynamics.trajectory.Trajectory` (task coordinates and times), a
    :class:`~puu_pin.analysis.drilling_plan.DrillingPlan` (its feed), or an (N, 3) array of displacements.
    """
    if hasattr(trajectory, "coords") and hasattr(trajectory, "t"):
        d = robot.ik(**dict(zip(robot.coordinates, np.asarray(trajectory.coords).T, strict=True)))
        t = np.asarray(trajectory.t, dtype=float)
        return np.atleast_2d(d), float(np.mean(np.diff(t))) if t.size > 1 else None
    if hasattr(trajectory, "d") and hasattr(trajectory, "feasible"):
        if not trajectory.feasible:
            raise ValueError(f"the drilling plan is not feasible ({trajectory.reason}); nothing to play")
        return np.asarray(trajectory.d, dtype=float), None
    d = np.asarray(trajectory, dtype=float)
    if d.ndim != 2 or d.shape[1] != 3 or len(d) == 0:
        raise ValueError(
            "trajectory must be a Trajectory, a DrillingPlan or actuator displacements of shape (N, 3) [m]; "
            f"got shape {d.shape}"
        )
    return d, None


def tilt_sweep(robot: Any, frames: int = 120) -> np.ndarray:
    """Actuator displacements (frames, 3) [m] of a closed demonstration loop from home.

    The 2R1T platform tilts around a 0.3 rad circle in (alpha, beta), the 3T platform moves
    around a 10 mm circle in (x, y); both bob 10 mm in z.
    """
    t = np.linspace(0.0, 1.0, int(frames))
    design = robot.design
    span = 0.3 if design.mobility == "2R1T" else 0.01
    coords = np.stack(
        [
            span * np.sin(2 * np.pi * t),
            span * (np.cos(2 * np.pi * t) - 1.0),
            design.home_height + 0.01 * np.sin(4 * np.pi * t),
        ],
        -1,
    )
    return robot.ik(**dict(zip(robot.coordinates, coords.T, strict=True)))


def _rgb(values: np.ndarray, cmap: str = "viridis") -> np.ndarray:
    """(N,) values in [0, 1] to (3, N) float RGB of a matplotlib colormap."""
    from matplotlib import colormaps

    return np.asarray(colormaps[cmap](np.clip(values, 0.0, 1.0))[:, :3].T, dtype=np.float32)


class Viewer:
    """A meshcat scene of one robot and its bone, served on 127.0.0.1.

    Args:
        robot: A :class:`~puu_pin.Robot`.
        bone: ``"default"`` (the procedural femur at its default pose), a
            :class:`~puu_pin.collision.bone.Bone`, a collision :class:`~puu_pin.collision.scene.Scene`
                (its bone is
            shown and its pairs are checked), or None (no bone; robot pairs only).
        open_browser: Open the page in the system browser.
        highlight_collisions: Draw colliding bodies red in :meth:`show` and :meth:`play`.
        announce: Print the page's address (meshcat's own message is always silenced).
    """

    def __init__(
        self,
        robot: Any,
        bone: str | Bone | Scene | None = "default",
        open_browser: bool = False,
        highlight_collisions: bool = True,
        announce: bool = True,
    ) -> None:
        import contextlib
        import io

        import meshcat
        from pinocchio.visualize import MeshcatVisualizer

        self.robot = robot
        self.mechanism: Mechanism = robot.mechanism
        self.highlight_collisions = bool(highlight_collisions)
        self.collision_scene = self._collision_scene(bone)
        self._own_scene = self.collision_scene
        self.drill: DrillLine | None = None
        with contextlib.redirect_stdout(io.StringIO()):
            self.viewer = meshcat.Visualizer()
        if not self.viewer.url().startswith(f"http://{LOCALHOST}:"):
            self.close()
            raise RuntimeError(f"meshcat server is not on {LOCALHOST}: {self.viewer.url()}")
        mech = self.mechanism
        self._viz = MeshcatVisualizer(mech.model, mech.collision_model, mech.visual_model)
        self._viz.initViewer(viewer=self.viewer, open=open_browser)
        self._viz.loadViewerModel(rootNodeName=_ROOT)
        # A red copy of every body, hidden; a colliding body swaps visibility with its copy.
        self._red = MeshcatVisualizer(mech.model, mech.collision_model, mech.visual_model)
        self._red.initViewer(viewer=self.viewer)
        self._red.loadViewerModel(rootNodeName=_RED_ROOT, visual_color=list(COLLISION_RGBA))
        self._red_shown: set[str] = set()
        for name in self.node_names():
            self.viewer[self._red_node(name)].set_property("visible", False)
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
        import meshcat.geometry as g

        self.viewer[_BONE_NODE].delete()
        self.viewer[_RED_BONE_NODE].delete()
        geometry = self.collision_scene.bone
        if geometry is None:
            return
        mesh = geometry.bone.world_mesh()
        vertices = np.asarray(mesh.vertices, dtype=np.float32)
        faces = np.asarray(mesh.faces, dtype=np.uint32)
        shape = g.TriangularMeshGeometry(vertices, faces)
        self.viewer[_BONE_NODE].set_object(shape, g.MeshLambertMaterial(color=BONE_COLOR, opacity=0.85))
        red = g.MeshLambertMaterial(color=0xE61A1A, opacity=0.85)
        self.viewer[_RED_BONE_NODE].set_object(shape, red)
        self.viewer[_RED_BONE_NODE].set_property("visible", False)

    def frame_camera(self, distance: float | None = None) -> None:
        """Aim the camera at the robot from the front-right, at ``distance`` [m] (default: fit)."""
        import meshcat.transformations as tf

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
        for name, node in self.node_names().items():
            hit = name in bodies
            self.viewer[node].set_property("visible", not hit)
            self.viewer[self._red_node(name)].set_property("visible", hit)
        if self.collision_scene.bone is not None:
            self.viewer[_BONE_NODE].set_property("visible", "bone" not in bodies)
            self.viewer[_RED_BONE_NODE].set_property("visible", "bone" in bodies)
        self._red_shown = set(bodies)

    def show(self, d: np.ndarray) -> np.ndarray:
        """Display the closed pose with actuator displacements d (3,) [m]; returns its q (nq,).

        Colliding bodies are drawn red when ``highlight_collisions`` is on. A recorded animation
        is dropped: it would otherwise override the pose in the viewer and in the export.
        """
        from meshcat.animation import Animation

        q = configurations(self.mechanism, np.atleast_2d(d))[0]
        self.viewer.set_animation(Animation(), play=False)
        self._display(q)
        if self.highlight_collisions:
            self.highlight(self.colliding_bodies(np.atleast_2d(d))[0])
        self.q = q
        return q

    def _display(self, q: np.ndarray) -> None:
        self._viz.display(q)
        self._red.display(q)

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
        import meshcat.geometry as g

        entry = np.asarray(entry, dtype=float).reshape(3)
        target = np.asarray(target, dtype=float).reshape(3)
        if not (np.all(np.isfinite(entry)) and np.all(np.isfinite(target))):
            raise ValueError(f"entry and target must be finite points [m]; got {entry} and {target}")
        depth = float(np.linalg.norm(target - entry))
        if depth <= 0.0:
            raise ValueError("entry and target are the same point; a drill line needs a direction")
        direction = (target - entry) / depth
        start = entry - overshoot * direction
        points = np.stack([start, target]).T.astype(np.float32)
        self.viewer["puu_pin_overlays/drill_line"].set_object(
            g.Line(g.PointsGeometry(points), g.LineBasicMaterial(color=DRILL_LINE_COLOR, linewidth=3))
        )
        self.drill = DrillLine(entry=entry, direction=direction, depth=depth, tolerance=1e-4, mouth=1e-3)

    def show_plan(self, plan: Any) -> None:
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

    def show_workspace(self, result: Any, max_points: int = 50_000, point_size: float = 0.0015) -> int:
        """Draw the drill-tip cloud of a workspace result's reachable samples, coloured by 1/kappa.

        Args:
            result: A :class:`~puu_pin.analysis.workspace_grid.WorkspaceResult`.
            max_points: Draw at most this many (an even subsample beyond).
            point_size: Point size [m].

        Returns:
            The number of points drawn.
        """
        import meshcat.geometry as g

        keep = np.flatnonzero(result.reachable & np.all(np.isfinite(result.tip), axis=1))
        if keep.size == 0:
            raise ValueError("the workspace result has no reachable sample to draw")
        if keep.size > max_points:
            keep = keep[np.linspace(0, keep.size - 1, max_points).astype(int)]
        points = result.tip[keep].T.astype(np.float32)
        colours = _rgb(result.inverse_condition[keep])
        self.viewer["puu_pin_overlays/workspace"].set_object(g.PointCloud(points, colours, size=point_size))
        return int(keep.size)

    def clear_overlays(self) -> None:
        """Remove the drill line and the workspace cloud, and put back the viewer's own bone.

        (:meth:`show_plan` replaces the bone by the plan's placed one.)
        """
        self.viewer["puu_pin_overlays"].delete()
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
        from meshcat.animation import Animation

        ever = set().union(*hits)
        animation = Animation(default_framerate=max(1, round(1.0 / dt)))
        nodes = self.node_names()
        frame_ids = self._viz.frame_ids if self._viz.display_frames else []
        data = self.mechanism.model.createData()
        for k, (q, placements) in enumerate(zip(qs, _placements_along(self.mechanism, qs), strict=True)):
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
        self, trajectory: Any, dt: float | None = None, realtime: bool = True, record: bool = True
    ) -> np.ndarray:
        """Play a path live, closed in every frame, and (by default) record it as an animation.

        Args:
            trajectory: A :class:`~puu_pin.dynamics.trajectory.Trajectory`, a
                :class:`~puu_pin.analysis.drilling_plan.DrillingPlan` or actuator displacements (N, 3) [m].
            dt: Frame period [s]; default the trajectory's sample period, else 1/30 s.
            realtime: Wait between frames so the live view runs at 1/dt frames per second.
            record: Also store the path as a meshcat animation (exported by :meth:`static_html`).

        Returns:
            The closed configurations (N, nq).
        """
        d, period = _actuator_path(self.robot, trajectory)
        dt = dt if dt is not None else (period or 1.0 / 30.0)
        if not dt > 0:
            raise ValueError(f"dt must be a positive number of seconds; got {dt!r}")
        qs = configurations(self.mechanism, d)
        hits = self.colliding_bodies(d) if self.highlight_collisions else [set() for _ in qs]
        for k, q in enumerate(qs):
            start = time.perf_counter()
            self._display(q)
            if hits[k] != self._red_shown:
                self.highlight(hits[k])
            if realtime:
                time.sleep(max(0.0, dt - (time.perf_counter() - start)))
        self.q = qs[-1]
        if record:
            self._record(qs, hits, dt)
        return qs

    # -- export ------------------------------------------------------------------------------
    def static_html(self) -> str:
        """A self-contained HTML page of the scene and its animation (no network needed)."""
        return self.viewer.static_html()

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`static_html` to a file and return its path."""
        return export_html(path, self)

    def close(self) -> None:
        """Stop the meshcat server process."""
        window = getattr(getattr(self, "viewer", None), "window", None)
        server = getattr(window, "server_proc", None)
        if server is not None and server.poll() is None:
            server.kill()
            server.wait()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def show(robot: Any, d: Any = None, viewer: Viewer | None = None, **viewer_options: Any) -> Viewer:
    """Show the closed pose with actuator displacements d (3,) [m] (default home) in meshcat.

    Args:
        robot: A :class:`~puu_pin.Robot`.
        d: Actuator displacements [m].
        viewer: Reuse this viewer (default: start one on 127.0.0.1 with ``viewer_options``).
        **viewer_options: Passed to :class:`Viewer` (``bone``, ``open_browser``, ...).
    """
    viewer = viewer if viewer is not None else Viewer(robot, **viewer_options)
    viewer.show(np.zeros(3) if d is None else d)
    return viewer


def play(
    robot: Any,
    trajectory: Any,
    viewer: Viewer | None = None,
    dt: float | None = None,
    realtime: bool = True,
    record: bool = True,
    **viewer_options: Any,
) -> Viewer:
    """Play a trajectory, a drilling plan or an actuator path in meshcat, closed in every frame.

    A :class:`~puu_pin.analysis.drilling_plan.DrillingPlan` also shows its placed bone and drill line. See
    :meth:`Viewer.play` for the arguments.
    """
    viewer = viewer if viewer is not None else Viewer(robot, **viewer_options)
    if hasattr(trajectory, "feasible") and hasattr(trajectory, "scene") and trajectory.feasible:
        viewer.show_plan(trajectory)
    viewer.play(trajectory, dt=dt, realtime=realtime, record=record)
    return viewer


def export_html(path: str | Path, viewer: Viewer) -> Path:
    """Write a viewer's scene (and its recorded animation) as one self-contained HTML page.

    The page embeds meshcat's JavaScript and the scene commands: it opens offline, from a
    file, with no server.
    """
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(viewer.static_html())
    return out


__all__ = [
    "CLOSURE_FRAMES",
    "LOCALHOST",
    "Viewer",
    "configurations",
    "export_html",
    "geometry_placements",
    "play",
    "show",
    "tilt_sweep",
]
