"""The designs of a sweep: parameter dictionaries over a fixed base design, and their checks.

:func:`grid` (every combination of :func:`axis_values`), :func:`latin_hypercube` and
:func:`random_designs` (samples within :func:`check_bounds` ranges) build the list;
:func:`check_designs` turns any list, also one written by hand, into the canonical JSON-able form a
sweep stores and hashes.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from puu_pin.design import PARAMETERS, Design, canonical_name, check_value
from puu_pin.exceptions import DesignError, SweepError


def axis_values(
    name: str, low: float, high: float, count: int | None = None, step: float | None = None
) -> list[float]:
    """Evenly spaced values of one parameter from ``low`` to ``high`` (both included, SI).

    Give exactly one of ``count`` (number of values) and ``step`` (spacing, which must divide
    ``high - low``).

    Raises:
        DesignError: For an unknown parameter or an endpoint outside the parameter's range.
        SweepError: For an empty range (low > high, or low == high with more than one value),
            a count below 1, or a step that is not positive or does not divide the range.
    """
    canonical = canonical_name(name)
    if canonical == "mobility":
        raise SweepError("mobility is categorical: list its values (mobility=2R1T,3T), not a range")
    lo, hi = check_value(name, low), check_value(name, high)
    unit = PARAMETERS[canonical].unit
    if (count is None) == (step is None):
        raise SweepError(f"{name}: give exactly one of a count and a step")
    if lo > hi:
        raise SweepError(f"{name}: empty range {lo:g} .. {hi:g} {unit} (the low end is above the high end)")
    if step is not None:
        if not (math.isfinite(step) and step > 0):
            raise SweepError(f"{name}: the step must be a positive number; got {step!r} {unit}")
        ratio = (hi - lo) / step
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise SweepError(
                f"{name}: the step {step:g} {unit} does not divide the range {lo:g} .. {hi:g} {unit} "
                f"({ratio:.6g} steps); choose a step that does, or give a count"
            )
        count = round(ratio) + 1
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise SweepError(f"{name}: the number of values must be a positive integer; got {count!r}")
    if lo == hi and count > 1:
        raise SweepError(f"{name}: empty range {lo:g} .. {hi:g} {unit} for {count} values")
    return [float(v) for v in np.linspace(lo, hi, int(count))]


def grid(axes: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """Every combination of the given parameter values (the last axis varies fastest).

    Args:
        axes: Parameter name (aliases accepted) -> values (SI; ``mobility`` takes its layout
            names), e.g. ``{"leg_length": axis_values("L", 0.05, 0.1, 11), "mobility":
            ["2R1T", "3T"]}``.

    Returns:
        One parameter dictionary per design, canonical names.

    Raises:
        DesignError: For an unknown parameter or a value outside its range.
        SweepError: For no axes, an empty axis or a parameter given twice.
    """
    if not axes:
        raise SweepError("grid needs at least one parameter axis")
    names: list[str] = []
    columns: list[list[Any]] = []
    for name, values in axes.items():
        canonical = canonical_name(name)
        if canonical in names:
            raise SweepError(f"grid: parameter {canonical!r} given twice")
        values = [values] if isinstance(values, (str, int, float)) else list(values)
        if not values:
            raise SweepError(f"grid: the axis {name!r} has no values")
        names.append(canonical)
        columns.append([check_value(name, v) for v in values])
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]


def check_bounds(name: str, bound: Any) -> tuple[float, float]:
    """A parameter's ``(low, high)`` range (SI), both ends in its range spec and low < high.

    Raises:
        DesignError: For an unknown parameter or an end outside its range.
        SweepError: For something that is not a pair, or an empty range.
    """
    try:
        lo, hi = bound
    except (TypeError, ValueError):
        raise SweepError(f"{name}: bounds must be a (low, high) pair; got {bound!r}") from None
    lo, hi = check_value(name, lo), check_value(name, hi)
    if not lo < hi:
        raise SweepError(f"{name}: empty range {lo:g} .. {hi:g} {PARAMETERS[canonical_name(name)].unit}")
    return lo, hi


def _unit_sample(
    bounds: Mapping[str, Any], n: int, seed: int, unit: Callable[[int], np.ndarray]
) -> list[dict[str, Any]]:
    if not bounds:
        raise SweepError("no parameter bounds given")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise SweepError(f"the number of designs must be a positive integer; got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise SweepError(f"seed must be an integer (the sample is reproducible from it); got {seed!r}")
    names, makers = [], []
    for name, bound in bounds.items():
        canonical = canonical_name(name)
        if canonical in names:
            raise SweepError(f"parameter {canonical!r} given twice")
        names.append(canonical)
        if canonical == "mobility":
            cats = [check_value(name, v) for v in ([bound] if isinstance(bound, str) else bound)]
            if not cats:
                raise SweepError("mobility: give at least one layout")
            makers.append(lambda u, cats=cats: cats[min(int(u * len(cats)), len(cats) - 1)])
            continue
        lo, hi = check_bounds(name, bound)
        makers.append(lambda u, lo=lo, hi=hi: float(lo + u * (hi - lo)))
    sample = unit(len(names))
    return [{k: make(u) for k, make, u in zip(names, makers, row, strict=True)} for row in sample]


def latin_hypercube(bounds: Mapping[str, Any], n: int, seed: int = 0) -> list[dict[str, Any]]:
    """A Latin-hypercube sample of ``n`` designs (:class:`scipy.stats.qmc.LatinHypercube`).

    Args:
        bounds: Parameter name -> ``(low, high)`` (SI), or for ``mobility`` a list of layouts
            (each stratum of its unit column maps to one layout).
        n: Number of designs.
        seed: Seed of the sample.

    Raises:
        DesignError: For an unknown parameter or a bound outside its range.
        SweepError: For an empty range, no bounds or a bad n or seed.
    """
    from scipy.stats import qmc  # scipy.stats adds 0.3 s to importing the studies; only this needs it

    return _unit_sample(bounds, n, seed, lambda d: qmc.LatinHypercube(d=d, rng=int(seed)).random(n))


def random_designs(bounds: Mapping[str, Any], n: int, seed: int = 0) -> list[dict[str, Any]]:
    """``n`` designs uniformly at random within ``bounds`` (see :func:`latin_hypercube`)."""
    return _unit_sample(bounds, n, seed, lambda d: np.random.default_rng(int(seed)).random((n, d)))


def check_designs(designs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The designs with canonical parameter names and JSON-able SI values (numbers as floats).

    Raises:
        SweepError: For something that is not a list of parameter dictionaries, or an empty list.
        DesignError: For an unknown parameter name, or one given twice (under two aliases).
    """
    if isinstance(designs, Mapping) or isinstance(designs, (str, bytes)):
        raise SweepError("designs must be a list of parameter dictionaries (see puu_pin.studies.grid)")
    out = []
    for k, params in enumerate(designs):
        if not isinstance(params, Mapping):
            raise SweepError(f"designs[{k}] must be a parameter dictionary; got {params!r}")
        clean = {}
        for name, value in params.items():
            canonical = canonical_name(name)
            if canonical in clean:
                raise DesignError(name, value, f"given once (it duplicates {canonical!r})")
            # JSON-able SI values: numbers as floats, mobility as its name.
            number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
            clean[canonical] = float(value) if number else value
        out.append(clean)
    if not out:
        raise SweepError("designs is empty: give at least one design (see puu_pin.studies.grid)")
    return out


def base_design(base: Design | Mapping[str, Any] | None) -> Design:
    """The fixed design a sweep's parameters change: ``base``, or built from parameters.

    None is the paper's design.

    Raises:
        DesignError: For an unknown parameter or an invalid value.
    """
    if base is None:
        return Design()
    if isinstance(base, Design):
        return base
    return Design.from_params(**dict(base))


def parameter_names(designs: Sequence[Mapping[str, Any]]) -> list[str]:
    """The parameters the designs vary, in order of first appearance (a table's parameter columns)."""
    return list(dict.fromkeys(k for p in designs for k in p))
