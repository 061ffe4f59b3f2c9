"""What the viewer draws over the robot: its colours, the drill line and the workspace cloud.

Pure geometry (numpy arrays in the world frame [m]); :class:`~puu_pin.viz.Viewer` turns them
into meshcat objects.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from puu_pin.analysis import WorkspaceResult
from puu_pin.collision import DrillLine

COLLISION_RGBA = (0.9, 0.1, 0.1, 1.0)
"""Colour of a colliding robot body (RGBA in [0, 1])."""
BONE_COLOR = 0xE8DCC0
"""Colour of the bone (0xRRGGBB)."""
COLLIDING_BONE_COLOR = 0xE61A1A
"""Colour of the bone while something collides with it (0xRRGGBB)."""
BONE_OPACITY = 0.85
"""Opacity of the bone, so the bit inside it stays visible."""
DRILL_LINE_COLOR = 0xD62728
"""Colour of the planned drill line (0xRRGGBB)."""


def colormap_rgb(values: np.ndarray, cmap: str = "viridis") -> np.ndarray:
    """(N,) values in [0, 1] (clipped) to (3, N) float32 RGB of a matplotlib colormap."""
    # matplotlib only colours the workspace cloud: a viewer starts without loading it.
    from matplotlib import colormaps

    return np.asarray(colormaps[cmap](np.clip(values, 0.0, 1.0))[:, :3].T, dtype=np.float32)


def drill_line(entry: Any, target: Any, overshoot: float = 0.01) -> tuple[np.ndarray, DrillLine]:
    """The line of a planned hole from ``entry`` to ``target`` (world frame [m]).

    Args:
        entry: (3,) entry point [m].
        target: (3,) bottom of the hole [m].
        overshoot: How far the drawn line extends outwards beyond the entry [m].

    Returns:
        The drawn line's end points (3, 2) float32 [m], and the hole as a
        :class:`~puu_pin.collision.DrillLine` (a bit inside it is drilling, not colliding).

    Raises:
        ValueError: When a point is not finite or the two are the same.
    """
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
    return points, DrillLine(entry=entry, direction=direction, depth=depth, tolerance=1e-4, mouth=1e-3)


def workspace_points(result: WorkspaceResult, max_points: int = 50_000) -> tuple[np.ndarray, np.ndarray]:
    """Drill-tip positions (3, K) float32 [m] of the reachable samples and their colours by 1/kappa.

    At most ``max_points`` points (an even subsample beyond); colours (3, K) RGB in [0, 1].

    Raises:
        ValueError: When the result has no reachable sample.
    """
    keep = np.flatnonzero(result.reachable & np.all(np.isfinite(result.tip), axis=1))
    if keep.size == 0:
        raise ValueError("the workspace result has no reachable sample to draw")
    if keep.size > max_points:
        keep = keep[np.linspace(0, keep.size - 1, max_points).astype(int)]
    return result.tip[keep].T.astype(np.float32), colormap_rgb(result.inverse_condition[keep])


__all__ = [
    "BONE_COLOR",
    "BONE_OPACITY",
    "COLLIDING_BONE_COLOR",
    "COLLISION_RGBA",
    "DRILL_LINE_COLOR",
    "colormap_rgb",
    "drill_line",
    "workspace_points",
]
