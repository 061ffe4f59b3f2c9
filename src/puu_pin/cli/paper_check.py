"""``puu-pin paper-check``: the paper's kinematic equations, printed and read, vs the exact model.

Layer: CLI. :func:`register` adds the subcommand to a ``puu-pin`` subparsers object, as every
module of :mod:`puu_pin.cli` does.

Output: the table of :func:`puu_pin.paper.check.format_checks` on stdout (units in its header
lines and ``unit`` column), and with ``--out`` / ``--csv`` the per-pose CSV of
:func:`puu_pin.paper.check.write_checks_csv` (units in the column names: ``err_d1_mm``,
``err_alpha_deg``, ``relerr_J``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from puu_pin.cli.args import add_design_arguments, design_from_args

CSV_NAME = "paper_check.csv"
"""File name of the CSV inside ``--out DIR``."""

DYNAMICS_CSV_NAME = "paper_dynamics.csv"
"""File name of the per-sample CSV of eqs 11-13 inside ``--out DIR``."""

TABLE_NAME = "paper_check.txt"
"""File name of the table inside ``--out DIR`` (the same text as stdout)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``paper-check`` subcommand to ``puu-pin``."""
    parser = subparsers.add_parser(
        "paper-check",
        # The registry of puu_pin.cli.main names subcommands by module name; accept that spelling too.
        aliases=["paper_check"],
        help="error of the paper's eqs 1-10, as printed and as read, against the exact model",
        description="Evaluate Fernandes & Selvakumar (2018) eqs 1-10 as printed and as read (see "
        "docs/paper.md) on a grid of poses and print the error against the exact closed-loop model "
        "(mm, deg, relative). Nothing is fitted.",
    )
    parser.add_argument("--out", type=Path, metavar="DIR", help=f"write {CSV_NAME} and {TABLE_NAME} here")
    parser.add_argument("--csv", type=Path, metavar="FILE", help="write the per-pose CSV to FILE")
    parser.add_argument(
        "--angle-max-deg",
        type=float,
        default=30.0,
        metavar="DEG",
        help="largest |alpha|, |beta| of the grid [deg] (30)",
    )
    parser.add_argument(
        "--angle-step-deg",
        type=float,
        default=10.0,
        metavar="DEG",
        help="grid step of alpha, beta [deg] (10)",
    )
    parser.add_argument(
        "--z-offsets-mm",
        type=float,
        nargs="+",
        default=[-10.0, 0.0, 10.0],
        metavar="MM",
        help="grid heights relative to the home height z0 [mm] (-10 0 10)",
    )
    parser.add_argument(
        "--no-limits",
        action="store_true",
        help="keep every pose whose legs close (default: only poses within stroke and U-joint limits)",
    )
    parser.add_argument(
        "--no-dynamics",
        action="store_true",
        help="skip eqs 11-13 (the dynamics, checked along two trajectories)",
    )
    add_design_arguments(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``puu-pin paper-check``; returns the exit status."""
    from puu_pin.paper import format_checks, make_grid, run_checks, write_checks_csv

    design = design_from_args(args)
    if design.mobility != "2R1T":
        raise ValueError("paper-check needs the paper's 2R1T layout (mobility=2R1T)")
    grid = make_grid(design, args.angle_max_deg, args.angle_step_deg, args.z_offsets_mm)
    check_limits = not args.no_limits
    results = run_checks(design, grid, check_limits=check_limits)
    table = format_checks(results, design, grid, check_limits=check_limits)
    comparisons = {}
    if not args.no_dynamics:
        from puu_pin.paper import check_trajectories, compare, format_comparisons
        from puu_pin.robot import load

        mechanism = load(design).mechanism
        comparisons = {name: compare(mechanism, traj) for name, traj in check_trajectories(design).items()}
        table += format_comparisons(comparisons)
    print(table, end="")
    written = []
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / TABLE_NAME).write_text(table)
        written += [args.out / TABLE_NAME, write_checks_csv(results, args.out / CSV_NAME)]
        if comparisons:
            from puu_pin.paper import write_comparisons_csv

            written.append(write_comparisons_csv(comparisons, args.out / DYNAMICS_CSV_NAME))
    if args.csv is not None:
        written.append(write_checks_csv(results, args.csv))
    for path in written:
        print(f"wrote {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run ``paper-check`` alone: ``python -m puu_pin.cli.paper_check [options]``."""
    import sys

    parser = argparse.ArgumentParser(prog="python -m puu_pin.cli.paper_check")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["paper-check", *(sys.argv[1:] if argv is None else argv)])
    return run(args)


if __name__ == "__main__":
    raise SystemExit(main())
