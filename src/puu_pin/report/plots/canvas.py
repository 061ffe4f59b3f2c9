"""The one way figures are made: matplotlib's Agg canvas, no pyplot state, the user's backend untouched.

matplotlib is imported by :func:`new_figure`, on the first figure: a study whose figures are
built in its figure process (:meth:`puu_pin.report.context.StudyContext.plot`) imports the
plot modules but never matplotlib.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from puu_pin.output_files import write_bytes
from puu_pin.report.figure_worker import figure_bytes

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def new_figure(size: tuple[float, float] = (8.0, 6.0), layout: str | None = "constrained") -> Figure:
    """A figure of ``size`` inches on its own Agg canvas (never shown, safe in threads and servers)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def save(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` (PNG, PDF or SVG by suffix) and return the path."""
    path = Path(path)
    # a PNG drawn once (figure_bytes); written whole, replacing (never following) a link
    return write_bytes(path, figure_bytes(fig, str(path), dpi))
