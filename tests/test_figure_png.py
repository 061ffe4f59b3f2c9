"""The study's PNG route (``figure_worker.png_bytes``, one draw) against matplotlib's ``savefig``.

The contract: the same pixels and the same image size as ``savefig(format="png")`` with the same
dpi and ``bbox_inches``, for every kind of figure the study draws (constrained layout, a tight box
around labels and legends outside the axes, colour bars, 3D axes, dense scatter plots), an RGB
file when the figure is opaque and RGBA when it is not, the figure left as it was, and
``savefig`` itself for what the route does not cover.
"""

from __future__ import annotations

import io

import matplotlib as mpl
import numpy as np
import pytest
from PIL import Image

from puu_pin.report.figure_worker import PNG_COMPRESS_LEVEL, figure_bytes, png_bytes
from puu_pin.report.figure_writer import save_figure
from puu_pin.report.plots.canvas import new_figure


def _pixels(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


def _savefig(fig, dpi, bbox_inches) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi, bbox_inches=bbox_inches)
    return buffer.getvalue()


def _curves(layout, seed=0):
    rng = np.random.default_rng(seed)
    fig = new_figure((6, 3.5), layout=layout)
    left, right = fig.subplots(1, 2)
    left.plot(np.cumsum(rng.normal(size=400)), label="a walk")
    left.set_xlabel("sample")
    left.set_ylabel(r"$\tau$ [N m]")
    left.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))  # outside the axes
    image = right.imshow(rng.random((30, 40)), aspect="auto", cmap="viridis")
    fig.colorbar(image, ax=right, label=r"$1/\kappa$")
    right.set_title("a map")
    fig.suptitle("curves and a map")
    return fig


def _cloud(layout, seed=1):
    rng = np.random.default_rng(seed)
    fig = new_figure((5, 4), layout=layout)
    ax = fig.add_subplot(projection="3d")
    points = rng.normal(size=(5000, 3))
    art = ax.scatter(*points.T, c=points[:, 2], s=2, cmap="plasma")
    fig.colorbar(art, ax=ax, shrink=0.6, label="z [mm]")
    ax.set_xlabel("x [mm]")
    return fig


def _grid(layout, seed=2):
    rng = np.random.default_rng(seed)
    fig = new_figure((7, 5), layout=layout)
    for k, ax in enumerate(fig.subplots(2, 3).flat):
        ax.scatter(rng.random(3000), rng.random(3000), s=1, alpha=0.4)
        ax.set_title(f"panel {k}")
    fig.legend(["points"], loc="outside lower center" if layout == "constrained" else "lower center")
    return fig


CASES = [
    (build, layout, bbox)
    for build in (_curves, _cloud, _grid)
    for layout, bbox in (
        ("constrained", None),
        (None, "tight"),
        (None, None),
        ("tight", "tight"),
        ("constrained", "tight"),
        ("fixed", None),  # placed by hand (new_figure(layout="fixed")), written whole
    )
]


@pytest.mark.parametrize(("build", "layout", "bbox"), CASES)
def test_one_draw_gives_savefigs_pixels(build, layout, bbox):
    reference = _savefig(build(layout), 90, bbox)
    fig = build(layout)
    data = png_bytes(fig, 90, bbox)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    ours, theirs = _pixels(data), _pixels(reference)
    assert ours.shape == theirs.shape
    assert np.array_equal(ours, theirs)
    image = Image.open(io.BytesIO(data))
    assert image.mode == "RGB"  # opaque: no alpha channel
    assert image.info["dpi"] == pytest.approx((90, 90), abs=0.01)
    assert image.info["Software"].startswith("Matplotlib version")


def test_the_figure_is_left_as_it_was_and_draws_again_the_same():
    fig = _curves(None)
    size, dpi = tuple(fig.get_size_inches()), fig.dpi
    first = png_bytes(fig, 80, "tight")
    assert tuple(fig.get_size_inches()) == size and fig.dpi == dpi
    assert fig.get_layout_engine() is None
    assert png_bytes(fig, 80, "tight") == first
    # a constrained layout starts from the positions of the last one (savefig's second file of
    # such a figure differs from its first): a second file is savefig's second file
    constrained, twin = _curves("constrained"), _curves("constrained")
    engine = constrained.get_layout_engine()
    first, twin_first = png_bytes(constrained, 80), _savefig(twin, 80, None)
    assert constrained.get_layout_engine() is engine and constrained.dpi == dpi
    assert np.array_equal(_pixels(first), _pixels(twin_first))
    assert np.array_equal(_pixels(png_bytes(constrained, 80)), _pixels(_savefig(twin, 80, None)))


def test_a_transparent_figure_keeps_its_alpha():
    def build():
        fig = _curves("constrained")
        fig.patch.set_alpha(0.0)
        return fig

    data = png_bytes(build(), 70)
    assert Image.open(io.BytesIO(data)).mode == "RGBA"
    assert np.array_equal(_pixels(data), _pixels(_savefig(build(), 70, None)))


def test_what_the_route_does_not_cover_is_savefigs_own_file(tmp_path):
    with mpl.rc_context({"savefig.facecolor": "#f0e0d0"}):
        assert png_bytes(_curves(None), 60, "tight") == _savefig(_curves(None), 60, "tight")
    with mpl.rc_context({"savefig.transparent": True}):
        assert png_bytes(_curves(None), 60) == _savefig(_curves(None), 60, None)
    svg = figure_bytes(_curves("constrained"), "figure.svg", 60)
    assert svg.lstrip().startswith(b"<?xml") and b"<svg" in svg
    path = save_figure(_curves("constrained"), tmp_path / "f.png", 60)
    assert np.array_equal(_pixels(path.read_bytes()), _pixels(_savefig(_curves("constrained"), 60, None)))


def test_the_compression_level_is_a_valid_zlib_level():
    assert 0 <= PNG_COMPRESS_LEVEL <= 9
