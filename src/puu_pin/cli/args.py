"""Subcommands of ``puu-pin``, one module each, and the helpers they share.

Each module defines ``register(subparsers)``; :mod:`puu_pin.cli.main` lists the modules.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from puu_pin.design import ALIASES, PARAMETERS, Design
from puu_pin.exceptions import DesignError

_SUFFIXES = {"mm": ("m", 1e-3), "deg": ("rad", math.pi / 180.0)}
"""Unit suffix -> (SI unit of the parameters it applies to, factor to SI)."""


def add_design_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--design FILE.toml`` and ``--set name=value`` (repeatable) to a subcommand's parser."""
    parser.add_argument(
        "--design",
        dest="design_file",
        type=Path,
        metavar="FILE.toml",
        help="read the design from a TOML file (name = value; numbers SI, or strings such as "
        "'50mm' or '70deg'; optionally under a [design] table); --set values override it",
    )
    parser.add_argument(
        "--set",
        dest="assignments",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="change a design parameter (repeatable); SI value, or with suffix mm or deg, e.g. "
        "r=50mm, theta0=70deg, stroke=0.04, mobility=3T. The names r, L, R and home_leg_angle "
        "(theta0) are accepted.",
    )


def parse_value(name: str, text: str) -> Any:
    """Turn the text of ``--set name=text`` into an SI value (str for ``mobility``).

    Raises:
        DesignError: For a non-numeric value or a unit suffix that does not fit the parameter.
    """
    canonical = ALIASES.get(name, name)
    if canonical not in PARAMETERS:
        # mobility (a string), or an unknown name that Design.from_params reports with the list.
        return text
    spec = PARAMETERS[canonical]
    number, factor = text, 1.0
    for suffix, (unit, scale) in _SUFFIXES.items():
        if text.endswith(suffix):
            if spec.unit != unit:
                raise DesignError(
                    name, text, f"{spec.describe()}; the suffix {suffix} applies to {unit} only"
                )
            number, factor = text[: -len(suffix)].strip(), scale
            break
    try:
        value = float(number)
    except ValueError:
        raise DesignError(name, text, f"{spec.describe()} (SI, or with suffix mm / deg)") from None
    return value * factor


def parse_assignments(items: list[str]) -> dict[str, Any]:
    """Parse every ``name=value`` of ``--set`` into a parameter dictionary (SI values).

    Raises:
        ValueError: For an item without ``=`` or with an empty name.
        DesignError: For a bad value or a parameter given twice.
    """
    params: dict[str, Any] = {}
    seen: dict[str, str] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name:
            raise ValueError(f"--set {item!r}: expected NAME=VALUE, e.g. r=50mm or theta0=70deg")
        canonical = ALIASES.get(name, name)
        if canonical in seen:
            raise DesignError(name, text, f"given once (already set as {seen[canonical]!r})")
        seen[canonical] = item
        params[name] = parse_value(name, text)
    return params


def read_design_file(path: str | Path) -> dict[str, Any]:
    """Design parameters from a TOML file, as SI values (the same rules as ``--set``).

    The file holds ``name = value`` pairs at the top level or under a ``[design]`` table.
    Numbers are SI; strings may carry the suffixes ``mm`` and ``deg``; ``mobility`` is a string.

    Raises:
        ValueError: For a missing or unreadable file or a TOML syntax error (file and reason).
        DesignError: For a value that is neither a number nor a string, or a bad unit suffix.
    """
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - Python 3.10
        import tomli as tomllib

    path = Path(path)
    try:
        document = tomllib.loads(path.read_text())
    except OSError as error:
        raise ValueError(f"design file {str(path)!r}: {error.strerror or error}") from None
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"design file {str(path)!r} is not valid TOML: {error}") from None
    table = document.get("design", document)
    if not isinstance(table, dict):
        raise ValueError(f"design file {str(path)!r}: [design] must be a table of name = value pairs")
    params: dict[str, Any] = {}
    for name, value in table.items():
        if isinstance(value, str):
            params[name] = parse_value(name, value.strip())
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            params[name] = float(value)
        else:
            raise DesignError(name, value, f"a number (SI) or a string such as '50mm' (in {path})")
    return params


def design_from_args(args: argparse.Namespace) -> Design:
    """The validated design of a subcommand's ``--design`` file and ``--set`` arguments."""
    params = read_design_file(args.design_file) if getattr(args, "design_file", None) else {}
    overrides = parse_assignments(args.assignments)
    canonical = {ALIASES.get(k, k): k for k in overrides}
    params = {k: v for k, v in params.items() if ALIASES.get(k, k) not in canonical}
    return Design.from_params(**params, **overrides)
