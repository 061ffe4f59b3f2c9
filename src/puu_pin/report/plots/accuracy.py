"""Figures of the drill-tip accuracy: deflection under the drilling thrust."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from puu_pin.report.plots.canvas import new_figure

_COMPONENTS = ("x", "y", "z")


def deflection_figure(
    tilts: np.ndarray, deflections: dict[str, np.ndarray], home: dict[str, np.ndarray], thrust: float
) -> Figure:
    """Tip deflection under a thrust along the drill axis: at home (left), over tilts (right).

    Args:
        tilts: (N,) platform tilt alpha of each pose [rad] (beta = 0, tip at its home height).
        deflections: Per leg model (e.g. ``"rigid"``, ``"elastic"``), (N, 6) tip displacement [m]
            and rotation [rad], world frame.
        home: Per leg model, (6,) deflection at home (d = 0).
        thrust: The thrust [N], for the titles.
    """
    fig = new_figure((10.0, 4.0))
    left, right = fig.subplots(1, 2)
    width = 0.8 / max(len(home), 1)
    for k, (name, dx) in enumerate(home.items()):
        x = np.arange(3) + (k - (len(home) - 1) / 2) * width
        bars = left.bar(x, dx[:3] * 1e6, width, label=name)
        left.bar_label(bars, fmt="%.3f", fontsize=7)
    left.set_xticks(np.arange(3), [f"tip {c}" for c in _COMPONENTS])
    left.set_ylabel("displacement [um]")
    left.set_title(f"{thrust:g} N thrust at home")
    left.axhline(0.0, color="0.5", lw=0.8)
    left.legend(fontsize=8)
    for name, dx in deflections.items():
        right.plot(
            np.degrees(tilts), np.linalg.norm(dx[:, :3], axis=1) * 1e6, label=f"{name}: |displacement|"
        )
    right.set_xlabel("drill tilt alpha [deg] (beta = 0, tip at its home height)")
    right.set_ylabel("tip displacement [um]")
    right.set_title("over the drill tilt")
    right.legend(fontsize=8)
    right.grid(alpha=0.3)
    return fig
