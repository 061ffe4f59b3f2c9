"""``puu-pin plan``: a drilling plan from an entry to a target point, or a map of drill directions."""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

from puu_pin.cli.args import add_bone_arguments, scene_from_args
from puu_pin.cli.command import Command
from puu_pin.cli.scan import add_scan_arguments, scan_from_args
from puu_pin.cli.values import parse_triplet
from puu_pin.design import Design
from puu_pin.output_files import open_output, write_text
from puu_pin.robot import load

# run() imports puu_pin.analysis inside: it loads trimesh and scipy, which `puu-pin --help` must not
# wait for.


def add_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``puu-pin plan``: the hole (mm), the base, the direction map, output, the bone."""
    parser.add_argument(
        "--entry-mm", required=True, metavar="X,Y,Z", help="entry point on the bone surface [mm]"
    )
    parser.add_argument(
        "--target-mm", metavar="X,Y,Z", help="bottom of the hole [mm] (not with --directions)"
    )
    parser.add_argument(
        "--base",
        default="free",
        choices=["free", "translate", "fixed"],
        help="what may move: rotation and translation (free), translation only, nothing",
    )
    parser.add_argument("--approach-mm", type=float, default=5.0, help="feed before the entry [mm]")
    parser.add_argument("--step-mm", type=float, default=0.5, help="feed sampling step [mm]")
    parser.add_argument("--csv", type=Path, metavar="FILE", help="write the actuator trajectory (mm) here")
    parser.add_argument("--json", action="store_true", help="print JSON (SI units in key names)")
    parser.add_argument("--directions", action="store_true", help="map feasible directions at the entry")
    parser.add_argument("--depth-mm", type=float, default=10.0, help="hole depth of the direction map [mm]")
    parser.add_argument("--polar-deg", default="0,15,30,45,60", help="angles from the inward normal [deg]")
    parser.add_argument("--azimuth-deg", default="0,45,90,135,180,225,270,315", help="angles about it [deg]")
    parser.add_argument("--plot", type=Path, metavar="FILE", help="write the direction map as an image")
    parser.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="write DIR/plan.json (the plan and its target_error, mm) and DIR/target_error.png",
    )
    add_bone_arguments(parser)
    add_scan_arguments(parser)


ANGLE_RANGES = {"--polar-deg": (0.0, 90.0), "--azimuth-deg": (-360.0, 360.0)}
"""Valid angles [deg]: from the inward normal up to the surface's plane; one turn either way about it."""


def _angles(text: str, name: str) -> list[float]:
    """Comma-separated angles [deg], each finite and inside :data:`ANGLE_RANGES` of ``name``."""
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"{name} {text!r}: expected comma-separated numbers in deg") from None
    low, high = ANGLE_RANGES[name]
    if not values or not all(low <= v <= high for v in values):  # NaN fails the comparison too
        raise ValueError(f"{name} {text!r}: expected comma-separated angles from {low:g} to {high:g} deg")
    return values


