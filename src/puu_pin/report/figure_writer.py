"""A study's PNG files built and written on the second core while the study computes the next section.

Building and drawing a figure (matplotlib's artists, layout, text extents and Agg rasterising)
is about 40 % of a quick study, and it needs nothing the study computes afterwards.
:class:`FigureWriter` starts a worker process (:mod:`puu_pin.report.figure_worker`; a second
forked one when requests wait while it draws) and hands it each plot
(:meth:`FigureWriter.submit_plot`: the plot function, by module and qualified name, and its
data, pickled; the worker builds the figure) or figure (:meth:`FigureWriter.submit`,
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
    figure_bytes,
    figure_request,
    forked_main,
    plot_request,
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


def workers_wanted() -> int:
    """How many figure workers to allow: two (forked, the second only when requests wait).

    ``PUU_PIN_FIGURE_WORKERS=1`` keeps one. With one core there is no worker at all
    (:func:`worker_wanted`).
    """
    text = os.environ.get("PUU_PIN_FIGURE_WORKERS", "").strip()
    return 1 if text == "1" else 2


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


class _Lane:
    """One worker, its two threads and how many requests it was sent and has not answered."""

    def __init__(self, process: subprocess.Popen | _Forked) -> None:
        self.process = process
        self.in_flight = 0
        self.threads: list[threading.Thread] = []


class FigureWriter:
    """Writes figures to PNG files, in worker processes when there are any.

    Use :meth:`submit_plot` for each plot (or :meth:`submit` for a figure already built),
    :meth:`written` or :meth:`finish` before reading a file, :meth:`abort` on an interrupt and
    :meth:`close` at the end.

    With two workers (forked only), the second is forked when a request waits while the first
    draws, and a worker is sent a request only when idle: the next goes to the free one.

    Args:
        use_worker: Start a worker process (default: :func:`worker_wanted`).
        fork: Fork the worker from this process (default: :func:`fork_available`), else start
            it as a script.
        workers: At most this many workers (default: :func:`workers_wanted`).
    """

    def __init__(
        self, use_worker: bool | None = None, fork: bool | None = None, workers: int | None = None
    ) -> None:
        self._lanes: list[_Lane] = []
        # Pickled figures not yet taken by a sender, oldest first; a study waiting for the last
        # ones draws from the newest end itself (finish), so both processes draw at the end.
        self._outbox: collections.deque[tuple[int, bytes]] = collections.deque()
        self._closing = False
        self._in_flight = 0  # taken by the senders, not answered yet: a worker is busy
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
        self._fork = fork_available() if fork is None else fork
        wanted = workers_wanted() if workers is None else workers
        self._max_workers = max(1, wanted) if self._fork else 1
        if use_worker if use_worker is not None else worker_wanted():
            self._start()

    @property
    def _process(self) -> subprocess.Popen | _Forked | None:  # the first worker
        return self._lanes[0].process if self._lanes else None

    def _start(self) -> None:
        try:
            if self._fork:  # the plot modules and their data's classes come imported
                process: subprocess.Popen | _Forked = _Forked()
            else:  # matplotlib, and only what a plot's unpickling imports
                process = subprocess.Popen(
                    script_command(_WORKER, "main"),
                    stdin=subprocess.PIPE,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.DEVNULL,
                )
        except OSError:  # no (further) worker: what the others do not draw is drawn here
            return
        lane = _Lane(process)
        lane.threads = [
            threading.Thread(target=self._send, args=(lane,), daemon=True, name="puu-pin figure sender"),
            threading.Thread(target=self._receive, args=(lane,), daemon=True, name="puu-pin figure replies"),
        ]
        with self._changed:
            self._lanes.append(lane)
        for thread in lane.threads:
            thread.start()

    @property
    def worker_pid(self) -> int | None:
        """The first worker's process id, or ``None`` when figures are drawn in this process."""
        return None if self._process is None else self._process.pid

    @property
    def worker_pids(self) -> list[int]:
        """Every worker's process id, the first first."""
        return [lane.process.pid for lane in self._lanes]

    def _send(self, lane: _Lane) -> None:
        # A thread: a pickled figure (0.1-1.3 MB) or plot's data fills the pipe while the worker
        # draws the previous one; with two workers, only an idle worker's: the free one draws next.
        stdin = lane.process.stdin
        assert stdin is not None
        limit = 1 if self._max_workers > 1 else None
        while True:
            with self._changed:
                while not self._closing and (
                    not self._outbox or (limit is not None and lane.in_flight >= limit)
                ):
                    self._changed.wait()
                if not self._outbox or self._dead:
                    break
                _, blob = self._outbox.popleft()
                lane.in_flight += 1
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

    def _receive(self, lane: _Lane) -> None:
        assert lane.process.stdout is not None
        while (reply := read_message(lane.process.stdout)) is not None:
            index, error, data = reply
            if error is None:
                entry = self._pending.get(index)
                try:
                    write_bytes(entry[1], data, root=entry[2])
                except (OSError, TypeError) as failure:  # drawn again in finish(), which meets the error
                    error = str(failure)
            with self._changed:
                (self._refused if error else self._written).add(index)
                lane.in_flight -= 1
                self._in_flight -= 1
                self._changed.notify_all()
        self._mark_dead()
        if not self._closing:  # a worker died: the others are stopped, finish() draws the rest here
            self._kill_all()

    def _mark_dead(self) -> None:
        with self._changed:
            self._dead = True
            self._changed.notify_all()

    def _kill_all(self) -> None:
        for lane in list(self._lanes):
            try:
                lane.process.kill()
            except OSError:  # ended already
                pass

    def submit(
        self, fig: Figure, path: Path, dpi: int, bbox_inches: str | None, root: str | Path | None = None
    ) -> int:
        """Write ``fig`` to ``path`` (:func:`save_figure` with ``dpi``, ``bbox_inches``, ``root``), soon.

        Returns:
            The figure's number, for :meth:`written` and :meth:`finish`.
        """
        return self._submit(figure_request(fig, path, dpi, bbox_inches), path, root)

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
        return self._submit(plot_request(function, args, kwargs, path, dpi), path, root)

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
            more = (
                len(self._lanes) < self._max_workers
                and not self._closing
                and self._outbox  # a request waits
                and all(lane.in_flight for lane in self._lanes)
            )
        if more:
            self._start()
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

        While it waits for a busy single worker, this process draws the newest figures the worker
        has not been sent yet (it takes the oldest first), when it has matplotlib imported already
        (a figure built by its caller, a fallback); with two workers, the second is that help.
        It does not import matplotlib for that: the import (about 0.4 s of CPU) is
        what the figure process saves it. An idle worker is left to take the next one.
        """
        while True:
            with self._changed:
                if index in self._written or index in self._refused or self._dead:
                    break
                helps = self._outbox and self._in_flight and self._max_workers == 1
                helps = helps and "matplotlib.figure" in sys.modules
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
        """Stop the workers now (an interrupt); :meth:`finish` then draws what they left here."""
        if not self._lanes:
            return
        self._mark_dead()
        self._kill_all()
        for lane in list(self._lanes):
            lane.process.wait()
        # A file a worker confirmed is complete (it replies after savefig returns); any other
        # it may have left half written, and finish() writes it again here.
        self._end_sender()
        self._join()

    def close(self) -> None:
        """End the workers once they have written everything submitted, and wait for them."""
        if not self._lanes:
            return
        self._end_sender()
        deadline = time.monotonic() + _CLOSE_TIMEOUT_S
        for lane in list(self._lanes):
            try:
                lane.process.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                lane.process.kill()
                lane.process.wait()
        self._join()

    def _end_sender(self) -> None:
        # the senders send what is left, then close the workers' input
        with self._changed:
            self._closing = True
            self._changed.notify_all()

    def _join(self) -> None:
        # The processes have ended: their threads stop at once (end of output, closed input).
        for lane in list(self._lanes):
            for thread in lane.threads:
                thread.join(timeout=5.0)
            for stream in (lane.process.stdin, lane.process.stdout):
                if stream is not None and not any(t.is_alive() for t in lane.threads):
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
        return self._keep(figure_request(fig, path, dpi, bbox_inches), path, root)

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
        return self._keep(plot_request(function, args, kwargs, path, dpi), path, root)

    def _keep(self, request: tuple, path: Path, root: str | Path | None) -> int:
        index = self._count
        self._count += 1
        blob = pickled(request)
        if blob is None:
            write_bytes(path, request_bytes(*request), root=root)
        self.requests[index] = (blob, Path(path), root)
        return index


__all__ = ["DeferredWriter", "FigureWriter", "fork_available", "pickled", "save_figure"]
__all__ += ["worker_wanted", "workers_wanted"]
