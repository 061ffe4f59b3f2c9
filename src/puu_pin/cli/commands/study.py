"""``puu-pin study``: the main job, a full study of a design with an HTML report."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from puu_pin.cli.command import Command
from puu_pin.cli.scan import add_scan_arguments, scan_from_args
from puu_pin.design import Design

# run() imports puu_pin.report inside: the study loads every layer (matplotlib, dask, meshcat,
# trimesh), which `puu-pin --help` must not wait for.


def add_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``puu-pin study``: the output directory, the sections and their size."""
    parser.add_argument("--out", type=Path, default=Path("out"), metavar="DIR", help="output directory")
    parser.add_argument("--quick", action="store_true", help="smaller grids and trajectories")
    parser.add_argument(
        "--only", action="append", metavar="SECTION", help="run only this section (repeatable)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_scan_arguments(parser)


def run(args: argparse.Namespace, design: Design) -> int:
    """Run ``puu-pin study`` on ``design``; returns the exit status."""
    # The compile-ahead process (stdlib imports only) first: it then starts before the study's
    # imports (every layer, about a second) instead of after them, and has a kernel ready sooner.
    from puu_pin.report.compile_ahead import Ahead

    ahead = Ahead(design.mobility, wanted=not args.only)
    try:
        from puu_pin.report.study import run_study

        scan = scan_from_args(args)  # read and registered before any section runs
        report, sections = run_study(
            design,
            args.out,
            quick=args.quick,
            progress=not args.no_progress,
            only=args.only,
            scan=scan,
            ahead=ahead,
        )
    finally:
        ahead.close()
    failed = [s for s in sections if s.error]
    for section in sections:
        state = f"FAILED: {section.error}" if section.error else "ok"
        print(f"{section.title:<24} {state}")
    print(f"report    {report}")
    if failed:
        print(f"puu-pin study: {len(failed)} section(s) failed; the report shows the rest", file=sys.stderr)
        return 1
    return 0


COMMAND = Command(
    "study",
    help="run the full study of a design and write out/report.html",
    description="Write the description files, kinematics, paper checks, workspace, dynamics and a "
    "3D scene of a design into DIR, with a self-contained report.html. A section that fails is "
    "reported and the others still run; the exit status is then 1.",
    options=add_options,
    run=run,
    as_built_reason="its sections (the paper's checks, the sweeps, the drilling plan) are of the CAD design",
)
