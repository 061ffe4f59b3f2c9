"""The independent coordinates of a pose given as keywords: names checked, broadcast, finite.

``alpha=, beta=, z=`` (2R1T, rad and m) or ``x=, y=, z=`` (3T, m), as :attr:`Design.coordinates`
names them. The IK, the platform pose and the velocity maps of :class:`~puu_pin.Robot` all read
their keyword coordinates through :func:`coordinate_arrays`.
"""

from __future__ import annotations

import math

import numpy as np

from puu_pin.design import Design


def coordinate_arrays(design: Design, coords: dict[str, object]) -> list[np.ndarray]:
    """The three coordinates in the design's order, broadcast to one shape, float and finite.

    Raises:
        ValueError: Unknown or missing coordinate names, or a NaN or infinite value (naming the
            coordinate and its flat index).
    """
    names = design.coordinates
    unknown = set(coords) - set(names)
    missing = [n for n in names if n not in coords]
    if unknown or missing:
        raise ValueError(
            f"a {design.mobility} robot takes the coordinates {', '.join(names)} as keywords; "
            f"unknown: {sorted(unknown) or 'none'}, missing: {missing or 'none'}"
        )
    arrays = np.broadcast_arrays(*(np.asarray(coords[n], dtype=float) for n in names))
    for name, a in zip(names, arrays, strict=True):
        if not np.all(np.isfinite(a)):
            bad = np.flatnonzero(~np.isfinite(a.ravel()))[0]
            raise ValueError(
                f"coordinate {name!r} must be finite; got {a.ravel()[bad]!r} at flat index {bad}"
            )
    return arrays


def scalar_coordinates(design: Design, coords: dict[str, object]) -> tuple[float, float, float] | None:
    """The coordinates as three finite floats when all are scalars, else None (batch path)."""
    names = design.coordinates
    if len(coords) != 3:
        return None
    try:
        values = tuple(float(coords[n]) for n in names if np.ndim(coords[n]) == 0)
    except (KeyError, TypeError, ValueError):
        return None
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        return None
    return values  # type: ignore[return-value]
