"""The parametric xacro rendered to the tree URDF of a design."""

from __future__ import annotations

import re
from functools import lru_cache
from importlib import resources
from pathlib import Path

import xacro

from puu_pin.description.names import XACRO_NAME
from puu_pin.design import PARAMETERS, Design
from puu_pin.exceptions import DesignError


def xacro_path() -> Path:
    """Path of the parametric xacro shipped inside the package."""
    return Path(str(resources.files("puu_pin") / "urdf" / XACRO_NAME))


def xacro_arguments(design: Design) -> dict[str, str]:
    """The xacro arguments for a design, as exact decimal strings (repr of the floats)."""
    args = {"mobility": design.mobility}
    for name in PARAMETERS:
        value = design.R if name == "base_radius" else getattr(design, name)
        args[name] = repr(float(value))
    return args


@lru_cache(maxsize=64)
def _render(arguments: tuple[tuple[str, str], ...]) -> str:
    document = xacro.process_file(str(xacro_path()), mappings=dict(arguments))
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
