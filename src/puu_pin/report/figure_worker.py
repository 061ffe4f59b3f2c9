"""The process that draws a study's PNG files: figures or plots in on stdin, their bytes out on stdout.

Started by :class:`puu_pin.report.figure_writer.FigureWriter`: forked from the study's process
where fork exists (it then has the plot modules and the data's classes already imported, and
imports matplotlib once), else run as a script (``python figure_worker.py``) that imports
matplotlib, and what a plot needs when it unpickles one. Each message is a 4-byte big-endian
length and a pickle: in, ``(index, request)`` with ``request`` a pickle (made once, in the
study's process or its lane) of ``(path, dpi, bbox_inches, figure)`` (a matplotlib figure,
drawn) or ``(path, dpi, PLOT, (function, args, kwargs))`` (a plot function, pickled by module
and qualified name, and its data: the figure is built here, :func:`plot_bytes`); out,
``(index, error, data)`` with ``error`` ``None`` and ``data`` the file's bytes once drawn, else
the one-line reason and ``None`` (the parent then draws that figure itself). The parent writes
every file (:mod:`puu_pin.output_files`: whole, never through a link); the worker writes none.
The worker ignores SIGINT: a terminal's Ctrl-C goes to the whole process group and the parent
handles it. It ends when its stdin closes, which also happens when the parent dies in any
way (even SIGKILL), so it cannot outlive the study.
"""

from __future__ import annotations

import io
import os
import pickle
import signal
import struct
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, BinaryIO

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_LENGTH = struct.Struct(">I")

PLOT = "plot"
"""The ``bbox_inches`` field of a message that carries a plot to build, not a figure."""


def figure_request(figure: Figure, path: str | os.PathLike, dpi: float, bbox_inches: str | None) -> tuple:
    """The request that draws a built ``figure`` to ``path``'s format (:func:`request_bytes`)."""
    return (str(path), dpi, bbox_inches, figure)


def plot_request(
    function: Callable[..., Figure], args: tuple, kwargs: dict[str, Any], path: str | os.PathLike, dpi: float
) -> tuple:
    """The request that builds ``function(*args, **kwargs)`` where it is drawn (:func:`request_bytes`)."""
    return (str(path), dpi, PLOT, (function, tuple(args), dict(kwargs)))


def write_frame(stream: BinaryIO, blob: bytes) -> None:
    """Write one length-prefixed message (an already pickled value) to ``stream`` and flush it."""
    stream.write(_LENGTH.pack(len(blob)) + blob)
    stream.flush()


def write_message(stream: BinaryIO, value: object) -> None:
    """Write one length-prefixed pickle to ``stream`` and flush it."""
    write_frame(stream, pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))


def read_message(stream: BinaryIO) -> object | None:
    """Read one length-prefixed pickle from ``stream``; ``None`` at the end of the stream."""
    head = stream.read(_LENGTH.size)
    if len(head) < _LENGTH.size:
        return None
    (size,) = _LENGTH.unpack(head)
    blob = stream.read(size)
    if len(blob) < size:
        return None
    # only ever from the study process that started this one, over its own pipe
    return pickle.loads(blob)


def figure_format(path: str) -> str:
    """The file format of ``path`` by its suffix (``"png"`` without one), as ``savefig`` names it."""
    return os.path.splitext(path)[1].lstrip(".").lower() or "png"


PNG_COMPRESS_LEVEL = 3
"""zlib level of the PNGs :func:`png_bytes` writes. Measured on the study's 18 figures (11.3
megapixels, written as RGB): level 6 (Pillow's default) 0.54 s and 1414 kB, level 3 0.36 s and
1490 kB, level 1 0.35 s and 1545 kB; matplotlib's own RGBA files at level 6 were 1569 kB."""


