"""The ``puu-pin`` command line: one entry point, one module per subcommand.

Layer: CLI, the top. Subcommands live in :mod:`puu_pin.cli`; each module there defines
``register(subparsers)``, which adds its parser and sets ``run`` (``args -> exit code``) as the
parser default. To add a subcommand, write its module and add its name to :data:`COMMANDS`.

Errors a user can cause (a :class:`~puu_pin.DesignError` or any other ``ValueError``) print one
line on stderr and exit with status 2, like argparse's own usage errors; no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from puu_pin.exceptions import PuuPinError
from puu_pin.version import __version__

COMMANDS: tuple[str, ...] = (
    "info", "urdf", "study", "view", "paper_check", "dynamics", "workspace", "claims", "plan", "sweep",
    "optimize",
)
"""Modules of :mod:`puu_pin.cli`, in the order ``--help`` lists them."""

USAGE_ERROR = 2
"""Exit status for bad input (argparse uses the same)."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="puu-pin",
        description="The 3-PUU bone-drilling parallel manipulator as a closed-loop Pinocchio model.",
        epilog="Design values given with --set are SI (m, rad, kg); append mm or deg to use those.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        importlib.import_module(f"{__package__}.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``puu-pin`` with ``argv`` (default ``sys.argv[1:]``) and return the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version and argparse's usage errors
        return stop.code if isinstance(stop.code, int) else (0 if stop.code is None else USAGE_ERROR)
    try:
        return int(args.run(args) or 0)
    except (PuuPinError, ValueError) as error:
        print(f"puu-pin {args.command}: error: {error}", file=sys.stderr)
        return USAGE_ERROR


if __name__ == "__main__":
    sys.exit(main())
