"""``puu-pin accuracy``: tip deflection under the thrust and the error budget along the default plan.

The thrust is the default load's (the process model in human cortical bone at the default feed,
3 mm/s, 1000 rpm and the design's bit) unless ``--bone``, ``--rpm``, ``--feed-mm-s`` change it or
``--constant-load`` / ``--thrust-n`` give a constant (:mod:`puu_pin.cli.drilling_load`).

Prints the deflection at home under the thrust (rigid and elastic legs) and the first-order budget
along the study's drilling plan; with ``--out DIR`` writes ``accuracy_budget.json`` and the figures
``accuracy_deflection.png`` and ``accuracy_budget.png``.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from puu_pin.cli.command import Command
from puu_pin.cli.drilling_load import add_load_options, load_from_args
from puu_pin.design import MAX_OFFSET, MAX_TILT, Design
from puu_pin.exceptions import DeflectionRangeError
from puu_pin.output_files import make_folder, write_text
from puu_pin.robot import load

# run() imports the analysis and the plots inside: they load trimesh and matplotlib, which
# `puu-pin --help` must not wait for.

JSON_NAME = "accuracy_budget.json"


def add_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``puu-pin accuracy``: the thrust, the stiffness, the tolerances, the output."""
    add_load_options(parser, torque=False)
    parser.add_argument(
        "--feed-mm-s",
        type=float,
        default=None,
        help="feed of the process model's thrust [mm/s] (the default drilling feed's, 3)",
    )
    parser.add_argument(
        "--actuator-stiffness", type=float, default=1e7, help="axial stiffness of each actuator [N/m]"
    )
    parser.add_argument("--actuator-error-um", type=float, default=10.0, help="+- actuator error [um]")
    parser.add_argument("--tolerance-mm", type=float, default=0.1, help="+- offsets, lengths, zeros [mm]")
    parser.add_argument("--tilt-tolerance-mrad", type=float, default=1.0, help="+- rail tilts [mrad]")
    parser.add_argument("--out", type=Path, metavar="DIR", help="write the JSON and the figures here")


def _check(name: str, value: float, positive: bool, most: float = math.inf) -> None:
    if not math.isfinite(value) or value < 0 or (positive and value == 0) or value > most:
        bound = f" up to {most:g}" if math.isfinite(most) else ""
        raise ValueError(
            f"{name} {value!r}: expected a finite {'positive' if positive else 'non-negative'} number{bound}"
        )


