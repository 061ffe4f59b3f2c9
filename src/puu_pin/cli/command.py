"""A ``puu-pin`` subcommand as data: its name, help, own options and run; the design options are added.

Each command module ends with ``COMMAND = Command(...)``; :mod:`puu_pin.cli.main` lists them.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass

from puu_pin.cli.args import add_design_arguments, design_from_args
from puu_pin.cli.outputs import check_outputs
from puu_pin.design import Design
from puu_pin.exceptions import AsBuiltUnsupportedError

AS_BUILT_COMMANDS = "puu-pin info, urdf, dynamics and workspace"
"""The commands that take a design with deviations, as the refusals of the others name them."""


def _no_options(parser: argparse.ArgumentParser) -> None:
    """A command without options of its own (only the design's)."""


class _DescribedHelp(argparse.Action):
    """``-h, --help`` that computes the description first (it may need a layer slow to import)."""

    def __init__(self, option_strings: list[str], dest: str, describe: Callable[[], str], help: str):
        super().__init__(
            option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, nargs=0, help=help
        )
        self.describe = describe

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        parser.description = self.describe()
        parser.print_help()
        parser.exit()


@dataclass(frozen=True)
class Command:
    """A subcommand of ``puu-pin``.

    Attributes:
        name: The word on the command line.
        help: Its line in ``puu-pin --help``.
        description: Its paragraph in ``puu-pin NAME --help``, or a function returning it, called
            only for that help (for a text that needs a heavy layer, e.g. the criteria names).
        run: ``run(args, design) -> exit status``, with the design of ``--design`` and ``--set``.
        options: Adds the command's own arguments to its parser (the design's come after them).
        aliases: Other spellings of ``name`` that are accepted.
        as_built: Whether the command handles a design with deviations (a ``[deviations]``
            table); the others refuse one rather than answer for the nominal robot.
        as_built_reason: Why a command that refuses deviations cannot take them (its one-line
            error says so).
    """

    name: str
    help: str
    description: str | Callable[[], str]
    run: Callable[[argparse.Namespace, Design], int]
    options: Callable[[argparse.ArgumentParser], None] = _no_options
    aliases: tuple[str, ...] = ()
    as_built: bool = False
    as_built_reason: str = "its analyses are of the CAD design"

    def register(self, subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
        """Add the subcommand's parser to ``subparsers``, with ``args.run`` set to :meth:`execute`."""
        lazy = callable(self.description)
        parser = subparsers.add_parser(
            self.name,
            aliases=list(self.aliases),
            help=self.help,
            description=None if lazy else self.description,
            add_help=not lazy,
        )
        if lazy:
            parser.add_argument(
                "-h",
                "--help",
                action=_DescribedHelp,
                describe=self.description,
                help="show this help message and exit",
            )
        self.options(parser)
        add_design_arguments(parser)
        parser.set_defaults(run=self.execute)
        return parser

    def execute(self, args: argparse.Namespace) -> int:
        """Run the command on parsed arguments; returns the exit status.

        The output paths (``--out``, ``--csv``, ``--export``) are checked first, before the design
        or anything else is built (:func:`~puu_pin.cli.outputs.check_outputs`).
        """
        check_outputs(args)
        design = design_from_args(args)
        if design.as_built and not self.as_built:
            raise AsBuiltUnsupportedError(
                f"puu-pin {self.name}",
                f"{self.as_built_reason}: drop the [deviations] table ({AS_BUILT_COMMANDS} take one)",
            )
        return self.run(args, design)
