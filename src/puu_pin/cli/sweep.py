"""``puu-pin sweep``: score a grid or a sample of designs on the criteria, on Dask; table and plots.

Also the argument helpers ``puu-pin optimize`` shares: ranges with units, the criteria settings
and where to run.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path
from typing import Any

from puu_pin.cli.args import add_design_arguments, design_from_args, parse_value
from puu_pin.cli.scene_args import parse_pose

_COUNT = re.compile(r"[+-]?\d+")


def _split(option: str, item: str) -> tuple[str, str]:
    name, sep, text = item.partition("=")
    name, text = name.strip(), text.strip()
    if not sep or not name or not text:
        raise ValueError(f"{option} {item!r}: expected NAME=SPEC, e.g. leg_length=50mm:100mm:11")
    return name, text


def parse_axis(item: str) -> tuple[str, list[Any]]:
    """``--grid NAME=LO:HI:N``, ``NAME=LO:HI:STEP`` or ``NAME=V1,V2,...`` to (name, SI values).

    A bare integer third field is a count; anything else (a unit suffix, a decimal point) is a
    step, which must divide the range. Endpoints and values take the suffixes mm and deg.

    Raises:
        DesignError: For an unknown parameter or a value outside the parameter's range.
        SweepError: For an empty range, a count below 1 or a step that does not divide the range.
        ValueError: For malformed text.
    """
    from puu_pin.design import canonical_name, check_value
    from puu_pin.studies import axis_values

    name, text = _split("--grid", item)
    canonical = canonical_name(name)
    if ":" not in text:
        values = [v.strip() for v in text.split(",")]
        if canonical != "mobility":
            values = [parse_value(name, v) for v in values]
        return name, [check_value(name, v) for v in values]
    parts = [p.strip() for p in text.split(":")]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"--grid {item!r}: expected LO:HI:N (a count) or LO:HI:STEP, or V1,V2,...")
    low, high = parse_value(name, parts[0]), parse_value(name, parts[1])
    if _COUNT.fullmatch(parts[2]):
        return name, axis_values(name, low, high, count=int(parts[2]))
    return name, axis_values(name, low, high, step=parse_value(name, parts[2]))


def parse_bounds(option: str, item: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LO:HI`` (SI, or with suffixes mm / deg) to (name, (lo, hi)); checked by the caller."""
    from puu_pin.design import canonical_name

    name, text = _split(option, item)
    canonical_name(name)
    parts = [p.strip() for p in text.split(":")]
    if len(parts) != 2 or not all(parts):
        raise ValueError(f"{option} {item!r}: expected NAME=LO:HI, e.g. leg_length=50mm:100mm")
    return name, (parse_value(name, parts[0]), parse_value(name, parts[1]))


def add_option_arguments(parser: argparse.ArgumentParser) -> None:
    """The criteria settings (:class:`puu_pin.studies.sweep.Options`) as flags."""
    group = parser.add_argument_group("criteria settings")
    group.add_argument("--workspace-grid", metavar="N0,N1,N2", help="workspace grid (default 25,25,13)")
    group.add_argument("--no-collisions", action="store_true", help="workspace without collision checks")
    group.add_argument(
        "--bone-pose", metavar="X,Y,Z,ROLL,PITCH,YAW",
        help="pose of the procedural bone (SI, or values with mm / deg); default: its documented pose",
    )
    group.add_argument(
        "--no-u-joints", action="store_true", help="tilt criteria with the stroke only (no U-joint limits)"
    )
    group.add_argument("--force-rate-hz", type=float, default=None, help="samples/s of the force feed (100)")


def options_from_args(args: argparse.Namespace, **extra: Any):
    """The :class:`puu_pin.studies.sweep.Options` of the flags of :func:`add_option_arguments`."""
    from puu_pin.studies import Options

    settings: dict[str, Any] = dict(extra)
    if args.workspace_grid:
        parts = [p.strip() for p in args.workspace_grid.split(",")]
        if len(parts) != 3 or not all(_COUNT.fullmatch(p) for p in parts):
            raise ValueError(f"--workspace-grid {args.workspace_grid!r}: expected three integers N0,N1,N2")
        settings["workspace_grid"] = tuple(int(p) for p in parts)
    if args.no_collisions:
        settings["collisions"] = False
    if args.bone_pose:
        settings["bone_pose"] = tuple(parse_pose(args.bone_pose))
    if args.no_u_joints:
        settings["u_joints"] = False
    if args.force_rate_hz is not None:
        settings["force_rate_hz"] = args.force_rate_hz
    return Options(**settings)


