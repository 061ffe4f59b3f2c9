"""``puu-pin dynamics``: actuator force and power envelope over the drilling feed.

It builds the drilling feed (:class:`puu_pin.dynamics.Feed`, options in mm, mm/s and s), the
drilling wrench (:class:`puu_pin.dynamics.DrillingLoad`: by default the process model's thrust and
torque in human cortical bone at the feed, 1000 rpm and the design's bit; ``--bone``/``--rpm``
change them, ``--constant-load`` or ``--thrust-n``/``--torque-nm`` give a constant,
:mod:`puu_pin.cli.drilling_load`), runs the inverse dynamics over every sample
(:func:`puu_pin.dynamics.feed_dynamics`) and prints per leg max |f| [N], RMS f [N], peak power
[W], the net work [J], and the error of the paper's eqs 11-13 (:func:`puu_pin.paper.compare`).
With ``--out DIR`` it writes ``dynamics.csv`` (one row per sample, SI units in the column names)
and ``dynamics.png`` (forces and powers against time). ``--json`` prints the figures as one JSON
object (SI).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from puu_pin.cli.command import Command
from puu_pin.cli.drilling_load import add_load_options, load_from_args
from puu_pin.design import Design
from puu_pin.output_files import make_folder

# run() imports its layers inside: paper loads scipy and report.plots matplotlib, which
# `puu-pin --help` must not wait for.

CSV_NAME = "dynamics.csv"
PNG_NAME = "dynamics.png"


def add_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``puu-pin dynamics``: the feed (mm, mm/s, s), the load and the output."""
    parser.add_argument("--approach-mm", type=float, default=10.0, help="approach distance [mm] (10)")
    parser.add_argument("--depth-mm", type=float, default=3.0, help="hole depth [mm] (3)")
    parser.add_argument("--feed-mm-s", type=float, default=3.0, help="feed speed [mm/s] (3)")
    parser.add_argument("--approach-s", type=float, default=0.5, help="approach time [s] (0.5)")
    parser.add_argument("--retract-s", type=float, default=0.5, help="retract time [s] (0.5)")
    parser.add_argument("--rate-hz", type=float, default=1000.0, help="samples per second [Hz] (1000)")
    add_load_options(parser)
    parser.add_argument(
        "--no-load", action="store_true", help="no drilling wrench (inertia and gravity only)"
    )
    parser.add_argument("--out", type=Path, metavar="DIR", help=f"write {CSV_NAME} and {PNG_NAME} here")
    parser.add_argument("--json", action="store_true", help="print one JSON object (SI units in key names)")


def run(args: argparse.Namespace, design: Design) -> int:
    """Run ``puu-pin dynamics`` on ``design``; returns the exit status."""
    from puu_pin.description import build_mechanism
    from puu_pin.dynamics import Feed, feed_dynamics, write_feed_csv
    from puu_pin.paper import compare
    from puu_pin.report.plots.dynamics import plot_feed

    plan = Feed(
        approach=args.approach_mm * 1e-3,
        depth=args.depth_mm * 1e-3,
        feed_rate=args.feed_mm_s * 1e-3,
        approach_time=args.approach_s,
        retract_time=args.retract_s,
    )
    load = load_from_args(args, design, plan.feed_rate)
    mechanism = build_mechanism(design)  # as built: its kinematic model is the closure
    feed = feed_dynamics(mechanism, plan, rate_hz=args.rate_hz, load=load, apply_load=not args.no_load)
    # the paper's equations 11-13 are of the CAD robot: no comparison for an as-built one
    paper = None if design.as_built else compare(mechanism, feed.trajectory).summary()
    if args.out is not None:
        make_folder(args.out)
        write_feed_csv(args.out / CSV_NAME, feed)
        plot_feed(feed, args.out / PNG_NAME)
    if args.json:
        out = {"envelope": feed.envelope.as_dict(), "paper_eqs_11_13": paper, "load": feed.load_dict()}
        print(json.dumps(out, indent=2, default=lambda x: np.asarray(x).tolist()))
    else:
        print(format_text(feed, paper))
        if args.out is not None:
            print(f"wrote {args.out / CSV_NAME} and {args.out / PNG_NAME}")
    return 0


def format_text(feed, paper: dict | None) -> str:
    """The human-readable table of a :class:`~puu_pin.dynamics.FeedDynamics` (units in every header)."""
    env, traj, load = feed.envelope, feed.trajectory, feed.load_dict()
    lines = [
        f"drilling feed: {len(traj)} samples over {traj.duration:.3f} s, depth "
        f"{traj.meta['depth_m'] * 1e3:.3g} mm at {traj.meta['feed_rate_m_s'] * 1e3:.3g} mm/s",
        f"tool load: thrust {load['thrust_N']:.4g} N, torque {load['torque_Nm']:.4g} N m "
        f"({'applied' if load['applied'] else 'not applied'}); from the {feed.load.source}",
        "",
        f"{'actuator':<10}{'max |f| [N]':>14}{'RMS f [N]':>14}{'peak |P| [W]':>16}",
    ]
    for i in range(3):
        lines.append(
            f"{i + 1:<10}{env.max_abs_force[i]:>14.4f}{env.rms_force[i]:>14.4f}{env.peak_power[i]:>16.6f}"
        )
    lines += [
        "",
        f"peak total power [W]: {env.peak_total_power:.6f}",
        f"net actuator work [J]: {env.energy:.6f}",
        "paper eqs 11-13: not compared (an as-built design; the paper's equations are of the CAD one)"
        if paper is None
        else f"paper eqs 11-13 as printed vs exact: max |error| {paper['max_abs_error_N']:.4f} N, "
        f"relative {paper['relative_error']:.3g}",
    ]
    return "\n".join(lines)


COMMAND = Command(
    "dynamics",
    help="actuator force and power envelope over the drilling feed (CSV + PNG with --out)",
    description="Inverse dynamics (RNEA + closure multipliers) over the drilling feed: approach, "
    "constant feed along the drill axis, retract, with the drilling thrust and torque on the tool. "
    "Prints max |f|, RMS f and peak power per actuator and the error of the paper's eqs 11-13.",
    options=add_options,
    run=run,
    as_built=True,
)
