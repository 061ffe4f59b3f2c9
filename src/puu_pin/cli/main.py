"""The ``puu-pin`` command line: one entry point, one module per subcommand.

Each module of :mod:`puu_pin.cli` for a subcommand ends with ``COMMAND``, a
:class:`~puu_pin.cli.command.Command` (its name, help, own options and ``run(args, design)``); the
design options are added to every one. To add a subcommand, write its module and add its
``COMMAND`` to :data:`SUBCOMMANDS`.

Errors a user can cause (a :class:`~puu_pin.DesignError` or any other ``ValueError``) print one
line on stderr and exit with status 2, like argparse's own usage errors; no traceback. Ctrl-C and
SIGTERM print one line and exit with 130 and 143 (:mod:`puu_pin.cli.interrupts`); a closed
output pipe ends the command quietly with 141.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Sequence
from typing import NoReturn

from puu_pin.cli.command import Command
from puu_pin.cli.commands import (
    accuracy,
    claims,
    drill,
    dynamics,
    info,
    optimize,
    paper_check,
    plan,
    study,
    sweep,
    urdf,
    view,
    workspace,
)
from puu_pin.cli.interrupts import closed_pipe, exit_status, terminate_as_interrupt
from puu_pin.exceptions import PuuPinError
from puu_pin.stop_signals import raise_noted, unwrapped_interrupts
from puu_pin.version import __version__

SUBCOMMANDS: tuple[Command, ...] = (
    info.COMMAND,
    urdf.COMMAND,
    study.COMMAND,
    view.COMMAND,
    paper_check.COMMAND,
    dynamics.COMMAND,
    drill.COMMAND,
    workspace.COMMAND,
    claims.COMMAND,
    plan.COMMAND,
    sweep.COMMAND,
    optimize.COMMAND,
    accuracy.COMMAND,
)
"""Every subcommand, in the order ``--help`` lists them."""

COMMANDS: tuple[str, ...] = tuple(command.name for command in SUBCOMMANDS)
"""The names of :data:`SUBCOMMANDS`, as typed after ``puu-pin``."""

USAGE_ERROR = 2
"""Exit status for bad input (argparse uses the same)."""


class OneLineParser(argparse.ArgumentParser):
    """argparse's parser whose usage errors are one line (the usage text stays in ``--help``)."""

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: error: MESSAGE`` and the pointer to ``--help`` on one line; exit 2."""
        self.exit(USAGE_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


_NEGATIVE = re.compile(r"^-\.?\d")
"""A value that starts like a negative number (``-5,5,5``, ``-.5mm``), not like an option."""


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--opt -5,5,5`` -> ``--opt=-5,5,5``: argparse reads a negative list as an unknown option.

    argparse accepts ``-5`` after an option but not ``-5,5,5`` or ``-5mm`` (it only knows plain
    negative numbers); joined with ``=`` the value reaches the option's own check, whose message
    names what is valid.
    """
    out: list[str] = []
    items = list(argv)
    k = 0
    while k < len(items):
        item = items[k]
        if item.startswith("--") and "=" not in item and k + 1 < len(items) and _NEGATIVE.match(items[k + 1]):
            out.append(f"{item}={items[k + 1]}")
            k += 2
            continue
        out.append(item)
        k += 1
    return out


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand of :data:`SUBCOMMANDS`."""
    parser = OneLineParser(
        prog="puu-pin",
        description="The 3-PUU bone-drilling parallel manipulator as a closed-loop Pinocchio model.",
        epilog="Design values given with --set are SI (m, rad, kg); append mm or deg to use those.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for command in SUBCOMMANDS:
        command.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``puu-pin`` with ``argv`` (default ``sys.argv[1:]``) and return the exit status.

    A closed output pipe (``puu-pin plan ... | head -1``) ends any command quietly with 141.
    """
    try:
        status = _main(argv)
        sys.stdout.flush()  # here, not at exit: a closed pipe is met inside the handler below
    except BrokenPipeError:
        return closed_pipe()
    return status


def _main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
    except SystemExit as stop:  # --help, --version and argparse's usage errors
        return stop.code if isinstance(stop.code, int) else (0 if stop.code is None else USAGE_ERROR)
    try:
        # A signal met inside a compiled kernel may come back as the SystemError it caused.
        with terminate_as_interrupt(), unwrapped_interrupts():
            status = int(args.run(args) or 0)
            raise_noted()  # a signal whose raise Python dropped (in a finalizer) still stops
            return status
    except (PuuPinError, ValueError) as error:
        print(f"puu-pin {args.command}: error: {error}", file=sys.stderr)
        return USAGE_ERROR
    except KeyboardInterrupt as interrupt:  # Ctrl-C, or SIGTERM (Terminated): one line, 128 + signal
        print(f"puu-pin {args.command}: interrupted", file=sys.stderr)
        return exit_status(interrupt)


if __name__ == "__main__":
    sys.exit(main())