def run(args: argparse.Namespace, design: Design) -> int:
    """Run ``puu-pin accuracy`` on ``design``; returns the exit status."""
    from puu_pin.accuracy import ACTUATOR_STIFFNESS, thrust_wrench, tip_error_map
    from puu_pin.analysis import plan_drilling
    from puu_pin.analysis.holes import STUDY_HOLE
    from puu_pin.dynamics import MAX_THRUST, DrillingLoad, Feed

    if args.thrust_n is not None:
        _check("--thrust-n", args.thrust_n, positive=False, most=MAX_THRUST)
    if args.feed_mm_s is not None and (args.constant_load or args.thrust_n is not None):
        raise ValueError(
            "--feed-mm-s sets the process model's thrust: drop it with --constant-load or --thrust-n"
        )
    feed_rate = Feed().feed_rate if args.feed_mm_s is None else args.feed_mm_s * 1e-3
    drilling = load_from_args(args, design, feed_rate) or DrillingLoad.default(design, feed_rate)
    args.thrust_n = drilling.thrust
    _check("--actuator-stiffness", args.actuator_stiffness, positive=True)
    # A tolerance is at most the largest deviation the as-built model accepts (10 mm, 5 deg):
    # beyond it is another design, and 1e308 mm gave a first-order "budget" of 1e308.
    for name, most in (
        ("actuator_error_um", MAX_OFFSET * 1e6),
        ("tolerance_mm", MAX_OFFSET * 1e3),
        ("tilt_tolerance_mrad", MAX_TILT * 1e3),
    ):
        _check("--" + name.replace("_", "-"), getattr(args, name), positive=False, most=most)
    robot = load(design)
    k = args.actuator_stiffness
    home = np.zeros(3)
    wrench = thrust_wrench(robot, home, args.thrust_n)[0]
    try:
        at_home = {
            legs: robot.tip_deflection(home, wrench, actuator_stiffness=k, legs=legs)
            for legs in ("rigid", "elastic")
        }
    except DeflectionRangeError as error:
        # With rigid legs the deflection is the actuators' alone, proportional to 1 / k: the
        # stiffness that keeps it inside the model follows from the one at the default stiffness.
        reference = np.linalg.norm(robot.tip_deflection(home, wrench, legs="rigid")[:3])
        least = ACTUATOR_STIFFNESS * reference / error.limit
        raise ValueError(
            f"--actuator-stiffness {k!r}: {error}; with a thrust of {args.thrust_n:.4g} N a stiffness of at "
            f"least {least:.3g} N/m is needed"
        ) from None
    plan = plan_drilling(robot, *STUDY_HOLE)
    if not plan.feasible:
        raise ValueError(f"the default drilling plan is not feasible for this design: {plan.reason}")
    along = tip_error_map(
        robot,
        plan.d,
        args.thrust_n,
        args.actuator_error_um * 1e-6,
        args.tolerance_mm * 1e-3,
        args.tilt_tolerance_mrad * 1e-3,
        actuator_stiffness=k,
    )
    name, value = along.budget.largest()
    report = {
        "thrust_N": args.thrust_n,
        "load": drilling.as_dict(),
        "actuator_stiffness_N_per_m": k,
        "home_deflection_m": {legs: dx[:3].tolist() for legs, dx in at_home.items()},
        "plan_rms_tip_error_m": float(along.position_rms.max()),
        "plan_worst_case_tip_error_m": float(along.budget.position_worst.max()),
        "plan_max_deflection_m": float(along.deflection.max()),
        "largest_term": {"source": name, "rms_tip_error_m": value},
    }
    for legs, dx in at_home.items():
        moves = np.linalg.norm(dx[:3]) * 1e6
        print(f"home, {args.thrust_n:.4g} N thrust, {legs} legs: tip moves {moves:.3f} um")
    print(
        f"along the default plan: RMS tip error {report['plan_rms_tip_error_m'] * 1e6:.1f} um, "
        f"worst case {report['plan_worst_case_tip_error_m'] * 1e6:.0f} um, "
        f"deflection {report['plan_max_deflection_m'] * 1e6:.2f} um"
    )
    print(f"largest term: {name}, {value * 1e6:.1f} um")
    print(f"thrust {args.thrust_n:.4g} N from the {drilling.source}")
    if args.out is not None:
        _write(args.out, robot, report, at_home, along, plan, k)
    return 0


def _write(out: Path, robot, report: dict, at_home: dict, along, plan, k: float) -> None:
    from puu_pin.accuracy import thrust_wrench, tilt_grid, tip_error_map
    from puu_pin.report.plots.accuracy import budget_figure, deflection_figure
    from puu_pin.report.plots.canvas import save

    make_folder(out)
    write_text(out / JSON_NAME, json.dumps(report, indent=2), root=out)
    written = [out / JSON_NAME]
    if robot.design.mobility == "2R1T":
        tip, _ = robot.drill_tip(np.zeros(3))
        tilts = np.linspace(-0.5, 0.5, 41)
        d = robot.tool_ik(np.full(tilts.shape, tip[2]), alpha=tilts, beta=np.zeros_like(tilts))
        ws = thrust_wrench(robot, d, report["thrust_N"])
        # tilted, leg bending can take the tip past the small-deflection model: gaps there, not an error
        curves = {
            legs: robot.tip_deflection(d, ws, actuator_stiffness=k, legs=legs, on_large="nan")
            for legs in at_home
        }
        written.append(
            save(
                deflection_figure(tilts, curves, at_home, report["thrust_N"]), out / "accuracy_deflection.png"
            )
        )
        alpha, beta, dg = tilt_grid(robot, 15)
        grid = tip_error_map(robot, dg, report["thrust_N"], actuator_stiffness=k)
        title = f"{report['thrust_N']:.4g} N thrust, actuators {k:g} N/m"
        fig = budget_figure(alpha, beta, grid, plan.tip_depth, along, title)
        written.append(save(fig, out / "accuracy_budget.png"))
    print("wrote " + ", ".join(str(p) for p in written))


COMMAND = Command(
    "accuracy",
    help="tip deflection under the drilling thrust and the error budget along the default plan",
    description="Drill-tip accuracy: the tip deflection at home under the thrust (rigid and elastic legs), "
    "and the first-order error budget of the actuator error and the geometric tolerances along the "
    "study's drilling plan. Stiffness of the actuators and the leg material (aluminium) are assumptions.",
    options=add_options,
    run=run,
    as_built_reason=(
        "its budget runs along the default drilling plan, which puu_pin.plan_drilling "
        "does not make for an as-built robot"
    ),
)
