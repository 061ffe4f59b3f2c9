"""The tilt ranges of a design: the connected range of alpha (beta = 0) or beta (alpha = 0) around 0.

A workspace measure of the closed-form kinematics (2R1T): the limits applied are the design's
(:func:`unlimited` lifts the U-joint limits, leaving the stroke, the reach and the geometric
limit of a universal joint, whose cross cannot bend 90 deg or more: there its two axes align and
the joint locks, which the exact IK (:func:`puu_pin.kinematics.solve`) always enforces). The
paper's claims about these ranges, and the assumptions they need, are
:mod:`puu_pin.paper.tilt_claims`; it also passes the paper's own equations as another ``model``
(a function giving the readings of a pose, checked against the stroke only).

A range is the connected interval of the angle around 0 (the other angle 0) where every leg
closes within the limits; its ends are found on a 0.5 deg scan (walked outward from 0 and
stopped at the first failure each side, which is what a full -179..179 deg scan gives) and
refined by 32 bisection steps, to 0.5 deg / 2^32 = 1.2e-10 deg, the search resolution; "any z"
scans 61 heights over z0 +- 1.05 stroke, then 41 around the best one. Nothing is fitted: each
number is the model's at the stated design and limits.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from puu_pin.design import Design
from puu_pin.kinematics.feasibility import feasible
from puu_pin.kinematics.inverse import solve
from puu_pin.kinematics.legs import REACH, REASONS, STROKE

Readings = Callable[[Design, np.ndarray, np.ndarray, np.ndarray], np.ndarray]
"""Another model's readings d (N, 3) [m] of poses (design, alpha, beta, z), NaN where it has none."""

SCAN_DEG = 0.5
"""Angle step of the coarse scan [deg]."""

SPAN_DEG = 179.0
"""Scanned angles: -SPAN .. +SPAN [deg] (the home assembly branch needs |alpha|, |beta| < 180)."""

SCAN_BLOCK = 24
"""Scan angles evaluated per height and side in one call of the outward scan."""

BISECTIONS = 32
"""Bisection steps from the 0.5 deg scan: 0.5 deg / 2^32, about 1.2e-10 deg, the search resolution."""

Z_LEVELS = 61
"""Heights scanned for the "any z" columns."""

NO_LIMIT = math.pi - 1e-9
"""A U-joint limit that never binds (the design's limits must stay below pi)."""


def unlimited(design: Design) -> Design:
    """The design with U-joint limits that never bind (stroke, reach and the 90 deg bend only)."""
    return design.replace(proximal_u_limit=NO_LIMIT, distal_u_limit=NO_LIMIT)


