"""Interrupts of a ``puu-pin`` command: Ctrl-C (SIGINT) and SIGTERM end it with one line.

Python turns SIGINT into :class:`KeyboardInterrupt`; :func:`terminate_as_interrupt` makes SIGTERM
raise :class:`Terminated`, a :class:`KeyboardInterrupt` too, so both unwind the same way: every
``with`` block and ``finally`` runs (the meshcat server is stopped, a study marks its report
interrupted, a Dask cluster is closed), then :func:`puu_pin.cli.main.main` prints one line and
returns :func:`exit_status` (130 for SIGINT, 143 for SIGTERM, the shell's 128 + signal number).
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from types import FrameType


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that the same clean-up runs.

    Attributes:
        signum: The signal's number.
    """

    def __init__(self, signum: int = signal.SIGTERM) -> None:
        self.signum = int(signum)
        super().__init__(f"signal {self.signum}")


def exit_status(interrupt: KeyboardInterrupt) -> int:
    """The shell's exit status for ``interrupt``: 128 + the signal number (SIGINT: 130)."""
    return 128 + getattr(interrupt, "signum", int(signal.SIGINT))


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Terminated` (main thread only; else a no-op)."""
    try:
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread: leave the signal alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
