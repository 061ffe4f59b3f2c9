"""viz layer of puu_pin: meshcat views of the closed loop."""

from puu_pin.viz.viewer import CLOSURE_FRAMES, Viewer, export_html, play, show, tilt_sweep

__all__ = ["CLOSURE_FRAMES", "Viewer", "export_html", "play", "show", "tilt_sweep"]
