"""Arguments shared by the subcommands that need a collision scene: the bone file, unit and pose."""

from __future__ import annotations

import argparse
import math
from typing import Any

_FACTORS = {"mm": 1e-3, "deg": math.pi / 180.0}


def add_bone_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--bone``, ``--bone-units``, ``--bone-pose`` and ``--clearance-mm``."""
    group = parser.add_argument_group("bone and scene")
    group.add_argument(
        "--bone", metavar="FILE", help="bone mesh (STL, OBJ or PLY); default: the procedural femur"
    )
    group.add_argument(
        "--bone-units", default="m", metavar="UNIT", help="unit of the mesh file: m or mm (default m)"
    )
    group.add_argument(
        "--bone-pose",
        metavar="X,Y,Z,ROLL,PITCH,YAW",
        help="pose of the bone frame in the world: SI (m, rad), or each value with suffix mm / deg, "
        "e.g. 0,0,-55mm,0,0,-90deg; R = Rz(yaw) Ry(pitch) Rx(roll). Default: the documented "
        "placement of the procedural bone, the identity for a file",
    )
    group.add_argument(
        "--clearance-mm", type=float, default=0.0, help="safety distance counted as contact [mm]"
    )


def parse_triplet(text: str, name: str, unit: str = "mm", count: int = 3) -> list[float]:
    """Comma-separated numbers in ``unit`` (mm or deg) to SI.

    Raises:
        ValueError: Naming the option when the text is not ``count`` finite numbers.
    """
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [float(p) * _FACTORS[unit] for p in parts]
    except ValueError:
        raise ValueError(f"{name} {text!r}: expected {count} comma-separated numbers in {unit}") from None
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{name} {text!r}: expected {count} finite comma-separated numbers in {unit}")
    return values


def parse_pose(text: str) -> list[float]:
    """``x,y,z,roll,pitch,yaw``, SI or per-value suffix mm / deg, to SI (m, rad)."""
    out = []
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 6:
        raise ValueError(f"--bone-pose {text!r}: expected 6 comma-separated values x,y,z,roll,pitch,yaw")
    for k, part in enumerate(parts):
        factor = 1.0
        for suffix, value in _FACTORS.items():
            if part.endswith(suffix):
                if (suffix == "mm") != (k < 3):
                    raise ValueError(f"--bone-pose {text!r}: mm applies to x, y, z and deg to the angles")
                part, factor = part[: -len(suffix)].strip(), value
        try:
            number = float(part)
        except ValueError:
            raise ValueError(f"--bone-pose {text!r}: {parts[k]!r} is not a number") from None
        if not math.isfinite(number):
            raise ValueError(f"--bone-pose {text!r}: {parts[k]!r} is not finite")
        out.append(number * factor)
    return out


def scene_from_args(design: Any, args: argparse.Namespace):
    """The collision scene of ``design`` with the bone options of ``args``."""
    from puu_pin.collision import build_scene, load_bone

    pose = parse_pose(args.bone_pose) if args.bone_pose else None
    bone = load_bone(args.bone, units=args.bone_units, pose=pose)
    if not (math.isfinite(args.clearance_mm) and args.clearance_mm >= 0):
        raise ValueError(f"--clearance-mm {args.clearance_mm!r}: a distance >= 0 mm is needed")
    return build_scene(design, bone, clearance=args.clearance_mm * 1e-3)
