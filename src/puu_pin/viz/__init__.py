"""The visualization layer.

Meshcat views of the closed loop, with the bone, overlays and export: the :class:`Viewer`
(:mod:`~puu_pin.viz.viewer`), the one-call :func:`show`, :func:`play` and :func:`export_html`
(:mod:`~puu_pin.viz.shortcuts`), the closed configurations and geometry placements it displays
(:mod:`~puu_pin.viz.placements`), the actuator paths it plays (:mod:`~puu_pin.viz.paths`) and
what it draws over the robot (:mod:`~puu_pin.viz.overlays`). Imports analysis and below; the
report embeds its scenes.

The viewer and the one-call functions load meshcat (about 0.2 s with tornado, zmq and IPython):
they are imported on first use, so that the server functions (:mod:`~puu_pin.viz.server`) and
the paths and placements stay light for a caller that draws nothing yet (the study launches
its meshcat server at its start and draws its scene last).
"""

from importlib import import_module
from typing import Any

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
from puu_pin.viz.server import LOCALHOST, launch_server, server_addresses, start_server, stop_server

_LAZY = {
    "CLOSURE_FRAMES": "viewer",
    "Viewer": "viewer",
    "export_html": "shortcuts",
    "play": "shortcuts",
    "show": "shortcuts",
}
"""Public names that load meshcat, and the module of this package that defines each."""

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


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
