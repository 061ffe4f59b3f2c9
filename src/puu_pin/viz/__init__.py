"""The visualization layer.

Meshcat views of the closed loop, with the bone, overlays and export. Imports analysis and below;
the report embeds its scenes.
"""

from puu_pin.viz.viewer import CLOSURE_FRAMES, LOCALHOST, Viewer, export_html, play, show, tilt_sweep

__all__ = ["CLOSURE_FRAMES", "LOCALHOST", "Viewer", "export_html", "play", "show", "tilt_sweep"]
