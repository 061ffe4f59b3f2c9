"""A study's PNG files built and written on the second core while the study computes the next section.

Building and drawing a figure (matplotlib's artists, layout, text extents and Agg rasterising)
is about 40 % of a quick study, and it needs nothing the study computes afterwards.
:class:`FigureWriter` starts one worker process (:mod:`puu_pin.report.figure_worker`) and hands
it each plot (:meth:`FigureWriter.submit_plot`: the plot function, by module and qualified
name, and its data, pickled; the worker builds the figure) or figure (:meth:`FigureWriter.submit`,
pickled); the study keeps computing and only waits for a file when the report needs its bytes
(and while it waits for a busy worker, it draws the newest figures not yet sent itself). A plot
built and drawn in the worker gives the same PNG bytes as built and drawn in the study's process
(same function, data, matplotlib, fonts and settings; tested), and anything the worker cannot
do (a plot or figure that does not pickle, an error while building or drawing, a worker that
died or never started) is built and drawn in the study's process as before, so the files and
the report do not depend on the worker. On the worker path the study's process never imports
matplotlib.

The worker is forked from the study's process where fork exists (Linux): it then has the plot
modules and the classes of their data already imported and pays only matplotlib's import; else
it is started as a script (:func:`puu_pin.script_command.script_command`). It is used when at
least two cores are available to this process and ``PUU_PIN_FIGURE_PROCESS`` is not ``0``.
"""

from __future__ import annotations

import collections
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from puu_pin.output_files import write_bytes
from puu_pin.report.figure_worker import (
    PLOT,
    figure_bytes,
    forked_main,
    read_message,
    request_bytes,
    write_frame,
)
from puu_pin.script_command import script_command

if TYPE_CHECKING:
    from matplotlib.figure import Figure

_WORKER = Path(__file__).with_name("figure_worker.py")
_CLOSE_TIMEOUT_S = 30.0
"""How long :meth:`FigureWriter.close` waits for an idle worker to end before killing it."""


def save_figure(
    fig: Figure, path: str | Path, dpi: int, bbox_inches: str | None = None, root: str | Path | None = None
) -> Path:
    """Write ``fig`` to ``path``, drawn as ``savefig`` draws it, whole and never through a link.

    The bytes are :func:`~puu_pin.report.figure_worker.figure_bytes` (a PNG drawn once), the
    file :func:`puu_pin.output_files.write_bytes`.
    """
    return write_bytes(path, figure_bytes(fig, str(path), dpi, bbox_inches), root=root)


def worker_wanted() -> bool:
    """Whether a figure process pays: two or more cores for this process, and not switched off."""
    if os.environ.get("PUU_PIN_FIGURE_PROCESS", "1").strip() == "0":
        return False
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return cores >= 2


