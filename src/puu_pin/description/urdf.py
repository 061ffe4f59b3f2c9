"""Robot description: the xacro rendered to a tree URDF, and the loop closures beside it.

The closures are written in the convention of Gepetto's example-parallel-robots (a YAML file
with ``closed_loop`` frame pairs, their ``type`` and the actuated joint names ``name_mot``), so
tools that already read that convention can load the robot. See ``docs/closures.md``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import yaml

from puu_pin.design import PARAMETERS, Design
from puu_pin.exceptions import DesignError

LEGS = (1, 2, 3)

ACTUATED_JOINTS = tuple(f"actuator_{i}" for i in LEGS)
LEG_JOINTS = tuple(
    (f"actuator_{i}", f"proximal_{i}a", f"proximal_{i}b", f"distal_{i}a", f"distal_{i}b") for i in LEGS
)
"""Per leg, its five joints in tree order: actuator, proximal a/b, distal a/b."""

CLOSURE_FRAMES = (("platform_anchor_2", "leg_2_tip"), ("platform_anchor_3", "leg_3_tip"))
"""Frame pairs welded (6D) by the loop closures: (frame on the platform, frame ending a leg)."""

XACRO_NAME = "3puu.urdf.xacro"
URDF_NAME = "3puu.urdf"
CLOSURES_NAME = "3puu.yaml"


@dataclass(frozen=True)
class Closure:
    """One loop closure: two frames that coincide (position and orientation) when closed."""

    frame1: str
    frame2: str
    type: str = "6d"


CLOSURES = tuple(Closure(a, b) for a, b in CLOSURE_FRAMES)


XACRO_RELATIVE = f"urdf/{XACRO_NAME}"
"""The xacro's path in the repository, and in the package (``puu_pin/urdf/``, a copy the wheel ships)."""


def xacro_path() -> Path:
    """Path of the parametric xacro shipped inside the package."""
    return Path(str(resources.files("puu_pin") / XACRO_RELATIVE))


def xacro_arguments(design: Design) -> dict[str, str]:
    """The xacro arguments for a design, as exact decimal strings (repr of the floats).

    ``base_radius`` is passed only when the design gives it; otherwise the xacro derives it.
    """
    args = {"mobility": design.mobility}
    for name in PARAMETERS:
        value = getattr(design, name)
        if value is not None:
            args[name] = repr(float(value))
    return args


@lru_cache(maxsize=64)
def _render(arguments: tuple[tuple[str, str], ...]) -> str:
    import xacro

    # xacro's banner quotes the input path as given: open the file relative to the package
    # folder, so the text reads urdf/3puu.urdf.xacro in every install, as the xacro command
    # run at the repository root writes it.
    saved = xacro.root_dir
    xacro.root_dir = str(xacro_path().parent.parent)
    try:
        document = xacro.process_file(XACRO_RELATIVE, mappings=dict(arguments))
    finally:
        xacro.root_dir = saved
    return document.toprettyxml(indent="  ")


_NUMBER = re.compile(r"(?<![\w.])[-+]?(?:nan|inf)(?![\w])", re.IGNORECASE)


def render_urdf(design: Design) -> str:
    """Render the tree URDF of a design.

    Raises:
        DesignError: If the rendered file would hold a NaN or infinite number (never written).
    """
    text = _render(tuple(sorted(xacro_arguments(design).items())))
    match = _NUMBER.search(text)
    if match:
        raise DesignError("design", design, f"a geometry without NaN/inf (rendered {match.group(0)!r})")
    return text


def closures_document(design: Design) -> dict:
    """The closure sidecar content (example-parallel-robots convention plus puu_pin keys)."""
    return {
        "closed_loop": [[c.frame1, c.frame2] for c in CLOSURES],
        "type": [c.type for c in CLOSURES],
        "name_mot": list(ACTUATED_JOINTS),
        "joint_name": [],
        "joint_type": [],
        "puu_pin": {
            "urdf": URDF_NAME,
            "mobility": design.mobility,
            "coordinates": list(design.coordinates),
            "design": {k: v for k, v in design.to_dict().items()},
            "base_radius_m": design.R,
        },
    }


def write_description(design: Design, out_dir: str | Path) -> dict[str, Path]:
    """Write ``3puu.urdf`` and the closure file ``3puu.yaml`` into ``out_dir``.

    Returns:
        Mapping ``{"urdf": path, "closures": path}``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    urdf_path = out / URDF_NAME
    closures_path = out / CLOSURES_NAME
    urdf_path.write_text(render_urdf(design))
    closures_path.write_text(yaml.safe_dump(closures_document(design), sort_keys=False))
    return {"urdf": urdf_path, "closures": closures_path}


def read_closures(path: str | Path) -> list[Closure]:
    """Read the frame pairs of a closure file in the example-parallel-robots convention."""
    content = yaml.safe_load(Path(path).read_text())
    pairs = content.get("closed_loop", [])
    types = content.get("type", ["6d"] * len(pairs))
    return [Closure(a, b, t.lower()) for (a, b), t in zip(pairs, types, strict=True)]