def add_execution_arguments(parser: argparse.ArgumentParser) -> None:
    """Where to run: ``--workers``, ``--scheduler``, ``--timeout``, and ``--no-progress``."""
    group = parser.add_argument_group("execution")
    group.add_argument(
        "--workers", type=int, default=None,
        help="local Dask cluster of N worker processes (default: one per core); 0 runs in this process",
    )
    group.add_argument(
        "--scheduler", metavar="ADDR",
        help="an existing Dask scheduler, e.g. tcp://127.0.0.1:8786 (`dask scheduler` + `dask worker`)",
    )
    group.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for --scheduler")
    group.add_argument("--no-progress", action="store_true", help="no progress bar")


def where(args: argparse.Namespace) -> str:
    """Human-readable description of where the run goes."""
    from puu_pin.studies import machine_workers

    if args.workers == 0:
        return "this process (serial)"
    if args.scheduler:
        return f"the scheduler at {args.scheduler}"
    return f"a local cluster of {args.workers or machine_workers()} workers"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` subcommand to ``puu-pin``."""
    from puu_pin.studies import CRITERIA

    parser = subparsers.add_parser(
        "sweep",
        help="score a grid or sample of designs on workspace, tilt, GCI, drilling and force criteria (Dask)",
        description="Evaluate every design of a grid (--grid, repeatable: the cartesian product) or of a "
        "Latin-hypercube / uniform sample (--lhs N or --random N with --bounds) on the criteria, on a local "
        "Dask cluster (default), an existing scheduler, or serially (--workers 0). Finished chunks are kept "
        "in --out; rerunning the same command resumes. Writes results.csv, results.npz and sweep.png. "
        f"Criteria: {', '.join(CRITERIA)}.",
    )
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
    add_design_arguments(parser)
    parser.set_defaults(run=run)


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
        name, text = _split("--bounds", item)
        if name == "mobility":
            bounds[name] = [v.strip() for v in text.split(",")]
            continue
        name, pair = parse_bounds("--bounds", item)
        bounds[name] = pair
    make = latin_hypercube if args.lhs is not None else random_designs
    return make(bounds, args.lhs if args.lhs is not None else args.random, args.seed)


def run(args: argparse.Namespace) -> int:
    """Run ``puu-pin sweep``; returns the exit status."""
    from puu_pin.report.plots.sweep import plot_table
    from puu_pin.studies import CRITERIA, DEFAULT_CHUNK_SIZE, check_criteria, run_sweep

    base = design_from_args(args)
    designs = designs_from_args(args)
    criteria = check_criteria(args.criteria) if args.criteria else tuple(CRITERIA)
    options = options_from_args(args)
    try:
        table = run_sweep(
            designs, criteria, options, base=base, out=args.out,
            chunk_size=DEFAULT_CHUNK_SIZE if args.chunk_size is None else args.chunk_size,
            scheduler=args.scheduler, workers=args.workers, timeout=args.timeout,
            progress=not args.no_progress,
        )
    except KeyboardInterrupt:
        print(f"puu-pin sweep: interrupted; the finished chunks are in {args.out}/chunks, rerun the same "
              "command to compute only the rest", file=sys.stderr)
        return 130
    files = ["results.csv", "results.npz"]
    if not args.no_plots:
        plot_table(table, args.out / "sweep.png")
        files.append("sweep.png")
    print_summary(table, where(args))
    print(f"results in {args.out}/ ({', '.join(files)})")
    return 0


def print_summary(table, place: str) -> None:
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


def shown(name: str, value: Any) -> str:
    """A parameter value as people read it: mm for lengths, deg for angles."""
    from puu_pin.design import PARAMETERS

    unit = PARAMETERS[name].unit if name in PARAMETERS else ""
    if isinstance(value, float) and unit == "m":
        return f"{value * 1e3:.4g}mm"
    if isinstance(value, float) and unit == "rad":
        return f"{math.degrees(value):.4g}deg"
    return f"{value:.4g}" if isinstance(value, float) else str(value)


__all__ = ["parse_axis", "parse_bounds", "register", "run", "shown"]
