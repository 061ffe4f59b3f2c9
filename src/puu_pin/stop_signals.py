"""Stop signals (Ctrl-C, SIGTERM) that Python would drop: noted on arrival, raised again later.

A signal's Python handler runs in the main thread between two bytecodes. When those bytecodes
belong to a finalizer (a ``__del__``, a weakref or garbage-collector callback), the exception
the handler raises is printed as "Exception ignored" and dropped, and the command would run on
as if no signal had come. So the CLI's handlers (:mod:`puu_pin.cli.interrupts`) note each
signal here before they raise; a long loop calls :func:`raise_noted` where stopping is clean
(the study, before each section), and the CLI checks :func:`noted` after its command returns.
An interrupt that did unwind is the same signal: the CLI clears the note when it handles it.

The lowest layer (standard library only), so that every layer may call it.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator

_noted: list[int] = []
"""Signal numbers noted and not yet raised again or cleared, oldest first."""


class Terminated(KeyboardInterrupt):
    """SIGTERM (or another stop signal), raised like Ctrl-C so that the same clean-up runs.

    Attributes:
        signum: The signal's number.
    """

    def __init__(self, signum: int = signal.SIGTERM) -> None:
        self.signum = int(signum)
        super().__init__(f"signal {self.signum}")


def note(signum: int) -> None:
    """Note that signal ``signum`` arrived (called by the handler, before it raises)."""
    _noted.append(int(signum))


def noted() -> int | None:
    """The last noted signal's number, or None."""
    return _noted[-1] if _noted else None


def clear() -> None:
    """Forget the noted signals (their interrupt was handled)."""
    _noted.clear()


def raise_noted() -> None:
    """Raise the interrupt of the last noted signal, if any, and forget the notes.

    Raises:
        KeyboardInterrupt: For SIGINT, as Python's own handler raises it.
        Terminated: For any other noted signal (SIGTERM).
    """
    signum = noted()
    if signum is None:
        return
    clear()
    raise KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum)


def interrupt_behind(error: BaseException) -> KeyboardInterrupt | None:
    """The interrupt that caused ``error`` (itself, or along its causes and contexts), or None."""
    seen: set[int] = set()
    link: BaseException | None = error
    while link is not None and id(link) not in seen:
        if isinstance(link, KeyboardInterrupt):
            return link
        seen.add(id(link))
        link = link.__cause__ or link.__context__
    return None


@contextlib.contextmanager
def unwrapped_interrupts() -> Iterator[None]:
    """Within the block, an exception caused by an interrupt is raised as that interrupt.

    Raises:
        KeyboardInterrupt: The interrupt behind an exception of the block (see
            :func:`interrupt_behind`); exceptions without one pass unchanged.
    """
    try:
        yield
    except Exception as error:
        interrupt = interrupt_behind(error)
        if interrupt is None:
            raise
        raise interrupt from None