def png_bytes(figure: Figure, dpi: float, bbox_inches: str | None = None) -> bytes:
    """The PNG file of ``figure`` at ``dpi``, as ``figure.savefig(format="png")`` draws it, drawn once.

    ``savefig`` draws a figure twice when it has a layout engine or ``bbox_inches="tight"``:
    once with rendering disabled (to lay it out and measure it), then for the pixels. Here the
    figure is drawn once: its layout engine is executed at the file's dpi, the tight box is
    measured on the renderer after it (the text extents it computes are cached for the draw),
    and the figure is drawn with the layout engine off, as ``savefig`` draws it the second time.
    The pixels are the same as ``savefig``'s (tested on the study's figures); an opaque image
    is written as RGB (its alpha is 255 everywhere) at
    :data:`PNG_COMPRESS_LEVEL`, which is smaller and faster than the RGBA file at Pillow's
    default level. Anything this route does not cover (another canvas than Agg, a ``bbox_inches``
    other than ``None`` and ``"tight"``, savefig's colours or transparency changed in
    ``rcParams``) goes to ``savefig``.
    """
    import matplotlib as mpl
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = figure.canvas
    plain = all(mpl.rcParams[f"savefig.{key}"] == "auto" for key in ("facecolor", "edgecolor"))
    if (
        type(canvas) is not FigureCanvasAgg
        or bbox_inches not in (None, "tight")
        or not plain
        or mpl.rcParams["savefig.transparent"]
    ):
        return _savefig_bytes(figure, "png", dpi, bbox_inches)
    try:  # the helpers print_figure uses (private: a matplotlib without them gets savefig)
        from matplotlib import _tight_bbox, cbook

        setattr_cm, adjust_bbox, no_layout = cbook._setattr_cm, _tight_bbox.adjust_bbox, figure._cm_set
    except (ImportError, AttributeError):
        return _savefig_bytes(figure, "png", dpi, bbox_inches)
    engine = figure.get_layout_engine()
    with setattr_cm(figure, dpi=dpi), setattr_cm(canvas, _device_pixel_ratio=1, _is_saving=True):
        if engine is not None and figure.axes:  # laid out at the file's dpi, as Figure.draw does
            try:
                engine.execute(figure)
            except ValueError:  # as Figure.draw: a layout that cannot be done is left out
                pass
        restore = None
        if bbox_inches == "tight":
            renderer = canvas.get_renderer()
            box = figure.get_tightbbox(renderer).padded(mpl.rcParams["savefig.pad_inches"])
            restore = adjust_bbox(figure, box, renderer, canvas.fixed_dpi)
        try:
            with no_layout(layout_engine="none"):  # laid out above, as in print_figure
                canvas.draw()
            return _encode_png(canvas.buffer_rgba(), dpi)
        finally:
            if restore is not None:
                restore()


def _encode_png(rgba: memoryview, dpi: float) -> bytes:
    """A PNG file of an (H, W, 4) uint8 image, RGB when it is opaque, with matplotlib's metadata."""
    import matplotlib as mpl
    import numpy as np
    from PIL import Image, PngImagePlugin

    pixels = np.asarray(rgba)
    image = Image.frombuffer("RGBA", (pixels.shape[1], pixels.shape[0]), pixels, "raw", "RGBA", 0, 1)
    if bool((pixels[..., 3] == 255).all()):
        image = image.convert("RGB")
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", f"Matplotlib version{mpl.__version__}, https://matplotlib.org/")
    buffer = io.BytesIO()
    image.save(buffer, format="png", dpi=(dpi, dpi), pnginfo=info, compress_level=PNG_COMPRESS_LEVEL)
    return buffer.getvalue()


def _savefig_bytes(figure: Figure, file_format: str, dpi: float, bbox_inches: str | None) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format=file_format, dpi=dpi, bbox_inches=bbox_inches)
    return buffer.getvalue()


def figure_bytes(figure: Figure, path: str, dpi: float, bbox_inches: str | None = None) -> bytes:
    """The file ``path`` of ``figure`` (its format by suffix): :func:`png_bytes` for a PNG, else savefig."""
    file_format = figure_format(path)
    if file_format == "png":
        return png_bytes(figure, dpi, bbox_inches)
    return _savefig_bytes(figure, file_format, dpi, bbox_inches)


