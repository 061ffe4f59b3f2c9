"""``puu-pin workspace``: classify a grid or random sample of the coordinates; files and plots."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from puu_pin.cli.args import add_bone_arguments, scene_from_args
from puu_pin.cli.command import Command
from puu_pin.cli.interrupts import exit_status
from puu_pin.cli.limits import check_poses
from puu_pin.cli.sweep_args import add_execution_arguments, execution_from_args, options_from_args, split_spec
from puu_pin.cli.values import parse_counts, parse_triplet, parse_value
from puu_pin.design import Design
from puu_pin.exceptions import AsBuiltUnsupportedError
from puu_pin.output_files import make_folder, write_text
from puu_pin.robot import load
from puu_pin.stop_signals import clear

if TYPE_CHECKING:
    import numpy as np

    from puu_pin.analysis import WorkspaceResult

# The functions import puu_pin.analysis, studies and report inside: they load trimesh, scipy, dask
# and matplotlib, which `puu-pin --help` must not wait for.

DEFAULT_GRID = (41, 41, 21)
"""Points per coordinate of the grid without ``--grid``."""


def add_options(parser: argparse.ArgumentParser) -> None:
    """The options of ``puu-pin workspace``: the sampling (deg, mm), the checks, output, --sweep."""
    how = parser.add_mutually_exclusive_group()
    how.add_argument(
        "--grid", metavar="N0,N1,N2", help="points per coordinate of a regular grid (default 41,41,21)"
    )
    how.add_argument("--samples", type=int, metavar="N", help="size of a uniform random sample")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random sample")
    parser.add_argument("--range0", metavar="LO,HI", help="range of alpha [deg] (2R1T) or x [mm] (3T)")
    parser.add_argument("--range1", metavar="LO,HI", help="range of beta [deg] (2R1T) or y [mm] (3T)")
    parser.add_argument("--z-mm", metavar="LO,HI", help="range of z [mm]")
    parser.add_argument(
        "--min-inverse-condition",
        type=float,
        default=None,
        help="singularity margin: refuse poses with 1/kappa below this (default 0.05)",
    )
    parser.add_argument("--no-collisions", action="store_true", help="skip the collision checks")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR", help="write results and plots here")
    parser.add_argument("--no-plots", action="store_true", help="write no plots")
    parser.add_argument(
        "--json", action="store_true", help="print the summary as JSON (SI units in key names)"
    )
    parser.add_argument("--sweep", metavar="NAME=V1,V2,...", help="one run per value of a design parameter")
    add_execution_arguments(parser, "--workers, --scheduler and --timeout: where --sweep runs")
    add_bone_arguments(parser)


def _ranges(design: Design, args: argparse.Namespace) -> np.ndarray:
    """(3, 2) sampling ranges of the coordinates [rad or m], the defaults of ``design`` where not given."""
    from puu_pin.analysis import default_ranges

    r = default_ranges(design)
    unit0 = "deg" if design.mobility == "2R1T" else "mm"
    for k, (text, name, unit) in enumerate(
        ((args.range0, "--range0", unit0), (args.range1, "--range1", unit0), (args.z_mm, "--z-mm", "mm"))
    ):
        if text:
            r[k] = parse_triplet(text, name, unit, count=2)
    return r


def run(args: argparse.Namespace, design: Design) -> int:
    """Run ``puu-pin workspace`` on ``design``; returns the exit status."""
    from puu_pin.analysis import MIN_INVERSE_CONDITION, WorkspaceError, workspace
    from puu_pin.report.plots.workspace import plot_cloud, plot_slices

    margin = MIN_INVERSE_CONDITION if args.min_inverse_condition is None else args.min_inverse_condition
    sampling = (
        {"samples": args.samples, "seed": args.seed}
        if args.samples is not None
        else {"grid": DEFAULT_GRID if args.grid is None else parse_counts(args.grid, "--grid")}
    )
    options = {
        **sampling,
        "ranges": _ranges(design, args),
        "min_inverse_condition": margin,
        "collisions": not args.no_collisions,
    }
    count = options["samples"] if "samples" in options else math.prod(options["grid"])
    check_poses(count, "--samples" if "samples" in options else "--grid", args.force)
    if args.sweep:
        if design.as_built:
            raise AsBuiltUnsupportedError(
                "puu-pin workspace --sweep",
                "it sweeps the CAD parameters, which a [deviations] table would not follow: "
                "drop --sweep (puu-pin workspace takes the table)",
            )
        return _run_sweep(args, design, options)
    robot = load(design)
    scene = None if args.no_collisions else scene_from_args(design, args)
    out = args.out
    npz = None if out is None else out / "workspace.npz"
    interrupted = 0  # the exit status of an interrupted run: 130 (Ctrl-C) or 143 (SIGTERM)
    try:
        result = workspace(
            robot, scene=scene, out=npz, progress=not args.no_progress, force=args.force, **options
        )
    except WorkspaceError as error:
        print(f"puu-pin workspace: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as interrupt:  # the finished part is summarised, then 130 or 143
        result = getattr(interrupt, "partial", None)
        if result is None:  # before the first block: nothing to keep
            raise
        interrupted = exit_status(interrupt)
        clear()  # handled here: main must not raise it again
    summary = result.summary()
    if out is not None:
        make_folder(out)
        write_text(out / "summary.json", json.dumps(summary, indent=2), root=out)
        if not args.no_plots and result.n_done:
            for color in ("condition", "reason"):
                plot_slices(result, out / f"slices_{color}.png", color=color)
                plot_cloud(result, out / f"cloud_{color}.png", color=color)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print(result, summary, out)
    if interrupted:
        print(
            f"puu-pin workspace: interrupted after {result.n_done} of {len(result.status)} "
            "samples; the finished part is kept",
            file=sys.stderr,
        )
        return interrupted
    return 0


def _print(result: WorkspaceResult, summary: dict, out: Path | None) -> None:
    """The text report of a single workspace (mm, deg, cm^3 as the lines say)."""
    deg = 180.0 / math.pi
    print(f"samples {summary['samples']}, evaluated {summary['evaluated']}, reachable {summary['reachable']}")
    print(f"{'status':<44} {'samples':>8}")
    for name, count in summary["counts"].items():
        print(f"{name:<44} {count:>8}")
    print(f"volume in the coordinates         {summary['volume_coordinates']:.6g} {summary['volume_unit']}")
    tv = summary["tip_volume"]
    print(
        f"drill tip cloud volume [cm^3]     voxels {tv['voxels_m3'] * 1e6:.3f} "
        f"(voxel {tv['voxel_m'] * 1e3:.2f} mm),"
        f" convex hull {tv['hull_m3'] * 1e6:.3f}"
    )
    print(f"GCI (mean 1/kappa)                {summary['gci']:.4f}")
    print(f"boundary samples                  {summary['boundary_samples']}")
    if result.design.mobility == "2R1T":
        t = summary["tilt_all_z"]
        print(
            "tilt over all z [deg]             alpha {:.2f} .. {:.2f}, beta {:.2f} .. {:.2f}; "
            "at beta = 0: alpha "
            "{:.2f} .. {:.2f}; at alpha = 0: beta {:.2f} .. {:.2f}".format(
                *(
                    deg * t[k]
                    for k in (
                        "alpha_min_rad",
                        "alpha_max_rad",
                        "beta_min_rad",
                        "beta_max_rad",
                        "alpha_min_at_beta0_rad",
                        "alpha_max_at_beta0_rad",
                        "beta_min_at_alpha0_rad",
                        "beta_max_at_alpha0_rad",
                    )
                )
            )
        )
        print(f"{'z [mm]':>8} {'alpha min':>10} {'alpha max':>10} {'beta min':>10} {'beta max':>10}  [deg]")
        for lvl in result.tilt()["levels"]:
            print(
                f"{lvl['z_m'] * 1e3:>8.2f} "
                + " ".join(
                    f"{deg * lvl[k]:>10.2f}"
                    for k in ("alpha_min_rad", "alpha_max_rad", "beta_min_rad", "beta_max_rad")
                )
            )
    if out is not None:
        print(f"results in {out}/ (workspace.npz, summary.json, plots)")


def _run_sweep(args: argparse.Namespace, design: Design, options: dict) -> int:
    """``--sweep``: one workspace per value of a design parameter, on the sweep engine; one line each."""
    from puu_pin.studies import WORKSPACE_CRITERIA, run_sweep

    # Values as --set reads them, unchecked: a value out of range is a failed row, as it always was.
    name, text = split_spec("--sweep", args.sweep, "NAME=V1,V2,... e.g. leg_length=50mm,70mm,100mm")
    if "grid" not in options:
        raise ValueError("--sweep scores each design on a grid: give --grid N0,N1,N2, not --samples")
    if args.bone or args.clearance_mm:
        raise ValueError("--sweep uses the procedural bone (--bone-pose) without a clearance")
    values = [parse_value(name, v.strip()) for v in text.split(",")]
    explicit = any((args.range0, args.range1, args.z_mm))
    settings = options_from_args(
        args,
        workspace_grid=options["grid"],
        workspace_ranges=tuple(map(tuple, options["ranges"])) if explicit else None,
        min_inverse_condition=options["min_inverse_condition"],
    )
    table = run_sweep(
        [{name: value} for value in values], WORKSPACE_CRITERIA, settings, base=design, out=args.out,
        **execution_from_args(args),
    )
    if args.json:
        print(json.dumps(table.rows, indent=2, default=str))
        return 0
    unit = "rad^2 m" if design.mobility == "2R1T" else "m^3"
    print(f"volume: reachable samples x grid cell [{unit}] (half cells on the box's faces, as a single run "
          "prints it); hull: convex hull of the drill-tip cloud")
    print(f"{name:>16} {'status':>7} {'volume':>12} {'hull [cm^3]':>12} {'GCI':>8} {'min 1/kappa':>12}")
    for value, row in zip(values, table.rows, strict=True):
        print(
            f"{value!s:>16} {row['status']:>7} {row['workspace_volume']:>12.5g} "
            f"{row['tip_volume_m3'] * 1e6:>12.4f} {row['gci']:>8.4f} {row['singularity_margin']:>12.4f}"
        )
        if row["error"]:
            print(f"{'':>16} {row['error']}")
    return 0


COMMAND = Command(
    "workspace",
    help="collision-aware workspace: reasons, volume, tilt, GCI; npz and plots",
    description="Classify a grid (--grid) or a random sample (--samples) of the independent "
    "coordinates as reachable or not, with the reason of each failure (IK, singularity margin, "
    "collision pair), and write workspace.npz, summary.json and plots into --out. Ctrl-C stops "
    "after the current block and keeps what is finished. With --sweep, score one workspace per "
    "value of a design parameter with the sweep engine (puu-pin sweep: a local Dask cluster, "
    "--scheduler or --workers 0) and print one line each.",
    options=add_options,
    run=run,
    as_built=True,
)
