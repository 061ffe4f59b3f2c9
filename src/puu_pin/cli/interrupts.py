"""Interrupts of a ``puu-pin`` command: Ctrl-C (SIGINT) and SIGTERM end it with one line.

Python turns SIGINT into :class:`KeyboardInterrupt`; :func:`terminate_as_interrupt` makes SIGTERM
raise :class:`~puu_pin.stop_signals.Terminated`, a :class:`KeyboardInterrupt` too, and notes
both (a raise that lands in a finalizer is dropped by Python; the note is not), so both unwind
the same way: every ``with`` block and ``finally`` runs (the meshcat server is stopped, a study
marks its report interrupted, a Dask cluster is closed), then :func:`puu_pin.cli.main.main`
prints one line and returns :func:`exit_status` (130 for SIGINT, 143 for SIGTERM, the shell's
128 + signal number).
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from collections.abc import Iterator
from types import FrameType

from puu_pin.stop_signals import Terminated, clear, note


def exit_status(interrupt: KeyboardInterrupt) -> int:
    """The shell's exit status for ``interrupt``: 128 + the signal number (SIGINT: 130)."""
    return 128 + getattr(interrupt, "signum", int(signal.SIGINT))


CLOSED_PIPE_STATUS = 128 + int(getattr(signal, "SIGPIPE", 13))  # 13 on every POSIX system
"""The exit status of a command whose output pipe was closed (141, as a shell shows SIGPIPE)."""


def closed_pipe() -> int:
    """After a :class:`BrokenPipeError` on stdout (``puu-pin plan ... | head -1``): end quietly.

    The reader is gone, so nothing more is printed: stdout is pointed at the null device (the
    interpreter's last flush at exit would otherwise raise again and print a traceback), and the
    status is :data:`CLOSED_PIPE_STATUS`. Output files are written whole or not at all, so none is
    left half-written by the error.
    """
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)
    except (OSError, ValueError):  # no file descriptor behind sys.stdout (a test's capture)
        pass
    return CLOSED_PIPE_STATUS


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    note(signum)  # kept, in case this raise lands in a finalizer and Python drops it
    raise Terminated(signum)


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    note(signum)
    raise KeyboardInterrupt  # what Python's own SIGINT handler raises


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises Terminated and SIGINT KeyboardInterrupt, each noted first.

    The notes (:mod:`puu_pin.stop_signals`) are cleared on entry and exit. Main thread only,
    else a no-op. A SIGINT that the caller ignores (``SIG_IGN``, as a background job's) stays ignored.
    """
    try:
        previous_term = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread: leave the signals alone
        yield
        return
    previous_int = signal.getsignal(signal.SIGINT)
    if previous_int is signal.default_int_handler:
        signal.signal(signal.SIGINT, _raise_interrupt)
    clear()
    try:
        yield
    finally:
        clear()
        signal.signal(signal.SIGTERM, previous_term)
        if previous_int is signal.default_int_handler:
            signal.signal(signal.SIGINT, previous_int)