def fitted_bbox(figure: Figure) -> str | None:
    """The study's ``bbox_inches`` for ``figure``: ``None`` with a constrained or fixed layout, else tight.

    A figure without a layout engine is cropped to its artists; a constrained layout already fits
    every label inside the figure, and a fixed one (``plots.canvas.new_figure(layout="fixed")``,
    matplotlib's ``PlaceHolderLayoutEngine``: placed by hand, to be written whole) has room for
    them by its margins, so the tight box, which costs another pass over all text extents, is
    skipped for both.
    """
    from matplotlib.layout_engine import ConstrainedLayoutEngine, PlaceHolderLayoutEngine

    whole = isinstance(figure.get_layout_engine(), ConstrainedLayoutEngine | PlaceHolderLayoutEngine)
    return None if whole else "tight"


def plot_bytes(
    function: Callable[..., Figure], args: tuple, kwargs: dict[str, Any], path: str, dpi: float
) -> bytes:
    """The file ``path`` of the figure ``function(*args, **kwargs)`` builds, cropped by :func:`fitted_bbox`.

    The same bytes in the worker and in the study's process (same function, data, matplotlib).
    """
    figure = function(*args, **kwargs)
    return figure_bytes(figure, path, dpi, fitted_bbox(figure))


def request_bytes(path: str, dpi: float, bbox_inches: str | None, what: object) -> bytes:
    """The file of one message's request: a plot built (``bbox_inches`` :data:`PLOT`) or a figure drawn."""
    if bbox_inches == PLOT:
        return plot_bytes(*what, path, dpi)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(what)  # an unpickled figure has no canvas: Agg, as plots.canvas.new_figure
    return figure_bytes(what, path, dpi, bbox_inches)


def serve(source: BinaryIO, sink: BinaryIO) -> None:
    """Write each figure or plot read from ``source`` and reply on ``sink``, until ``source`` ends."""
    import matplotlib.backends.backend_agg  # noqa: F401  (imported before the first figure comes)

    while True:
        message = read_message(source)
        if message is None:
            return
        index, request = message
        try:
            error, data = None, request_bytes(*pickle.loads(request))
        except Exception as failure:  # the parent draws this figure itself and meets the error
            error, data = f"{type(failure).__name__}: {failure}", None
        write_message(sink, (index, error, data))


def main() -> None:
    """Entry point of the worker process run as a script."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    serve(sys.stdin.buffer, sys.stdout.buffer)


def forked_main(source: int, sink: int) -> None:
    """Entry point of the worker forked from the study's process: serve on the pipe ends given, then exit.

    Never returns (``os._exit``: no atexit handler or finalizer of the study runs here). Its
    standard streams are put on ``/dev/null`` and every other inherited descriptor is closed, so
    that no pipe of the study's caller or other processes stays open here; the inherited heap is
    frozen out of the garbage collector's passes (:func:`gc.freeze`), as the study freezes its own.
    """
    status = 1
    try:
        import gc

        gc.freeze()
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        # its standard streams on /dev/null, as the script's stderr: a pipe the study's caller
        # reads (its stdout) ends with the study, not with this process
        null = os.open(os.devnull, os.O_RDWR)
        for fd in {0, 1, 2} - {source, sink}:  # a pipe end is 0-2 when the study had those closed
            os.dup2(null, fd)
        for name in os.listdir("/proc/self/fd") if os.path.isdir("/proc/self/fd") else ():
            fd = int(name)
            if fd > 2 and fd not in (source, sink, null):
                try:
                    os.close(fd)
                except OSError:  # the listing's own descriptor, already closed
                    pass
        with os.fdopen(source, "rb") as inbox, os.fdopen(sink, "wb") as outbox:
            serve(inbox, outbox)
        status = 0
    finally:
        os._exit(status)


if __name__ == "__main__":
    main()
