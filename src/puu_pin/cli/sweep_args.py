"""Sweep options of the ``puu-pin`` command line: axes and ranges with units, criteria settings, where.

``puu-pin sweep``, ``puu-pin optimize`` and ``puu-pin workspace --sweep`` share them.
"""

from __future__ import annotations

import argparse
import math
import re
from typing import TYPE_CHECKING, Any

from puu_pin.cli.limits import add_force_argument, check_poses
from puu_pin.cli.values import parse_counts, parse_pose, parse_value
from puu_pin.design import PARAMETERS, canonical_name, check_value

if TYPE_CHECKING:
    from puu_pin.studies import Options

# The functions import puu_pin.studies inside: it loads dask and trimesh, which `puu-pin --help`
# must not wait for.

_COUNT = re.compile(r"[+-]?\d+")

AXIS_FORM = "NAME=LO:HI:N, NAME=LO:HI:STEP or NAME=V1,V2,..., e.g. leg_length=50mm:100mm:11"
"""What :func:`parse_axis` reads, as its error messages quote it."""

BOUNDS_FORM = "NAME=LO:HI, e.g. leg_length=50mm:100mm"
"""What :func:`parse_bounds` reads, as its error messages quote it."""


def split_spec(option: str, item: str, form: str) -> tuple[str, str]:
    """``NAME=TEXT`` to (name, text), both stripped and not empty.

    Raises:
        ValueError: Naming ``option`` and the expected ``form`` otherwise.
    """
    name, sep, text = item.partition("=")
    name, text = name.strip(), text.strip()
    if not sep or not name or not text:
        raise ValueError(f"{option} {item!r}: expected {form}")
    return name, text


def parse_axis(item: str, option: str = "--grid") -> tuple[str, list[Any]]:
    """``NAME=LO:HI:N``, ``NAME=LO:HI:STEP`` or ``NAME=V1,V2,...`` to (name, SI values).

    A bare integer third field is a count; anything else (a unit suffix, a decimal point) is a
    step, which must divide the range. Endpoints and values take the suffixes mm and deg.

    Raises:
        DesignError: For an unknown parameter or a value outside the parameter's range.
        SweepError: For an empty range, a count below 1 or a step that does not divide the range.
        ValueError: For malformed text.
    """
    from puu_pin.studies import axis_values

    name, text = split_spec(option, item, AXIS_FORM)
    canonical = canonical_name(name)
    if ":" not in text:
        values = [v.strip() for v in text.split(",")]
        if canonical != "mobility":
            values = [parse_value(name, v) for v in values]
        return name, [check_value(name, v) for v in values]
    parts = [p.strip() for p in text.split(":")]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"{option} {item!r}: expected LO:HI:N (a count) or LO:HI:STEP, or V1,V2,...")
    low, high = parse_value(name, parts[0]), parse_value(name, parts[1])
    if _COUNT.fullmatch(parts[2]):
        return name, axis_values(name, low, high, count=int(parts[2]))
    return name, axis_values(name, low, high, step=parse_value(name, parts[2]))


def parse_bounds(option: str, item: str) -> tuple[str, tuple[float, float]]:
    """``NAME=LO:HI`` (SI, or with suffixes mm / deg) to (name, (lo, hi)); checked by the caller."""
    name, text = split_spec(option, item, BOUNDS_FORM)
    canonical_name(name)
    parts = [p.strip() for p in text.split(":")]
    if len(parts) != 2 or not all(parts):
        raise ValueError(f"{option} {item!r}: expected {BOUNDS_FORM}")
    return name, (parse_value(name, parts[0]), parse_value(name, parts[1]))


