"""The study's figures are laid out readably: every text inside the file, none on another, no axes squashed.

This is the contract a layout engine (matplotlib's constrained layout) promised and that the
figures' fixed layouts (``plots.canvas.new_figure(layout="fixed")``: placed by hand, drawn
once, not cropped) must keep, checked on every figure of a real (quick) study, laid out and
drawn as ``figure_worker.png_bytes`` draws it:

- every visible text (tick labels, axis labels, titles, legends, colorbar labels, bar labels)
  lies inside the file's pixels (the figure, or the tight box for a cropped figure);
- no text overlaps another text (by more than :data:`OVERLAP_PX` pixels each way) or the
  plotting area of an axes it does not belong to;
- a 3D axes' tick and axis labels are placed by its projection, not by a layout: they are left
  out (its title is checked);
- each plotting axes (not a colorbar) covers at least :data:`MIN_SHARE` of its share of the
  figure (the figure's area divided by the number of plotting axes), so a layout that shrinks a
  plot fails.

The checker is shown to fail on deliberately bad layouts first.
"""

from __future__ import annotations

import os
import pickle

import numpy as np
import pytest

import puu_pin

OVERLAP_PX = 1.0
"""Texts may touch: boxes overlapping by at most this many pixels in either direction pass."""

MIN_SHARE = 0.25
"""Least area of a plotting axes, as a fraction of the figure's area over its plotting axes."""

STUDY_FIGURES = (
    "actuator_curves.png", "singularity_maps.png", "dynamics_feed.png", "drilling_plan_dynamics.png",
    "workspace_slices.png", "workspace_reasons.png", "workspace_cloud.png", "paper_fig5.png",
    "accuracy_deflection.png", "accuracy_budget.png", "accuracy_calibration.png",
    "sweep_paper_studies.png", "drill_fits.png", "drill_forces.png", "drill_tip.png",
    "drill_temperature.png", "drill_dose.png",
)  # fmt: skip
"""The figures of ``puu-pin study --quick`` drawn by a plot function (the full study adds the
drilling directions, which the quick one leaves out)."""


def _axes_axes(ax) -> list:
    """The axes' axis objects (x, y and, in 3D, z)."""
    return [axis for axis in (ax.xaxis, ax.yaxis, getattr(ax, "zaxis", None)) if axis is not None]


def _texts(fig, renderer) -> list:
    """(text, its box in pixels) of every text drawn in ``fig`` after a draw: of the tick labels,
    those of ticks drawn only."""
    from matplotlib.text import Text

    # the boxes first: _update_ticks moves a 3D axis's labels back to 2D places
    shown = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    boxes = [(t, t.get_window_extent(renderer)) for t in shown]
    labels, drawn, projected = set(), set(), set()
    for ax in fig.axes:
        for axis in _axes_axes(ax):
            for tick in [*axis.majorTicks, *axis.minorTicks]:
                labels.update((id(tick.label1), id(tick.label2)))
                if ax.name == "3d":
                    projected.update((id(tick.label1), id(tick.label2), id(axis.label)))
            for tick in axis._update_ticks():  # the ticks inside the view, as Axis.draw draws
                drawn.update((id(tick.label1), id(tick.label2)))
    return [(t, b) for t, b in boxes if id(t) not in projected and (id(t) not in labels or id(t) in drawn)]


def _owner(text, fig):
    """The axes ``text`` belongs to: its own, or for a tick label the polar axes whose tick it is.

    A tick label's ``axes`` is unset, so it may lie on no plotting area; a polar axes is the
    exception, its angle and radius labels are placed inside its (square) box by design.
    """
    if text.axes is not None:
        return text.axes
    for ax in fig.axes:
        if ax.name == "polar":
            for axis in _axes_axes(ax):
                ticks = [*axis.majorTicks, *axis.minorTicks]
                if any(text is tick.label1 or text is tick.label2 for tick in ticks):
                    return ax
    return None


def _overlap(a, b) -> bool:
    """Whether two boxes overlap by more than OVERLAP_PX both ways."""
    return min(a.x1, b.x1) - max(a.x0, b.x0) > OVERLAP_PX and min(a.y1, b.y1) - max(a.y0, b.y0) > OVERLAP_PX


def layout_faults(fig, renderer, canvas_box, min_share: float = MIN_SHARE) -> list[str]:
    """What breaks the contract in ``fig`` drawn on ``renderer`` into ``canvas_box`` (pixels); [] if none."""
    faults = []
    boxes = _texts(fig, renderer)
    x0, y0, x1, y1 = canvas_box.extents
    for t, b in boxes:
        if b.x0 < x0 - 1 or b.y0 < y0 - 1 or b.x1 > x1 + 1 or b.y1 > y1 + 1:
            where = f"at {np.round(b.extents)} leaves the file {np.round(canvas_box.extents)}"
            faults.append(f"text {t.get_text()!r} {where}")
    for i, (t, b) in enumerate(boxes):
        faults += [
            f"text {t.get_text()!r} overlaps text {s.get_text()!r}"
            for s, c in boxes[i + 1 :]
            if _overlap(b, c)
        ]
    areas = [(ax, ax.get_window_extent(renderer)) for ax in fig.axes]
    for t, b in boxes:
        faults += [
            f"text {t.get_text()!r} lies on the plotting area of another axes ({ax.get_title() or ax.name})"
            for ax, a in areas if ax is not _owner(t, fig) and _overlap(b, a)
        ]  # fmt: skip
    plots = [(ax, a) for ax, a in areas if not hasattr(ax, "_colorbar")]
    share = fig.bbox.width * fig.bbox.height / max(len(plots), 1)
    faults += [
        f"axes {ax.get_title() or type(ax).__name__!r} covers {a.width * a.height / share:.2f} of its share"
        for ax, a in plots if a.width * a.height < min_share * share
    ]  # fmt: skip
    return faults


