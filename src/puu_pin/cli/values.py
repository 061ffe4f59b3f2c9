"""Values typed on the ``puu-pin`` command line, to SI: the unit suffixes mm and deg, lists and poses.

The one table of unit suffixes (:data:`UNITS`) and the one suffix parser (:func:`split_unit`)
serve the design parameters (``--set r=50mm``), the sweep ranges, the bone pose and the
comma-separated lists of points and ranges.
"""

from __future__ import annotations

import math
from typing import Any

from puu_pin.design import ALIASES, PARAMETERS
from puu_pin.exceptions import DesignError

UNITS: dict[str, tuple[str, float]] = {"mm": ("m", 1e-3), "deg": ("rad", math.pi / 180.0)}
"""Unit suffix -> (SI unit it converts to, factor to SI)."""


def split_unit(text: str) -> tuple[str, str | None]:
    """Split a unit suffix of :data:`UNITS` off a number: ``'50mm'`` -> ``('50', 'mm')``.

    Returns:
        The number's text (stripped) and the suffix, or ``(text, None)`` without a suffix.
    """
    for suffix in UNITS:
        if text.endswith(suffix):
            return text[: -len(suffix)].strip(), suffix
    return text, None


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
    number, suffix = split_unit(text)
    unit, factor = UNITS[suffix] if suffix else (spec.unit, 1.0)
    if unit != spec.unit:
        raise DesignError(name, text, f"{spec.describe()}; the suffix {suffix} applies to {unit} only")
    try:
        value = float(number)
    except ValueError:
        raise DesignError(name, text, f"{spec.describe()} (SI, or with suffix mm / deg)") from None
    return value * factor


def parse_triplet(text: str, name: str, unit: str = "mm", count: int = 3) -> list[float]:
    """Comma-separated numbers in ``unit`` (mm or deg, no suffix on the numbers) to SI.

    Raises:
        ValueError: Naming the option when the text is not ``count`` finite numbers.
    """
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [float(p) * UNITS[unit][1] for p in parts]
    except ValueError:
        raise ValueError(f"{name} {text!r}: expected {count} comma-separated numbers in {unit}") from None
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{name} {text!r}: expected {count} finite comma-separated numbers in {unit}")
    return values


def parse_pose(text: str) -> list[float]:
    """``x,y,z,roll,pitch,yaw``, SI or per-value suffix mm / deg, to SI (m, rad).

    Raises:
        ValueError: For another count of values, a non-finite number or a suffix on the wrong value.
    """
    out = []
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 6:
        raise ValueError(f"--bone-pose {text!r}: expected 6 comma-separated values x,y,z,roll,pitch,yaw")
    for k, part in enumerate(parts):
        number, suffix = split_unit(part)
        unit, factor = UNITS[suffix] if suffix else (None, 1.0)
        if unit is not None and unit != ("m" if k < 3 else "rad"):
            raise ValueError(f"--bone-pose {text!r}: mm applies to x, y, z and deg to the angles")
        try:
            value = float(number)
        except ValueError:
            raise ValueError(f"--bone-pose {text!r}: {part!r} is not a number") from None
        if not math.isfinite(value):
            raise ValueError(f"--bone-pose {text!r}: {part!r} is not finite")
        out.append(value * factor)
    return out


def parse_counts(text: str, name: str) -> tuple[int, int, int]:
    """``N0,N1,N2``: points per coordinate of a grid (their range is checked by the caller).

    Raises:
        ValueError: Naming the option when the text is not three integers.
    """
    try:
        counts = tuple(int(p.strip()) for p in str(text).split(","))
    except ValueError:
        raise ValueError(f"{name} {text!r}: expected three integers N0,N1,N2") from None
    if len(counts) != 3:
        raise ValueError(f"{name} {text!r}: expected three integers N0,N1,N2")
    return counts  # type: ignore[return-value]
