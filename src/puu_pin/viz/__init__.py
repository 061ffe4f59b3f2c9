"""The visualization layer.

Meshcat views of the closed loop, with the bone, overlays and export: the :class:`Viewer`
(:mod:`~puu_pin.viz.viewer`), the one-call :func:`show`, :func:`play` and :func:`export_html`
(:mod:`~puu_pin.viz.shortcuts`), the closed configurations and geometry placements it displays
(:mod:`~puu_pin.viz.placements`), the actuator paths it plays (:mod:`~puu_pin.viz.paths`) and
what it draws over the robot (:mod:`~puu_pin.viz.overlays`). Imports analysis and below; the
report embeds its scenes.
"""

from puu_pin.viz.overlays import (
    BONE_COLOR,
    BONE_OPACITY,
    COLLIDING_BONE_COLOR,
    COLLISION_RGBA,
    DRILL_LINE_COLOR,
    colormap_rgb,
    drill_line,
    workspace_points,
)
from puu_pin.viz.paths import actuator_path, tilt_sweep
from puu_pin.viz.placements import configurations, geometry_placements, placements_along
from puu_pin.viz.server import launch_server, server_addresses, start_server, stop_server
from puu_pin.viz.shortcuts import export_html, play, show
from puu_pin.viz.viewer import CLOSURE_FRAMES, LOCALHOST, Viewer

__all__ = [
    "BONE_COLOR",
    "BONE_OPACITY",
    "CLOSURE_FRAMES",
    "COLLIDING_BONE_COLOR",
    "COLLISION_RGBA",
    "DRILL_LINE_COLOR",
    "LOCALHOST",
    "Viewer",
    "actuator_path",
    "colormap_rgb",
    "configurations",
    "drill_line",
    "export_html",
    "geometry_placements",
    "launch_server",
    "placements_along",
    "play",
    "server_addresses",
    "show",
    "start_server",
    "stop_server",
    "tilt_sweep",
    "workspace_points",
]
