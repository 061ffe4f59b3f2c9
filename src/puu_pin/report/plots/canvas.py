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
    """A figure of ``size`` inches on its own Agg canvas (never shown, safe in threads and servers).

    Args:
        size: Width and height [inch].
        layout: A matplotlib layout (``"constrained"``, ``None``: cropped to its artists when
            written, :func:`~puu_pin.report.figure_worker.fitted_bbox`), or ``"fixed"``: the
            axes placed by hand (:func:`fixed_margins`), written whole, never measured or
            cropped (matplotlib's ``PlaceHolderLayoutEngine``), which costs the least to draw.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if layout == "fixed":
        from matplotlib.layout_engine import PlaceHolderLayoutEngine

        fig = Figure(figsize=size)
        fig.set_layout_engine(PlaceHolderLayoutEngine(adjust_compatible=True, colorbar_gridspec=False))
    else:
        fig = Figure(figsize=size, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def fixed_margins(
    fig: Figure,
    grid: tuple[int, int],
    left: float,
    right: float,
    bottom: float,
    top: float,
    wgap: float = 0.0,
    hgap: float = 0.0,
) -> None:
    """Place ``fig``'s ``grid`` (rows, columns) of subplots by its margins and gaps [inch].

    Margins from the figure's edges to the plotting areas (room for tick labels, axis labels,
    titles, legends outside), gaps between neighbouring plotting areas; a colorbar made with
    ``fig.colorbar(..., ax=...)`` afterwards takes its room out of the axes it belongs to.
    """
    rows, cols = grid
    width, height = fig.get_size_inches()
    axes_width = (width - left - right - (cols - 1) * wgap) / cols
    axes_height = (height - bottom - top - (rows - 1) * hgap) / rows
    fig.subplots_adjust(
        left=left / width,
        right=1.0 - right / width,
        bottom=bottom / height,
        top=1.0 - top / height,
        wspace=wgap / axes_width,
        hspace=hgap / axes_height,
    )


def save(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path`` (PNG, PDF or SVG by suffix) and return the path."""
    path = Path(path)
    # a PNG drawn once (figure_bytes); written whole, replacing (never following) a link
    return write_bytes(path, figure_bytes(fig, str(path), dpi))