def _alpha_beta(axis: str | np.ndarray, angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(alpha, beta) of poses tilted by ``angle`` about ``axis``.

    ``axis`` is ``"alpha"``, ``"beta"``, or per pose a bool array (True: about x), so that the
    searches on both axes share their calls.
    """
    if isinstance(axis, str):
        zero = np.zeros_like(angle)
        return (angle, zero) if axis == "alpha" else (zero, angle)
    return np.where(axis, angle, 0.0), np.where(axis, 0.0, angle)


def _feasible(
    design: Design, axis: str, angle: np.ndarray, z: np.ndarray, model: str | Readings
) -> tuple[np.ndarray, np.ndarray]:
    """Feasibility (N,) of poses (angle about ``axis``, the other angle 0, height z) and reasons."""
    alpha, beta = _alpha_beta(axis, angle)
    if model == "exact":
        result = solve(design, check_limits=True, alpha=alpha, beta=beta, z=z)
        return result.ok, result.reason.astype(int) * 10 + np.maximum(result.leg, -1).astype(int) + 1
    with np.errstate(invalid="ignore"):
        d = model(design, alpha, beta, z)
    ok = np.all(np.isfinite(d), axis=-1) & np.all(
        np.abs(np.nan_to_num(d, nan=np.inf)) <= design.stroke, axis=-1
    )
    reason = np.where(~np.all(np.isfinite(d), axis=-1), REACH * 10, np.where(ok, 0, STROKE * 10))
    return ok, reason


def _ok(design: Design, axis: str, angle: np.ndarray, z: np.ndarray, model: str | Readings) -> np.ndarray:
    """Feasibility (N,) only, as ``_feasible(...)[0]``: the fast path of the scan and the bisection.

    The exact model goes through :func:`puu_pin.kinematics.feasible` (no failure reasons, no
    input parsing); the paper's equations are cheap already.
    """
    if model != "exact":
        return _feasible(design, axis, angle, z, model)[0]
    return feasible(design, *_alpha_beta(axis, angle), z)


def _reason_text(code: int) -> str:
    reason, leg = divmod(int(code), 10)
    text = REASONS[reason]
    return f"leg {leg}: {text}" if leg > 0 else text


@dataclass
class Interval:
    """The connected range of one angle around 0 [rad], with what stops it at each end.

    Attributes:
        low: Lower end [rad] (NaN when 0 itself is not feasible).
        high: Upper end [rad].
        z_low: Height where the lower end is reached [m].
        z_high: Height where the upper end is reached [m].
        why_low: What fails just past the lower end.
        why_high: What fails just past the upper end.
    """

    low: float
    high: float
    z_low: float
    z_high: float
    why_low: str
    why_high: str

    def degrees(self) -> tuple[float, float]:
        """(low, high) [deg]."""
        return math.degrees(self.low), math.degrees(self.high)


def _first_failures(
    design: Design,
    axis: str | np.ndarray,
    grid: np.ndarray,
    centre: int,
    z: np.ndarray,
    model: str | Readings,
) -> tuple[np.ndarray, np.ndarray]:
    """First infeasible scan angle to the right and to the left of ``grid[centre]``, per height z (M,).

    Each is counted in scan steps from the centre (0: the centre itself fails; the side's length,
    centre included, when nothing on it fails), as the first False of the full scan row would
    be. The scan walks outward in blocks of :data:`SCAN_BLOCK` angles and drops a height's side
    once it has failed, so the angles past the first failure (most of the +-179 deg) are never
    evaluated; the verdict of every evaluated angle is the full scan's.
    """
    m = z.size
    sign = np.repeat([1, -1], m)
    length = np.repeat([grid.size - centre, centre + 1], m)
    heights = np.concatenate([z, z])
    axes = axis if isinstance(axis, str) else np.concatenate([axis, axis])
    fail = length.copy()
    active = np.arange(2 * m)
    start = 0
    while active.size:
        steps = start + np.arange(SCAN_BLOCK)
        inside = steps[None, :] < length[active, None]
        cols = centre + sign[active, None] * np.minimum(steps[None, :], length[active, None] - 1)
        lanes = axes if isinstance(axes, str) else np.repeat(axes[active], SCAN_BLOCK)
        ok = _ok(design, lanes, grid[cols].ravel(), np.repeat(heights[active], SCAN_BLOCK), model)
        bad = ~ok.reshape(active.size, SCAN_BLOCK) & inside
        hit = bad.any(axis=1)
        fail[active[hit]] = start + np.argmax(bad[hit], axis=1)
        start += SCAN_BLOCK
        active = active[~hit & (start < length[active])]
    return fail[:m], fail[m:]


def _ends_at(
    design: Design, axis: str | np.ndarray, z: np.ndarray, model: str | Readings
) -> tuple[np.ndarray, np.ndarray]:
    """Coarse-then-bisected ends (lo, hi) [rad] of the interval around 0 at each height z (M,).

    ``axis`` is ``"alpha"``, ``"beta"`` or a bool array (M,) (True: alpha) to search both at once.
    """
    step = math.radians(SCAN_DEG)
    grid = np.arange(-SPAN_DEG, SPAN_DEG + SCAN_DEG / 2, SCAN_DEG)
    grid_rad = np.radians(grid)
    centre = int(np.argmin(np.abs(grid)))
    lo = np.full(len(z), np.nan)
    hi = np.full(len(z), np.nan)
    r_fail, l_fail = _first_failures(design, axis, grid_rad, centre, z, model)
    rows = np.flatnonzero(r_fail > 0)  # 0 itself feasible
    if rows.size == 0:
        return lo, hi
    r_fail, l_fail = r_fail[rows], l_fail[rows]
    right_len, left_len = grid.size - centre, centre + 1
    # Both ends at every height bisected together: one feasibility call per step on 2 M poses.
    sign = np.concatenate([np.ones(rows.size), -np.ones(rows.size)])
    fail = np.concatenate([r_fail, l_fail])
    open_end = fail >= np.concatenate([np.full(rows.size, right_len), np.full(rows.size, left_len)])
    good = grid_rad[centre] + sign * (fail - 1) * step
    bad = good + sign * step
    zr = np.concatenate([z[rows], z[rows]])
    lanes = axis if isinstance(axis, str) else np.concatenate([axis[rows], axis[rows]])
    for _ in range(BISECTIONS):
        mid = 0.5 * (good + bad)
        feasible_mid = _ok(design, lanes, mid, zr, model)
        good = np.where(feasible_mid, mid, good)
        bad = np.where(feasible_mid, bad, mid)
    ends = np.where(open_end, sign * math.radians(SPAN_DEG), good)
    hi[rows] = ends[: rows.size]
    lo[rows] = ends[rows.size :]
    return lo, hi


def angle_range(
    design: Design, axis: str, z: str | float = "home", model: str | Readings = "exact"
) -> Interval:
    """The range of alpha (``axis="alpha"``, beta = 0) or beta (alpha = 0) around 0.

    Args:
        design: The design, with the limits to apply (see :func:`unlimited`).
        axis: ``"alpha"`` or ``"beta"``.
        z: ``"home"`` (z0), ``"any"`` (best over all heights) or a height [m].
        model: ``"exact"`` (:func:`puu_pin.kinematics.solve`), or another model's
            :data:`Readings` (checked against the stroke only).
    """
    if axis not in ("alpha", "beta"):
        raise ValueError(f"axis must be 'alpha' or 'beta'; got {axis!r}")
    if model != "exact" and not callable(model):
        raise ValueError(f"model must be 'exact' or a function giving readings; got {model!r}")
    if design.mobility != "2R1T":
        raise ValueError(f"tilt ranges need mobility '2R1T'; this design is {design.mobility!r}")
    return _intervals(design, (axis,), z, model)[axis]


def _intervals(
    design: Design, axes: tuple[str, ...], z: str | float, model: str | Readings
) -> dict[str, Interval]:
    """:func:`angle_range` of each of ``axes``, with the searches of all axes in shared calls."""
    z0 = design.home_height
    if z == "home":
        levels = np.array([z0])
    elif z == "any":
        levels = np.linspace(z0 - 1.05 * design.stroke, z0 + 1.05 * design.stroke, Z_LEVELS)
    else:
        levels = np.array([float(z)])
    m = len(levels)
    flags = np.repeat([a == "alpha" for a in axes], m)
    lo_all, hi_all = _ends_at(design, flags, np.tile(levels, len(axes)), model)
    coarse = {a: (lo_all[i * m : (i + 1) * m], hi_all[i * m : (i + 1) * m]) for i, a in enumerate(axes)}
    # The levels to refine (the best one of each end), all in one search.
    spacing = levels[1] - levels[0] if m > 1 else 0.0
    jobs = []
    if z == "any" and m > 1:
        for a in axes:
            lo, hi = coarse[a]
            if not np.all(np.isnan(hi)):
                for k in dict.fromkeys((int(np.nanargmin(lo)), int(np.nanargmax(hi)))):
                    jobs.append((a, k))
    refined: dict[tuple[str, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    if jobs:
        fines = [np.linspace(levels[k] - spacing, levels[k] + spacing, 41) for _, k in jobs]
        job_flags = np.concatenate(
            [np.full(f.size, a == "alpha") for (a, _), f in zip(jobs, fines, strict=True)]
        )
        f_lo, f_hi = _ends_at(design, job_flags, np.concatenate(fines), model)
        for i, (job, fine) in enumerate(zip(jobs, fines, strict=True)):
            part = slice(41 * i, 41 * (i + 1))
            refined[job] = (fine, f_lo[part], f_hi[part])
    return {a: _interval(design, a, levels, *coarse[a], refined, model) for a in axes}


def _interval(
    design: Design,
    axis: str,
    levels: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    refined: dict[tuple[str, int], tuple[np.ndarray, np.ndarray, np.ndarray]],
    model: str | Readings,
) -> Interval:
    """The interval of ``axis`` from its coarse ends (lo, hi) per level and the refined levels."""
    if np.all(np.isnan(hi)):
        return Interval(math.nan, math.nan, math.nan, math.nan, "0 is not feasible", "0 is not feasible")
    ends = []
    for values, pick in ((lo, np.nanargmin), (hi, np.nanargmax)):
        k = int(pick(values))
        if (axis, k) in refined:
            fine, f_lo, f_hi = refined[(axis, k)]
            f_values = f_lo if pick is np.nanargmin else f_hi
            if np.any(np.isfinite(f_values)):
                j = int(pick(f_values))
                if (f_values[j] < values[k]) if pick is np.nanargmin else (f_values[j] > values[k]):
                    ends.append((float(f_values[j]), float(fine[j])))
                    continue
        ends.append((float(values[k]), float(levels[k])))
    (low, z_low), (high, z_high) = ends
    past = 1e-7
    _, why_lo = _feasible(design, axis, np.array([low - past]), np.array([z_low]), model)
    _, why_hi = _feasible(design, axis, np.array([high + past]), np.array([z_high]), model)
    return Interval(low, high, z_low, z_high, _reason_text(why_lo[0]), _reason_text(why_hi[0]))


TILT_CACHE_SIZE = 128
"""Designs whose :func:`max_tilt` is kept (least recent out): a study asks for 30 designs 54 times."""


def max_tilt(design: Design, u_joints: bool) -> dict[str, float]:
    """Largest tilt [deg] about x and about y over all heights, each with the other angle 0.

    Returns ``{"x_deg", "y_deg", "x_range_deg", "y_range_deg"}``; the maximum tilt is the larger
    magnitude of the two ends. Computed once a (design, ``u_joints``) and kept (the claims
    section's designs are among the paper studies' sweep's); each call gets its own dict.
    """
    # The design's repr besides the design: equal designs hash alike, and its repr tells apart
    # what == does not (0.0 and -0.0), so a hit is a design with the very same numbers.
    return dict(_max_tilt_cached(design, bool(u_joints), repr(design)))


@functools.lru_cache(maxsize=TILT_CACHE_SIZE)
def _max_tilt_cached(design: Design, u_joints: bool, _text: str) -> dict[str, float]:
    return _max_tilt(design, u_joints)


def _max_tilt(design: Design, u_joints: bool) -> dict[str, float]:
    """:func:`max_tilt` computed (the cache's route, and its reference in the tests)."""
    d = design if u_joints else unlimited(design)
    a, b = _intervals(d, ("alpha", "beta"), "any", "exact").values()
    return {
        "x_deg": max(abs(v) for v in a.degrees()),
        "y_deg": max(abs(v) for v in b.degrees()),
        "x_range_deg": a.degrees(),
        "y_range_deg": b.degrees(),
    }
