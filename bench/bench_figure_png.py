"""The study's PNGs drawn once (``figure_worker.png_bytes``) against matplotlib's ``savefig``.

Run: ``python bench/bench_figure_png.py [--full] [--repeats 1]``

Runs ``puu-pin study --quick`` (``--full``: the default study) in this process with the figure
process off, keeping every figure the study draws (pickled, as the figure process receives
them). Then each figure, unpickled afresh for each route, is written by ``savefig`` (the route
before: two draws for a layout engine or a tight box, RGBA at Pillow's default zlib level) and
by :func:`puu_pin.report.figure_worker.png_bytes`, in alternating order; printed per figure: the
CPU seconds of each, the file sizes, and whether the decoded pixels are equal. Then the totals
and their ratio, measured in the same run.
"""

from __future__ import annotations

import argparse
import io
import os
import pickle
import sys
import tempfile
import time

import numpy as np


def _capture(full: bool, folder: str) -> list[bytes]:
    """Run the study; the pickled ``(path, dpi, bbox_inches, figure)`` of each of its figures."""
    os.environ["PUU_PIN_FIGURE_PROCESS"] = "0"
    from puu_pin import Design
    from puu_pin.report import figure_writer, study
    from puu_pin.report.figure_worker import fitted_bbox

    kept: list[bytes] = []
    submit, submit_plot = figure_writer.FigureWriter.submit, figure_writer.FigureWriter.submit_plot

    def keep(self, fig, path, dpi, bbox_inches, root=None):
        kept.append(pickle.dumps((str(path), dpi, bbox_inches, fig), protocol=pickle.HIGHEST_PROTOCOL))
        return submit(self, fig, path, dpi, bbox_inches, root)

    def keep_plot(self, function, args, kwargs, path, dpi, root=None):
        # the sections hand over plots (ctx.plot): the figure as the figure process builds it
        fig = function(*args, **kwargs)
        kept.append(pickle.dumps((str(path), dpi, fitted_bbox(fig), fig), protocol=pickle.HIGHEST_PROTOCOL))
        return submit_plot(self, function, args, kwargs, path, dpi, root)

    figure_writer.FigureWriter.submit, figure_writer.FigureWriter.submit_plot = keep, keep_plot
    try:
        study.run_study(Design(), folder, quick=not full, progress=False)
    finally:
        figure_writer.FigureWriter.submit, figure_writer.FigureWriter.submit_plot = submit, submit_plot
    return kept


def _pixels(data: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="the default study instead of --quick")
    parser.add_argument("--repeats", type=int, default=1, help="passes over the figures")
    args = parser.parse_args()
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from puu_pin.report.figure_worker import png_bytes

    def savefig(fig, dpi, bbox):
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=dpi, bbox_inches=bbox)
        return buffer.getvalue()

    with tempfile.TemporaryDirectory() as folder:
        blobs = _capture(args.full, folder)
    routes = {"savefig": savefig, "png_bytes": png_bytes}
    cpu = dict.fromkeys(routes, 0.0)
    size = dict.fromkeys(routes, 0)
    all_equal = True
    k = 0
    for repeat in range(args.repeats):
        for blob in blobs:
            order = list(routes) if k % 2 == 0 else list(routes)[::-1]
            k += 1
            data, seconds = {}, {}
            for name in order:
                path, dpi, bbox, fig = pickle.loads(blob)
                FigureCanvasAgg(fig)
                start = time.process_time()
                data[name] = routes[name](fig, dpi, bbox)
                seconds[name] = time.process_time() - start
                cpu[name] += seconds[name]
                if repeat == 0:
                    size[name] += len(data[name])
            equal = bool(np.array_equal(_pixels(data["savefig"]), _pixels(data["png_bytes"])))
            all_equal &= equal
            if repeat == 0:
                print(
                    f"{os.path.basename(path):28s} savefig {seconds['savefig']:.3f} s "
                    f"{len(data['savefig']) / 1024:6.0f} kB, png_bytes {seconds['png_bytes']:.3f} s "
                    f"{len(data['png_bytes']) / 1024:6.0f} kB, same pixels {equal}"
                )
    print(
        f"{len(blobs)} figures x {args.repeats}: "
        f"savefig {cpu['savefig']:.2f} s CPU, {size['savefig'] / 1024:.0f} kB; "
        f"png_bytes {cpu['png_bytes']:.2f} s CPU, {size['png_bytes'] / 1024:.0f} kB; "
        f"ratio {cpu['png_bytes'] / cpu['savefig']:.2f}; all pixels equal: {all_equal}; "
        f"load {os.getloadavg()[0]:.1f}"
    )
    sys.exit(0 if all_equal else 1)


if __name__ == "__main__":
    main()
