"""One-call meshcat views: show a pose, play a path, export a page (each starts a viewer if needed).

Example:
    >>> viewer = puu_pin.viz.show(robot, d)                 # doctest: +SKIP
    >>> puu_pin.viz.play(robot, trajectory, viewer=viewer)  # doctest: +SKIP
    >>> puu_pin.viz.export_html("robot.html", viewer)       # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from puu_pin.robot import Robot
from puu_pin.viz.viewer import Viewer


def show(robot: Robot, d: Any = None, viewer: Viewer | None = None, **viewer_options: Any) -> Viewer:
    """Show the closed pose with actuator displacements d (3,) [m] (default home) in meshcat.

    Args:
        robot: A :class:`~puu_pin.Robot`.
        d: Actuator displacements [m].
        viewer: Reuse this viewer (default: start one on 127.0.0.1 with ``viewer_options``).
        **viewer_options: Passed to :class:`~puu_pin.viz.Viewer` (``bone``, ``open_browser``, ...).
    """
    viewer = viewer if viewer is not None else Viewer(robot, **viewer_options)
    viewer.show(np.zeros(3) if d is None else d)
    return viewer


def play(
    robot: Robot,
    trajectory: Any,
    viewer: Viewer | None = None,
    dt: float | None = None,
    realtime: bool = True,
    record: bool = True,
    **viewer_options: Any,
) -> Viewer:
    """Play a trajectory, a drilling plan or an actuator path in meshcat, closed in every frame.

    A :class:`~puu_pin.analysis.DrillingPlan` also shows its placed bone and drill line. See
    :meth:`~puu_pin.viz.Viewer.play` for the arguments.
    """
    viewer = viewer if viewer is not None else Viewer(robot, **viewer_options)
    if hasattr(trajectory, "feasible") and hasattr(trajectory, "scene") and trajectory.feasible:
        viewer.show_plan(trajectory)
    viewer.play(trajectory, dt=dt, realtime=realtime, record=record)
    return viewer


def export_html(path: str | Path, viewer: Viewer) -> Path:
    """Write a viewer's scene (and its recorded animation) as one self-contained HTML page.

    The page embeds meshcat's JavaScript and the scene commands: it opens offline, from a
    file, with no server (:meth:`~puu_pin.viz.Viewer.save_html`).
    """
    return viewer.save_html(path)


__all__ = ["export_html", "play", "show"]