def run(args: argparse.Namespace, design: Design) -> int:
    """Run ``puu-pin plan`` on ``design``; returns the exit status."""
    from puu_pin.analysis import direction_map, plan_drilling

    for name, text in (("--polar-deg", args.polar_deg), ("--azimuth-deg", args.azimuth_deg)):
        _angles(text, name)  # checked in every mode, before the scene is built
    if args.plot and not args.directions:  # it was ignored without a word
        raise ValueError("--plot draws the map of drill directions: it needs --directions")
    if args.out and args.directions:
        raise ValueError("--out writes a hole's plan and its target error: not with --directions")
    robot = load(design)
    scan = scan_from_args(args)  # with --ct: the scan's bone, and entry and target in image coordinates
    scene = scene_from_args(design, args, bone=None if scan is None else scan.bone)
    entry = parse_triplet(args.entry_mm, "--entry-mm")
    options = {"base": args.base, "approach": args.approach_mm * 1e-3, "step": args.step_mm * 1e-3}
    if args.directions:
        if args.target_mm:
            raise ValueError("--target-mm and --directions exclude each other (the map tries many targets)")
        m = direction_map(
            robot,
            entry,
            args.depth_mm * 1e-3,
            _angles(args.polar_deg, "--polar-deg"),
            _angles(args.azimuth_deg, "--azimuth-deg"),
            scene=scene,
            **options,
        )
        if args.plot:
            from puu_pin.report.plots.drilling import plot_direction_map  # matplotlib: only for --plot

            plot_direction_map(m, args.plot)
        if args.json:
            print(
                json.dumps(
                    {
                        "polar_deg": _angles(args.polar_deg, "--polar-deg"),
                        "azimuth_deg": _angles(args.azimuth_deg, "--azimuth-deg"),
                        "feasible": m.feasible.tolist(),
                        "clearance_m": m.clearance.tolist(),
                        "reason": m.reason.tolist(),
                    },
                    indent=2,
                )
            )
            return 0
        print(
            "feasible drill directions (rows: angle from the inward normal [deg]; columns: azimuth [deg]);"
            " numbers: clearance to the bone [mm], x: infeasible"
        )
        azimuth = _angles(args.azimuth_deg, "--azimuth-deg")
        print(f"{'':>8}" + "".join(f"{a:>8.0f}" for a in azimuth))
        for i, p in enumerate(_angles(args.polar_deg, "--polar-deg")):
            cells = "".join(
                f"{m.clearance[i, j] * 1e3:>8.2f}" if m.feasible[i, j] else f"{'x':>8}"
                for j in range(len(azimuth))
            )
            print(f"{p:>8.0f}{cells}")
        return 0
    if not args.target_mm:
        raise ValueError("--target-mm X,Y,Z is needed (or --directions for a map)")
    target = parse_triplet(args.target_mm, "--target-mm")
    plan = plan_drilling(robot, entry, target, scene=scene, **options)
    if args.csv and plan.feasible:
        with open_output(args.csv, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["tip_depth_mm", "z_mm", "d1_mm", "d2_mm", "d3_mm"])
            for s, c, d in zip(plan.tip_depth, plan.coords, plan.d, strict=True):
                writer.writerow([f"{s * 1e3:.4f}", f"{c[2] * 1e3:.4f}", *(f"{x * 1e3:.4f}" for x in d)])
    document = None
    if scan is not None or args.out:
        document = write_outputs(robot, plan, scan, args.out)
    if args.json:
        print(json.dumps(plan.summary() if document is None else document, indent=2))
    elif plan.feasible:
        base = plan.base
        print(f"feasible: {plan.reason}")
        print(
            f"hole depth {plan.depth * 1e3:.2f} mm, "
            f"direction (bone frame) {[round(float(v), 4) for v in plan.direction]}"
        )
        print(
            "base placement offset: translation [mm] "
            f"{[round(float(v) * 1e3, 3) for v in base.translation]}, "
            f"z axis {[round(float(v), 4) for v in base.rotation[:, 2]]}"
        )
        print(
            f"actuators (all equal, zero tilt) from {plan.d[0, 0] * 1e3:+.2f} mm "
            f"to {plan.d[-1, 0] * 1e3:+.2f} mm "
            f"over {len(plan.d)} samples"
        )
        m = plan.margins
        print(
            f"margins: stroke {m['stroke_m'] * 1e3:.2f} mm, 1/kappa {m['inverse_condition']:.3f}, "
            "bone clearance "
            f"{m['bone_clearance_m'] * 1e3:.2f} mm ({m['bone_clearance_pair']}), overall "
            f"{m['clearance_m'] * 1e3:.2f} mm ({m['clearance_pair']})"
        )
        if document is not None:
            print_target_error(document)
    else:
        print(f"infeasible: {plan.reason}")
    if not plan.feasible:
        print("puu-pin plan: no feasible plan", file=sys.stderr)
        return 1
    return 0


def write_outputs(robot, plan, scan, out: Path | None) -> dict:
    """The plan's document (summary, scan, target error); written to ``out``/plan.json with its figure."""
    from puu_pin.analysis import target_error

    document = {"plan": plan.summary(), "frame": "bone", "scan": None, "target_error": None}
    if scan is not None:
        document["frame"] = "image (LPS): the scan's, placed by the registration"
        document["scan"] = scan.summary()
    error = None
    if plan.feasible:
        registration = None if scan is None else scan.registration
        fiducials = None if scan is None else scan.fiducials.image
        error = target_error(robot, plan, registration, fiducials, math.nan if scan is None else scan.fle)
        document["target_error"] = error.summary()
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        if error is not None:
            from puu_pin.report.plots.target_error import plot_target_error  # matplotlib: here only

            bone = scan.bone if scan is not None else plan.scene.bone.bone
            world = plan.base.act  # the placed base's frame -> the scene's world
            local = plan.scene.bone.bone
            entry, target = (world(local.to_world(p)) for p in (plan.entry, plan.target))
            figure = plot_target_error(bone.world_mesh(), entry, target, error, out / "target_error.png")
            document["target_error"]["figure"] = figure.name
        write_text(out / "plan.json", json.dumps(document, indent=2) + "\n", root=out)
    return document


def print_target_error(document: dict) -> None:
    """The target error's lines of the text output (mm)."""
    error = document.get("target_error")
    if not error:
        return
    tre = error["registration_tre_mm"]
    axes = error["ellipsoid_95"]["semi_axes_mm"]
    print(
        "target error [mm]: registration TRE "
        + (f"{tre:.3f} (FLE {error['fle_mm']:.3f})" if tre is not None else "- (no scan)")
        + f", robot budget {error['robot_budget_mm']:.3f}, deflection {error['deflection_mm']:.4f} "
        f"at {error['thrust_N']:.4g} N; combined RMS {error['combined_rms_mm']:.3f}, 95 % ellipsoid "
        f"semi-axes {', '.join(f'{a:.3f}' for a in axes)}"
    )


COMMAND = Command(
    "plan",
    help="plan a straight hole: base placement, actuator trajectory and margins, or why not",
    description="Plan a hole from --entry-mm to --target-mm (bone frame): the base placement that puts "
    "the drill line on it (the 2R1T platform feeds along its base z axis at zero tilt only), the "
    "actuator trajectory of the feed and its margins, or the reason it is impossible (exit status "
    "1). With --directions, map which directions at the entry are feasible. With --ct and --fiducials "
    "the bone is the scan's, entry and target are image coordinates (LPS, mm), and the target error "
    "(registration, robot budget, deflection) is printed and, with --out, written to plan.json.",
    options=add_options,
    run=run,
    as_built_reason=(
        "puu_pin.plan_drilling feeds the drill by a pure translation, which an as-built robot does not follow"
    ),
)
