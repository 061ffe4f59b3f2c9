"""``puu-pin drill``: one hole drilled in closed loop: forces, breakthrough, overdrill and heat.

Runs :func:`puu_pin.drilling.simulate` from ``--entry-mm`` to ``--target-mm`` (robot base frame;
the target straight below the entry, default the 3 mm plate of
:func:`puu_pin.drilling.default_hole`) through a plate of ``--bone`` (a material name, or a CT
number in HU), and prints one summary line. With ``--out DIR`` it writes ``drill.csv`` (one row per
sample, SI units in the column names), ``drill.json`` (the summary, SI) and the figures
``drill_forces.png`` (thrust and torque over depth, the detection marked), ``drill_tip.png`` (tip
path and deflection), ``drill_temperature.png`` (peak temperature map) and ``drill_dose.png``
(CEM43 with the necrosis threshold).

With ``--ct PATH --fiducials FILE.csv`` the bone along the hole is the scan's: ``--entry-mm`` and
``--target-mm`` are then image coordinates (LPS, mm, what a DICOM viewer shows), the CT numbers are
sampled along that line in the image, and the robot drills that sequence of layers along its feed
axis from the default hole's entry, the base placed on the hole as ``puu-pin plan`` places it (the
platform feeds only along its base z). The registration is checked (its FRE is reported) but the
run's tip path is in the robot frame of that placed base.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from puu_pin.cli.command import Command
from puu_pin.cli.scan import add_scan_arguments, scan_from_args
from puu_pin.cli.values import parse_triplet
from puu_pin.design import Design
from puu_pin.process import DEFAULT_BONE, DEFAULT_SPEED_RPM

# run() imports puu_pin.drilling (scipy, pinocchio's dynamics) and matplotlib inside: `puu-pin --help`
# must not wait for them.


def add_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``puu-pin drill``: the hole (mm, robot frame), the process, the detector, the output."""
    parser.add_argument("--entry-mm", metavar="X,Y,Z", help="entry point, robot frame [mm] (default hole)")
    parser.add_argument("--target-mm", metavar="X,Y,Z", help="far surface, straight below the entry [mm]")
    parser.add_argument("--feed-mm-s", type=float, default=2.0, help="feed speed [mm/s] (2)")
    parser.add_argument(
        "--rpm", type=float, default=DEFAULT_SPEED_RPM, help=f"spindle speed [rpm] ({DEFAULT_SPEED_RPM:g})"
    )
    parser.add_argument(
        "--diameter-mm", type=float, default=None, help="drill diameter [mm] (the design's bit)"
    )
    parser.add_argument(
        "--bone",
        default=None,
        help="human_cortical, bovine_cortical, synthetic_femur, cancellous, or a CT number [HU] "
        f"({DEFAULT_BONE})",
    )
    parser.add_argument("--detector", choices=("threshold", "cusum"), default="threshold", help="(threshold)")
    parser.add_argument("--latency-ms", type=float, default=20.0, help="alarm to deceleration [ms] (20)")
    parser.add_argument(
        "--deceleration-m-s2", type=float, default=0.5, help="stopping deceleration [m/s^2] (0.5)"
    )
    parser.add_argument("--noise-n", type=float, default=0.5, help="thrust sensor noise sd [N] (0.5)")
    parser.add_argument(
        "--heat-fraction", type=float, default=1.0, help="share of the power into the bone (1)"
    )
    parser.add_argument("--cool-s", type=float, default=20.0, help="time simulated after the run [s] (20)")
    parser.add_argument("--no-heat", action="store_true", help="skip the heat solve")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (0)")
    parser.add_argument(
        "--out", type=Path, metavar="DIR", help="write drill.csv, drill.json and the figures here"
    )
    parser.add_argument("--json", action="store_true", help="print the summary as JSON (SI)")
    add_scan_arguments(parser)


def _bone(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def run(args: argparse.Namespace, design: Design) -> int:
    """Run ``puu-pin drill`` on ``design``; returns the exit status."""
    from puu_pin.drilling import HeatOptions, default_hole, line_from_ct, simulate, write_run
    from puu_pin.robot import Robot

    if (args.entry_mm is None) != (args.target_mm is None):
        raise ValueError("--entry-mm and --target-mm go together (or neither, for the default hole)")
    scan = scan_from_args(args)
    bone = DEFAULT_BONE if args.bone is None else _bone(args.bone)
    if scan is not None:
        if args.entry_mm is None:
            raise ValueError("--ct needs --entry-mm and --target-mm: the hole in image coordinates (LPS, mm)")
        image_entry = parse_triplet(args.entry_mm, "--entry-mm")
        image_target = parse_triplet(args.target_mm, "--target-mm")
        # The layers the tip meets, sampled in the image along the planned line; the robot drills
        # them along its own feed axis (the base placed on the hole).
        bone = line_from_ct(scan.ct, image_entry, image_target)
        entry, _ = default_hole(design)
        target = entry - [0.0, 0.0, bone.length]
    elif args.entry_mm is None:
        entry, target = default_hole(design)
    else:
        entry = parse_triplet(args.entry_mm, "--entry-mm")
        target = parse_triplet(args.target_mm, "--target-mm")
    heat = False if args.no_heat else HeatOptions(heat_fraction=args.heat_fraction, cool_time=args.cool_s)
    drilled = simulate(
        Robot(design),
        entry,
        target,
        feed=args.feed_mm_s * 1e-3,
        speed_rpm=args.rpm,
        diameter=None if args.diameter_mm is None else args.diameter_mm * 1e-3,
        bone=bone,
        detector=args.detector,
        latency=args.latency_ms * 1e-3,
        deceleration=args.deceleration_m_s2,
        noise_sd=args.noise_n,
        heat=heat,
        seed=args.seed,
    )
    if args.out is not None:
        from puu_pin.report.plots.drilling_process import plot_run

        write_run(drilled, args.out)
        plot_run(drilled, args.out)
    if args.json:
        print(json.dumps(drilled.summary(), indent=2, default=float))
    else:
        print(drilled.summary_line())
        if args.out is not None:
            print(f"wrote drill.csv, drill.json and the figures into {args.out}")
    return 0


COMMAND = Command(
    "drill",
    help="drill one hole in closed loop: process forces, breakthrough detection, overdrill, heat",
    description="Simulate the feed from --entry-mm to --target-mm (robot frame, straight down) through "
    "a plate of --bone on the robot: the fitted thrust and torque, the tip compliance, a breakthrough "
    "detector stopping the feed, the overdrill past the far surface and the heat in the bone (CEM43).",
    options=add_options,
    run=run,
    as_built_reason="the feed is a pure vertical translation of the nominal robot",
)
