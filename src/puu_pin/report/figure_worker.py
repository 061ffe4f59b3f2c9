"""The process that writes a study's PNG files: pickled figures in on stdin, one reply each on stdout.

Run as a script (``python figure_worker.py``) by :class:`puu_pin.report.figure_writer.FigureWriter`,
so that it imports matplotlib only, not puu_pin. Each message is a 4-byte big-endian length and a
pickle: in, ``(index, path, dpi, bbox_inches, figure)``; out, ``(index, error)`` with ``error``
``None`` once the file is written, else the one-line reason (the parent then draws that figure
itself). The worker ignores SIGINT: a terminal's Ctrl-C goes to the whole process group and the
parent handles it. It ends when its stdin closes, which also happens when the parent dies in any
way (even SIGKILL), so it cannot outlive the study.
"""

from __future__ import annotations

import pickle
import signal
import struct
import sys
from typing import BinaryIO

_LENGTH = struct.Struct(">I")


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


def serve(source: BinaryIO, sink: BinaryIO) -> None:
    """Write each figure read from ``source`` and reply on ``sink``, until ``source`` ends."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    while True:
        message = read_message(source)
        if message is None:
            return
        index, path, dpi, bbox_inches, figure = message
        try:
            FigureCanvasAgg(figure)  # as puu_pin.report.plots.canvas.new_figure: Agg, no pyplot
            figure.savefig(path, dpi=dpi, bbox_inches=bbox_inches)
            error = None
        except Exception as failure:  # the parent draws this figure itself and meets the error
            error = f"{type(failure).__name__}: {failure}"
        write_message(sink, (index, error))


def main() -> None:
    """Entry point of the worker process."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    serve(sys.stdin.buffer, sys.stdout.buffer)


if __name__ == "__main__":
    main()