def add_option_arguments(parser: argparse.ArgumentParser) -> None:
    """The criteria settings (:class:`puu_pin.studies.Options`) as flags."""
    group = parser.add_argument_group("criteria settings")
    group.add_argument("--workspace-grid", metavar="N0,N1,N2", help="workspace grid (default 25,25,13)")
    group.add_argument("--no-collisions", action="store_true", help="workspace without collision checks")
    group.add_argument(
        "--bone-pose",
        metavar="X,Y,Z,ROLL,PITCH,YAW",
        help="pose of the procedural bone (SI, or values with mm / deg); default: its documented pose",
    )
    group.add_argument(
        "--no-u-joints", action="store_true", help="tilt criteria with the stroke only (no U-joint limits)"
    )
    group.add_argument("--force-rate-hz", type=float, default=None, help="samples/s of the force feed (100)")
    add_force_argument(parser)


def options_from_args(args: argparse.Namespace, **settings: Any) -> Options:
    """The :class:`puu_pin.studies.Options` of ``settings`` and the flags of :func:`add_option_arguments`.

    A parser with only some of those flags (``workspace`` has ``--no-collisions`` and
    ``--bone-pose``, and gives its grid, ranges and margin as ``settings``) keeps the
    :class:`~puu_pin.studies.Options` default for the others.
    """
    from puu_pin.studies import Options

    flags = vars(args)
    force = bool(flags.get("force"))
    if flags.get("workspace_grid"):
        settings["workspace_grid"] = parse_counts(flags["workspace_grid"], "--workspace-grid")
        check_poses(math.prod(settings["workspace_grid"]), "--workspace-grid (each design)", force)
    settings.setdefault("force", force)
    if flags.get("no_collisions"):
        settings["collisions"] = False
    if flags.get("bone_pose"):
        settings["bone_pose"] = tuple(parse_pose(flags["bone_pose"]))
    if flags.get("no_u_joints"):
        settings["u_joints"] = False
    if flags.get("force_rate_hz") is not None:
        settings["force_rate_hz"] = flags["force_rate_hz"]
    return Options(**settings)


def add_execution_arguments(parser: argparse.ArgumentParser, description: str | None = None) -> None:
    """Where to run: ``--workers``, ``--scheduler``, ``--timeout``, and ``--no-progress``.

    ``description`` says what these apply to where the command does more than run a sweep.
    """
    group = parser.add_argument_group("execution", description)
    group.add_argument(
        "--workers",
        type=int,
        default=None,
        help="local Dask cluster of N worker processes (default: one per core); 0 runs in this process",
    )
    group.add_argument(
        "--scheduler",
        metavar="ADDR",
        help="an existing Dask scheduler, e.g. tcp://127.0.0.1:8786 (`dask scheduler` + `dask worker`)",
    )
    group.add_argument("--timeout", type=float, default=10.0, help="seconds to wait for --scheduler")
    group.add_argument("--no-progress", action="store_true", help="no progress bar")


def execution_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """Where and how to run, from the flags of :func:`add_execution_arguments`.

    Returns:
        The keyword arguments ``scheduler``, ``workers``, ``timeout`` and ``progress`` of
        :func:`puu_pin.studies.run_sweep` and :func:`puu_pin.studies.optimize`.
    """
    return {
        "scheduler": args.scheduler,
        "workers": args.workers,
        "timeout": args.timeout,
        "progress": not args.no_progress,
    }


def where(args: argparse.Namespace) -> str:
    """Human-readable description of where the run goes."""
    from puu_pin.studies import machine_workers

    if args.workers == 0:
        return "this process (serial)"
    if args.scheduler:
        return f"the scheduler at {args.scheduler}"
    return f"a local cluster of {args.workers or machine_workers()} workers"


def shown(name: str, value: Any) -> str:
    """A parameter value as people read it: mm for lengths, deg for angles."""
    unit = PARAMETERS[name].unit if name in PARAMETERS else ""
    if isinstance(value, float) and unit == "m":
        return f"{value * 1e3:.4g}mm"
    if isinstance(value, float) and unit == "rad":
        return f"{math.degrees(value):.4g}deg"
    return f"{value:.4g}" if isinstance(value, float) else str(value)