def pickled(request: tuple) -> bytes | None:
    """``request`` pickled for the figure process, or None when it does not pickle (then drawn here)."""
    try:
        return pickle.dumps(request, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:  # a lambda, an open file, a local class: anything pickle refuses
        return None


def fork_available() -> bool:
    """Whether the worker can be forked from this process (Linux; macOS's frameworks break in a fork)."""
    return hasattr(os, "fork") and sys.platform.startswith("linux")


class _Forked:
    """A forked worker, with the part of :class:`subprocess.Popen` the writer uses."""

    def __init__(self) -> None:
        source, self._inbox = os.pipe()  # the worker reads source; this process writes its inbox
        self._outbox, sink = os.pipe()
        pid = os.fork()
        if pid == 0:  # the worker: never returns
            forked_main(source, sink)
        os.close(source)
        os.close(sink)
        self.pid = pid
        self.returncode: int | None = None
        self.stdin = os.fdopen(self._inbox, "wb")
        self.stdout = os.fdopen(self._outbox, "rb")

    def poll(self) -> int | None:
        if self.returncode is None:
            try:
                pid, status = os.waitpid(self.pid, os.WNOHANG)
            except ChildProcessError:  # reaped elsewhere
                pid, status = self.pid, 0
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def kill(self) -> None:
        if self.poll() is None:
            os.kill(self.pid, signal.SIGKILL)

    def wait(self, timeout: float | None = None) -> int:
        deadline = None if timeout is None else time.monotonic() + timeout
        while self.poll() is None:
            if deadline is not None and time.monotonic() > deadline:
                raise subprocess.TimeoutExpired("figure worker", timeout)
            time.sleep(0.01)
        return self.returncode


class FigureWriter:
    """Writes figures to PNG files, in a worker process when there is one.

    Use :meth:`submit_plot` for each plot (or :meth:`submit` for a figure already built),
    :meth:`written` or :meth:`finish` before reading a file, :meth:`abort` on an interrupt and
    :meth:`close` at the end.

    Args:
        use_worker: Start a worker process (default: :func:`worker_wanted`).
        fork: Fork the worker from this process (default: :func:`fork_available`), else start
            it as a script.
    """

    def __init__(self, use_worker: bool | None = None, fork: bool | None = None) -> None:
        self._process: subprocess.Popen | _Forked | None = None
        # Pickled figures not yet taken by the sender, oldest first; a study waiting for the last
        # ones draws from the newest end itself (finish), so both processes draw at the end.
        self._outbox: collections.deque[tuple[int, bytes]] = collections.deque()
        self._closing = False
        self._in_flight = 0  # taken by the sender, not answered yet: the worker is busy
        self._changed = threading.Condition()
        # per figure not confirmed yet: its pickled request (what it draws here: the data as it
        # was when submitted), its path and root
        self._pending: dict[int, tuple[bytes, Path, str | Path | None]] = {}
        self._written: set[int] = set()
        self._refused: set[int] = set()
        self._dead = False
        self._count = 0
        self.drawn_here = 0
        """How many figures this process drew itself (none could be sent, or it took them while
        waiting for the worker)."""
        self._threads: list[threading.Thread] = []
        if use_worker if use_worker is not None else worker_wanted():
            self._start(fork_available() if fork is None else fork)

    def _start(self, fork: bool) -> None:
        try:
            if fork:  # the plot modules and their data's classes come imported
                self._process = _Forked()
            else:  # matplotlib, and only what a plot's unpickling imports
                self._process = subprocess.Popen(
                    script_command(_WORKER, "main"),
                    stdin=subprocess.PIPE,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.DEVNULL,
                )
        except OSError:  # no worker: every figure is drawn here
            self._process = None
            return
        self._threads = [
            threading.Thread(target=self._send, daemon=True, name="puu-pin figure sender"),
            threading.Thread(target=self._receive, daemon=True, name="puu-pin figure replies"),
        ]
        for thread in self._threads:
            thread.start()

    @property
    def worker_pid(self) -> int | None:
        """The worker's process id, or ``None`` when figures are drawn in this process."""
        return None if self._process is None else self._process.pid

    def _send(self) -> None:
        # A thread: a pickled figure (0.1-1.3 MB) or plot's data fills the pipe while the worker
        # draws the previous one.
        assert self._process is not None and self._process.stdin is not None
        stdin = self._process.stdin
        while True:
            with self._changed:
                while not self._outbox and not self._closing:
                    self._changed.wait()
                if not self._outbox:
                    break
                _, blob = self._outbox.popleft()
                self._in_flight += 1
            try:
                write_frame(stdin, blob)
            except (OSError, ValueError):  # the worker is gone: what it did not confirm is drawn here
                self._mark_dead()
                return
        try:
            stdin.close()
        except OSError:
            pass

    def _receive(self) -> None:
        assert self._process is not None and self._process.stdout is not None
        while (reply := read_message(self._process.stdout)) is not None:
            index, error, data = reply
            if error is None:
                entry = self._pending.get(index)
                try:
                    write_bytes(entry[1], data, root=entry[2])
                except (OSError, TypeError) as failure:  # drawn again in finish(), which meets the error
                    error = str(failure)
            with self._changed:
                (self._refused if error else self._written).add(index)
                self._in_flight -= 1
                self._changed.notify_all()
        self._mark_dead()

    def _mark_dead(self) -> None:
        with self._changed:
            self._dead = True
            self._changed.notify_all()

    def submit(
        self, fig: Figure, path: Path, dpi: int, bbox_inches: str | None, root: str | Path | None = None
    ) -> int:
        """Write ``fig`` to ``path`` (:func:`save_figure` with ``dpi``, ``bbox_inches``, ``root``), soon.

        Returns:
            The figure's number, for :meth:`written` and :meth:`finish`.
        """
        return self._submit((str(path), dpi, bbox_inches, fig), path, root)

    def submit_plot(
        self,
        function: Callable[..., Figure],
        args: tuple,
        kwargs: dict[str, Any],
        path: Path,
        dpi: int,
        root: str | Path | None = None,
    ) -> int:
        """Write the figure ``function(*args, **kwargs)`` builds to ``path``, soon, built in the worker.

        The file is :func:`~puu_pin.report.figure_worker.plot_bytes`'s (cropped by
        :func:`~puu_pin.report.figure_worker.fitted_bbox`), wherever it is built: in the worker
        when the function (by module and qualified name) and its data pickle, else here.

        Returns:
            The figure's number, for :meth:`written` and :meth:`finish`.
        """
        return self._submit((str(path), dpi, PLOT, (function, tuple(args), dict(kwargs))), path, root)

    def _submit(self, request: tuple, path: Path, root: str | Path | None) -> int:
        blob = pickled(request) if self._process is not None and not self._dead else None
        if blob is None:  # no worker, or what does not pickle: drawn here, as before
            index = self._new_index()
            write_bytes(path, request_bytes(*request), root=root)
            self._written.add(index)
            return index
        return self.submit_pickled(blob, path, root)

    def submit_pickled(self, request: bytes | None, path: Path, root: str | Path | None = None) -> int:
        """Write the file of a request pickled elsewhere (:class:`DeferredWriter`), soon.

        Args:
            request: The pickled request, or None when its file is written already.
            path: The file.
            root: The output folder ``path`` must stay inside.

        Returns:
            The figure's number, for :meth:`written` and :meth:`finish`.
        """
        index = self._new_index()
        if request is None:
            self._written.add(index)
            return index
        self._pending[index] = (request, Path(path), root)
        if self._process is None or self._dead:
            self._draw_here(index)
            return index
        frame = pickle.dumps((index, request), protocol=pickle.HIGHEST_PROTOCOL)
        with self._changed:
            self._outbox.append((index, frame))
            self._changed.notify_all()
        return index

    def _new_index(self) -> int:
        index = self._count
        self._count += 1
        return index

    def written(self, index: int) -> bool:
        """Whether figure ``index``'s file is complete (never waits)."""
        with self._changed:
            return index in self._written

    def finish(self, index: int) -> None:
        """Wait until figure ``index``'s file is complete; draw it here if the worker did not.

        While it waits for a busy worker, this process draws the newest figures the worker has
        not been sent yet (it takes the oldest first), when it has matplotlib imported already
        (a figure built by its caller, a fallback): then the last figures are drawn by both
        processes. It does not import matplotlib for that: the import (about 0.4 s of CPU) is
        what the figure process saves it. An idle worker is left to take the next one.
        """
        while True:
            with self._changed:
                if index in self._written or index in self._refused or self._dead:
                    break
                helps = self._outbox and self._in_flight and "matplotlib.figure" in sys.modules
                stolen = self._outbox.pop()[0] if helps else None
                if stolen is None:
                    self._changed.wait(timeout=0.2)  # a timeout: Ctrl-C is handled between waits
                    continue
            self._draw_here(stolen)
        with self._changed:
            done = index in self._written
        if not done:
            self._draw_here(index)
        self._pending.pop(index, None)

    def _draw_here(self, index: int) -> None:
        """Draw figure ``index`` in this process (not sent, refused, or the worker is gone)."""
        entry = self._pending.get(index)
        if entry is not None:
            blob, path, root = entry
            request = pickle.loads(blob)  # as the worker would have: the data as submitted
            write_bytes(path, request_bytes(*request), root=root)
            self.drawn_here += 1
        with self._changed:
            self._written.add(index)
            self._changed.notify_all()

    def abort(self) -> None:
        """Stop the worker now (an interrupt); :meth:`finish` then draws what it left here."""
        process = self._process
        if process is None:
            return
        self._mark_dead()
        if process.poll() is None:
            process.kill()
        process.wait()
        # A file the worker confirmed is complete (it replies after savefig returns); any other
        # it may have left half written, and finish() writes it again here.
        self._end_sender()
        self._join()

    def close(self) -> None:
        """End the worker once it has written everything submitted, and wait for it."""
        process = self._process
        if process is None:
            return
        self._end_sender()
        try:
            process.wait(timeout=_CLOSE_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        self._join()

    def _end_sender(self) -> None:
        # the sender sends what is left, then closes the worker's input
        with self._changed:
            self._closing = True
            self._changed.notify_all()

    def _join(self) -> None:
        # The process has ended: both threads stop at once (end of its output, closed input).
        for thread in self._threads:
            thread.join(timeout=5.0)
        assert self._process is not None
        for stream in (self._process.stdin, self._process.stdout):
            if stream is not None and not any(t.is_alive() for t in self._threads):
                try:
                    stream.close()
                except OSError:
                    pass


class DeferredWriter:
    """A writer that keeps its requests for the study's :class:`FigureWriter` (the lane's process).

    The study's second lane (:mod:`puu_pin.report.lane`) is forked from the study's process and
    does not share its figure writer's threads and pipe; with this writer it hands its plots
    and figures, pickled, back with each section, and the study's process passes them to its
    figure process (:meth:`FigureWriter.submit_pickled`), so the lane neither builds nor draws
    them (nor imports matplotlib). What does not pickle is drawn here at once, and only its
    file goes back.
    """

    def __init__(self) -> None:
        self.requests: dict[int, tuple[bytes | None, Path, str | Path | None]] = {}
        """By figure number: the pickled request (None: its file is written), its path and root."""
        self._count = 0

    def submit(
        self, fig: Figure, path: Path, dpi: int, bbox_inches: str | None, root: str | Path | None = None
    ) -> int:
        """Keep ``fig`` for :meth:`FigureWriter.submit`'s file; returns its number."""
        return self._keep((str(path), dpi, bbox_inches, fig), path, root)

    def submit_plot(
        self,
        function: Callable[..., Figure],
        args: tuple,
        kwargs: dict[str, Any],
        path: Path,
        dpi: int,
        root: str | Path | None = None,
    ) -> int:
        """Keep a plot for :meth:`FigureWriter.submit_plot`'s file; returns its number."""
        return self._keep((str(path), dpi, PLOT, (function, tuple(args), dict(kwargs))), path, root)

    def _keep(self, request: tuple, path: Path, root: str | Path | None) -> int:
        index = self._count
        self._count += 1
        blob = pickled(request)
        if blob is None:
            write_bytes(path, request_bytes(*request), root=root)
        self.requests[index] = (blob, Path(path), root)
        return index


__all__ = ["DeferredWriter", "FigureWriter", "fork_available", "pickled", "save_figure", "worker_wanted"]
