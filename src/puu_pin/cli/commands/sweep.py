"""``puu-pin sweep``: score a grid or a sample of designs on the criteria, on Dask; table and plots."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from puu_pin.cli.command import Command
from puu_pin.cli.interrupts import exit_status
from puu_pin.cli.sweep_args import (
    BOUNDS_FORM,
    add_execution_arguments,
    add_option_arguments,
    execution_from_args,
    options_from_args,
    parse_axis,
    parse_bounds,
    shown,
    split_spec,
    where,
)
from puu_pin.design import Design
from puu_pin.stop_signals import clear, unwrapped_interrupts

if TYPE_CHECKING:
    from puu_pin.studies import SweepTable

# The functions import puu_pin.studies and puu_pin.report inside: they load dask, trimesh and matplotlib,
# which `puu-pin --help` must not wait for.


def description() -> str:
    """The paragraph of ``puu-pin sweep --help``, with the criteria names."""
    from puu_pin.studies import CRITERIA

    return (
        "Evaluate every design of a grid (--grid, repeatable: the cartesian product) or of a "
        "Latin-hypercube / uniform sample (--lhs N or --random N with --bounds) on the criteria, on a local "
        "Dask cluster (default), an existing scheduler, or serially (--workers 0). Finished chunks are kept "
        "in --out; rerunning the same command resumes. Writes results.csv, results.npz and sweep.png. "
        f"Criteria: {', '.join(CRITERIA)} (overdrill_mm and peak_bone_temperature_c, a closed-loop drilling "
        "run each, only when named in --criteria)."
    )


def add_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``puu-pin sweep``: the designs, the criteria, the folder and where to run."""
    parser.add_argument(
        "--grid", action="append", default=[], metavar="NAME=SPEC",
        help="an axis: LO:HI:N (N values), LO:HI:STEP (a step with a unit or a decimal point, which must "
        "divide the range) or V1,V2,...; SI or with mm / deg, e.g. leg_length=50mm:100mm:11, "
        "home_leg_angle=50deg:80deg:5deg, mobility=2R1T,3T",
    )
    sample = parser.add_mutually_exclusive_group()
    sample.add_argument("--lhs", type=int, metavar="N", help="a Latin-hypercube sample of N designs")
    sample.add_argument("--random", type=int, metavar="N", help="N designs uniformly at random")
    parser.add_argument(
        "--bounds", action="append", default=[], metavar="NAME=LO:HI",
        help="a sampled parameter and its range (repeatable), e.g. stroke=30mm:60mm",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of --lhs / --random")
    parser.add_argument("--criteria", default=None, metavar="A,B,...", help="criteria (default all)")
    parser.add_argument("--chunk-size", type=int, default=None, metavar="K", help="designs per task (4)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="sweep folder (resumable)")
    parser.add_argument("--no-plots", action="store_true", help="write no plot")
    add_option_arguments(parser)
    add_execution_arguments(parser)


def designs_from_args(args: argparse.Namespace) -> list[dict[str, Any]]:
    """The design list of ``--grid`` or of ``--lhs`` / ``--random`` with ``--bounds``."""
    from puu_pin.studies import grid, latin_hypercube, random_designs

    sampled = args.lhs is not None or args.random is not None
    if args.grid and (sampled or args.bounds):
        raise ValueError("give either --grid axes or a sample (--lhs / --random with --bounds), not both")
    if args.grid:
        axes: dict[str, list[Any]] = {}
        for item in args.grid:
            name, values = parse_axis(item)
            if name in axes:
                raise ValueError(f"--grid {name} given twice")
            axes[name] = values
        return grid(axes)
    if not sampled:
        raise ValueError("nothing to sweep: give --grid NAME=LO:HI:N, or --lhs N / --random N with --bounds")
    if not args.bounds:
        raise ValueError("--lhs / --random need --bounds NAME=LO:HI (repeatable)")
    bounds: dict[str, Any] = {}
    for item in args.bounds:
        name, text = split_spec("--bounds", item, BOUNDS_FORM)
        if name == "mobility":
            bounds[name] = [v.strip() for v in text.split(",")]
            continue
        name, pair = parse_bounds("--bounds", item)
        bounds[name] = pair
    make = latin_hypercube if args.lhs is not None else random_designs
    return make(bounds, args.lhs if args.lhs is not None else args.random, args.seed)


def print_summary(table: SweepTable, place: str) -> None:
    """The short summary of a finished sweep: counts, chunks, and each criterion's range and best."""
    from puu_pin.studies import CRITERIA

    ok = table.ok
    print(
        f"{len(table)} designs x {len(table.criteria)} criteria: {int(ok.sum())} ok, "
        f"{int((~ok).sum())} failed; "
        f"{len(table.computed_chunks)} chunks computed, {len(table.reused_chunks)} reused; "
        f"{table.seconds:.1f} s on {place}"
    )
    print(f"{'criterion':<20} {'unit':<26} {'min':>12} {'max':>12}  best design")
    for name in table.criteria:
        values = table.column(name)
        finite = values[[math.isfinite(v) for v in values]]
        if finite.size == 0:
            print(f"{name:<20} {CRITERIA[name].unit:<26} {'-':>12} {'-':>12}  (no value)")
            continue
        best = table.best(name)
        design = ", ".join(f"{p}={shown(p, best[p])}" for p in table.parameters)
        print(f"{name:<20} {CRITERIA[name].unit:<26} {finite.min():>12.5g} {finite.max():>12.5g}  "
              f"{CRITERIA[name].sense} at #{best['index']}: {design}")
    failed = [r for r in table.rows if r["status"] != "ok"]
    for row in failed[:3]:
        print(f"failed #{row['index']}: {row['error'][:200]}")
    if len(failed) > 3:
        print(f"... and {len(failed) - 3} more failed rows (see the error column)")


def run(args: argparse.Namespace, base: Design) -> int:
    """Run ``puu-pin sweep`` over ``base``; returns the exit status."""
    from puu_pin.report.plots.sweep import plot_table
    from puu_pin.studies import DEFAULT_CHUNK_SIZE, DEFAULT_CRITERIA, check_criteria, run_sweep

    designs = designs_from_args(args)
    criteria = check_criteria(args.criteria) if args.criteria else DEFAULT_CRITERIA
    options = options_from_args(args)
    try:
        with unwrapped_interrupts():  # a signal met inside a compiled kernel is an interrupt
            table = run_sweep(
                designs, criteria, options, base=base, out=args.out,
                chunk_size=DEFAULT_CHUNK_SIZE if args.chunk_size is None else args.chunk_size,
                **execution_from_args(args),
            )
    except KeyboardInterrupt as interrupt:  # Ctrl-C or SIGTERM: 130 or 143
        clear()  # handled here: main must not raise it again
        print(f"puu-pin sweep: interrupted; the finished chunks are in {args.out}/chunks, rerun the same "
              "command to compute only the rest", file=sys.stderr)
        return exit_status(interrupt)
    files = ["results.csv", "results.npz"]
    if not args.no_plots:
        plot_table(table, args.out / "sweep.png")
        files.append("sweep.png")
    print_summary(table, where(args))
    print(f"results in {args.out}/ ({', '.join(files)})")
    return 0


COMMAND = Command(
    "sweep",
    help="score a grid or sample of designs on workspace, tilt, GCI, drilling and force criteria (Dask)",
    description=description,
    options=add_options,
    run=run,
    as_built_reason="it sweeps the CAD parameters, which a [deviations] table would not follow",
)