def drawn(fig, dpi: float, bbox_inches: str | None):
    """``fig`` laid out and drawn as ``figure_worker.png_bytes`` draws it; (renderer, the file's box)."""
    import matplotlib as mpl

    fig.set_dpi(dpi)
    engine = fig.get_layout_engine()
    if engine is not None and fig.axes:
        engine.execute(fig)
    fig.set_layout_engine("none")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    if bbox_inches == "tight":
        from matplotlib.transforms import Bbox

        box = fig.get_tightbbox(renderer).padded(mpl.rcParams["savefig.pad_inches"])
        return renderer, Bbox(box.get_points() * dpi)
    return renderer, fig.bbox


def study_figure(request: bytes):
    """The figure of one captured request, built; (figure, dpi, bbox_inches)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from puu_pin.report.figure_worker import PLOT, fitted_bbox

    _path, dpi, bbox_inches, what = pickle.loads(request)
    if bbox_inches == PLOT:
        function, args, kwargs = what
        fig = function(*args, **kwargs)
        return fig, dpi, fitted_bbox(fig)
    FigureCanvasAgg(what)
    return what, dpi, bbox_inches


@pytest.fixture(scope="module")
def study_requests(tmp_path_factory) -> dict[str, bytes]:
    """The pickled request of every figure of a quick study, by file name (all drawn here)."""
    from puu_pin.report import figure_writer, study

    kept: dict[str, bytes] = {}
    draw = figure_writer.request_bytes

    def keep(path, dpi, bbox_inches, what):
        kept[os.path.basename(path)] = pickle.dumps((path, dpi, bbox_inches, what))
        return draw(path, dpi, bbox_inches, what)

    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("PUU_PIN_FIGURE_PROCESS", "0")  # every figure through request_bytes here
        patch.setattr(figure_writer, "request_bytes", keep)
        study.run_study(puu_pin.Design(), tmp_path_factory.mktemp("study"), quick=True, progress=False)
    return kept


def _bad(name: str, requests: dict[str, bytes], **adjust):
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    fig, dpi, _ = study_figure(requests[name])
    fig.set_layout_engine(PlaceHolderLayoutEngine(adjust_compatible=True, colorbar_gridspec=False))
    fig.subplots_adjust(**adjust)
    return fig, dpi


@pytest.mark.parametrize(
    "adjust, fault",
    [
        ({"left": 0.0, "bottom": 0.0, "right": 1.0, "top": 1.0}, "leaves the file"),
        ({"wspace": 0.0}, "another axes"),
        ({"left": 0.45, "right": 0.55}, "of its share"),
    ],
)
def test_the_checker_fails_a_bad_layout(study_requests, adjust, fault):
    fig, dpi = _bad("accuracy_calibration.png", study_requests, **adjust)
    renderer, box = drawn(fig, dpi, None)
    faults = layout_faults(fig, renderer, box)
    assert any(fault in f for f in faults), faults


def test_the_checker_fails_overlapping_texts(study_requests):
    fig, dpi, bbox = study_figure(study_requests["accuracy_deflection.png"])
    left = fig.axes[0]
    left.set_title(left.get_ylabel() + " " + left.get_ylabel(), loc="left")
    left.set_title("overlapping the left title", loc="center")
    renderer, box = drawn(fig, dpi, bbox)
    assert any("overlaps text" in f for f in layout_faults(fig, renderer, box))


def test_the_drill_directions_keep_the_layout_contract():
    """The full study's one figure the quick study leaves out, on a map of its shape (4 x 8)."""
    from puu_pin.analysis import DirectionMap
    from puu_pin.report.figure_worker import fitted_bbox
    from puu_pin.report.plots.drilling import direction_map_figure

    polar, azimuth = np.radians([0.0, 15.0, 30.0, 45.0]), np.radians(np.arange(0.0, 360.0, 45.0))
    feasible = np.random.default_rng(0).random((4, 8)) < 0.6
    clearance = np.where(feasible, np.random.default_rng(1).uniform(1e-3, 2e-2, (4, 8)), np.nan)
    reason = np.where(feasible, "ok", "collision").astype(object)
    dmap = DirectionMap(np.zeros(3), 0.02, polar, azimuth, feasible, clearance, reason)
    fig = direction_map_figure(dmap)
    renderer, box = drawn(fig, 110, fitted_bbox(fig))
    assert layout_faults(fig, renderer, box) == []


def test_every_study_figure_is_checked(study_requests):
    assert sorted(study_requests) == sorted(STUDY_FIGURES)


@pytest.mark.parametrize("name", STUDY_FIGURES)
def test_a_study_figure_keeps_the_layout_contract(study_requests, name):
    fig, dpi, bbox = study_figure(study_requests[name])
    renderer, box = drawn(fig, dpi, bbox)
    assert layout_faults(fig, renderer, box) == []
