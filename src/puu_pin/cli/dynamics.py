"""``puu-pin dynamics``: actuator force and power envelope over the drilling feed.

Layer: CLI. :func:`register` adds the subcommand to a ``puu-pin`` subparsers object, as every
module of :mod:`puu_pin.cli` does.

It builds the default drilling feed (:func:`puu_pin.dynamics.trajectory.drilling_feed`, options in mm
and mm/s), the drilling wrench (:mod:`puu_pin.dynamics.loads`, thrust in N, torque in N m;
the defaults are labelled assumptions there), runs the inverse dynamics over every sample and
prints per leg max |f| [N], RMS f [N], peak power [W], the net work [J], and the error of the
paper's eqs 11-13 (:mod:`puu_pin.paper.dynamics`). With ``--out DIR`` it writes
``dynamics.csv`` (one row per sample, SI units in the column names) and ``dynamics.png``
(forces and powers against time). ``--json`` prints the figures as one JSON object (SI).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

CSV_NAME = "dynamics.csv"
PNG_NAME = "dynamics.png"


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``dynamics`` subcommand to ``puu-pin``."""
    from puu_pin.cli.args import add_design_arguments

    parser = subparsers.add_parser(
        "dynamics",
        help="actuator force and power envelope over the drilling feed (CSV + PNG with --out)",
        description="Inverse dynamics (RNEA + closure multipliers) over the drilling feed: approach, "
        "constant feed along the drill axis, retract, with the drilling thrust and torque on the tool. "
        "Prints max |f|, RMS f and peak power per actuator and the error of the paper's eqs 11-13.",
    )
    parser.add_argument("--approach-mm", type=float, default=10.0, help="approach distance [mm] (10)")
    parser.add_argument("--depth-mm", type=float, default=3.0, help="hole depth [mm] (3)")
    parser.add_argument("--feed-mm-s", type=float, default=3.0, help="feed speed [mm/s] (3)")
    parser.add_argument("--approach-s", type=float, default=0.5, help="approach time [s] (0.5)")
    parser.add_argument("--retract-s", type=float, default=0.5, help="retract time [s] (0.5)")
    parser.add_argument("--rate-hz", type=float, default=1000.0, help="samples per second [Hz] (1000)")
    parser.add_argument("--thrust-n", type=float, default=None, help="full thrust force [N] (assumed 30)")
    parser.add_argument(
        "--torque-nm", type=float, default=None, help="full drilling torque [N m] (assumed 0.03)"
    )
    parser.add_argument(
        "--no-load", action="store_true", help="no drilling wrench (inertia and gravity only)"
    )
    parser.add_argument("--out", type=Path, metavar="DIR", help=f"write {CSV_NAME} and {PNG_NAME} here")
    parser.add_argument("--json", action="store_true", help="print one JSON object (SI units in key names)")
    add_design_arguments(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``puu-pin dynamics``; returns the exit status."""
    from puu_pin.cli.args import design_from_args
    from puu_pin.dynamics.feed import compute, format_text, write_csv, write_plot
    from puu_pin.dynamics.trajectory import DrillingPlan

    plan = DrillingPlan(
        approach=args.approach_mm * 1e-3,
        depth=args.depth_mm * 1e-3,
        feed_rate=args.feed_mm_s * 1e-3,
        approach_time=args.approach_s,
        retract_time=args.retract_s,
    )
    figures = compute(
        design_from_args(args),
        plan,
        rate_hz=args.rate_hz,
        thrust_n=args.thrust_n,
        torque_nm=args.torque_nm,
        apply_load=not args.no_load,
    )
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        write_csv(args.out / CSV_NAME, figures)
        write_plot(args.out / PNG_NAME, figures)
    if args.json:
        out = {
            "envelope": figures["envelope"].as_dict(),
            "paper_eqs_11_13": figures["paper"],
            "load": figures["load"],
        }
        print(json.dumps(out, indent=2, default=lambda x: np.asarray(x).tolist()))
    else:
        print(format_text(figures))
        if args.out is not None:
            print(f"wrote {args.out / CSV_NAME} and {args.out / PNG_NAME}")
    return 0
