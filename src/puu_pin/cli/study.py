"""``puu-pin study``: the main job, a full study of a design with an HTML report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from puu_pin.cli.args import add_design_arguments, design_from_args


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``study`` subcommand to ``puu-pin``."""
    parser = subparsers.add_parser(
        "study",
        help="run the full study of a design and write out/report.html",
        description="Write the description files, kinematics, paper checks, workspace, dynamics and a "
        "3D scene of a design into DIR, with a self-contained report.html. A section that fails is "
        "reported and the others still run; the exit status is then 1.",
    )
    parser.add_argument("--out", type=Path, default=Path("out"), metavar="DIR", help="output directory")
    parser.add_argument("--quick", action="store_true", help="smaller grids and trajectories")
    parser.add_argument(
        "--only", action="append", metavar="SECTION", help="run only this section (repeatable)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_design_arguments(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``puu-pin study``; returns the exit status."""
    from puu_pin.report.study import run_study

    report, sections = run_study(
        design_from_args(args), args.out, quick=args.quick, progress=not args.no_progress, only=args.only
    )
    failed = [s for s in sections if s.error]
    for section in sections:
        state = f"FAILED: {section.error}" if section.error else "ok"
        print(f"{section.title:<24} {state}")
    print(f"report    {report}")
    if failed:
        print(f"puu-pin study: {len(failed)} section(s) failed; the report shows the rest", file=sys.stderr)
        return 1
    return 0
