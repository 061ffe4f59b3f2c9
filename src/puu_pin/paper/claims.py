"""The workspace claims of the paper's Section 7 and Conclusions, beside what the exact model gives.

Layer: analysis, above kinematics (:mod:`puu_pin.kinematics.inverse` for the exact model,
:mod:`puu_pin.paper.equations` for
the paper's own eqs 1-3 as read). Nothing is fitted: each number is the model's at the stated
design and limits.

Claims (Fernandes & Selvakumar 2018): with the sliders limited to -50 .. +50 mm, alpha spans
-40 .. 60 deg (at beta = 0) and beta spans -75 .. 120 deg (at alpha = 0); the platform tilts at
most 45 deg about x and 52 deg about y; going from 50 to 100 mm legs lowers the maximum tilt by
9.7 % about x and by 99.7 % about y; the actuator positions against alpha and beta for several
initial angles (Fig. 5) decrease as the initial angle grows; legs 2 and 3 move together for a
tilt about y; leg 1 stays positive for a tilt about x.

Assumptions (each one changes the numbers, so each is a column):

- ``stroke, z0``: the paper's stated limit only (|d_i| <= 50 mm, legs reach their rails), at the
  home height z0 = L sin(theta0) = 65.78 mm; no U-joint limit (the paper states none) beyond
  the geometric one of a universal joint: its cross cannot bend 90 deg or more (there its two
  axes align and the joint locks), which :mod:`puu_pin.kinematics.inverse` always enforces. That is what stops
  beta at +55.8 deg here (leg 1's distal cross), reported as "U-joint limit exceeded".
- ``stroke+U, z0``: plus the U-joint limits of the design (default +-45 deg on every revolute
  about its home angle; an assumption of this project, the paper gives no value).
- ``stroke, any z`` and ``stroke+U, any z``: the best over all platform heights.
- ``paper eqs, z0``: the paper's own eqs 1-3 as read (:func:`puu_pin.paper.equations.ik_reading`, no
  parasitic motion) with the stroke limit, to separate what the equations give from what the
  text claims.

Ranges are the connected interval of the angle around 0 (the other angle 0) where every leg
closes within the limits; its ends are found on a 0.5 deg scan and refined by bisection to
1e-9 deg; "any z" scans 61 heights over z0 +- 1.05 stroke, then 41 around the best one.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from puu_pin.design import Design
from puu_pin.kinematics import inverse as ik
from puu_pin.paper import equations as paper_eqs

PAPER = {
    "alpha_range_deg": (-40.0, 60.0),
    "beta_range_deg": (-75.0, 120.0),
    "max_tilt_x_deg": 45.0,
    "max_tilt_y_deg": 52.0,
    "leg_50_100_tilt_x_pct": -9.7,
    "leg_50_100_tilt_y_pct": -99.7,
    "theta0_tilt_x_trend": "decreases as theta0 grows",
    "theta0_tilt_y_trend": "increases as theta0 grows",
}
"""The paper's numbers (Section 7 and Conclusions), and its statements on the initial angle."""

LEG_STUDY_M = (0.05, 0.10)
"""The leg lengths L [m] of the paper's leg-length study (50 -> 100 mm)."""

THETA0_STUDY_DEG = (60.0, 65.0, 70.0, 75.0, 80.0)
"""The initial angles theta0 [deg] of the paper's initial-angle study (Fig. 5)."""

ASSUMPTIONS = {
    "stroke, z0": {"u_joints": False, "z": "home", "model": "exact"},
    "stroke+U, z0": {"u_joints": True, "z": "home", "model": "exact"},
    "stroke, any z": {"u_joints": False, "z": "any", "model": "exact"},
    "stroke+U, any z": {"u_joints": True, "z": "any", "model": "exact"},
    "paper eqs, z0": {"u_joints": False, "z": "home", "model": "paper"},
}
"""Columns of the tables: the limits and model each one uses (see the module doc)."""

SCAN_DEG = 0.5
"""Angle step of the coarse scan [deg]."""

SPAN_DEG = 179.0
"""Scanned angles: -SPAN .. +SPAN [deg] (the home assembly branch needs |alpha|, |beta| < 180)."""

Z_LEVELS = 61
"""Heights scanned for the "any z" columns."""

NO_LIMIT = math.pi - 1e-9
"""A U-joint limit that never binds (the design's limits must stay below pi)."""


def unlimited(design: Design) -> Design:
    """The design with U-joint limits that never bind (stroke, reach and the 90 deg bend only)."""
    return design.replace(proximal_u_limit=NO_LIMIT, distal_u_limit=NO_LIMIT)


def _feasible(
    design: Design, axis: str, angle: np.ndarray, z: np.ndarray, model: str
) -> tuple[np.ndarray, np.ndarray]:
    """Feasibility (N,) of poses (angle about ``axis``, the other angle 0, height z) and reasons."""
    zero = np.zeros_like(angle)
    alpha, beta = (angle, zero) if axis == "alpha" else (zero, angle)
    if model == "exact":
        result = ik.solve(design, check_limits=True, alpha=alpha, beta=beta, z=z)
        return result.ok, result.reason.astype(int) * 10 + np.maximum(result.leg, -1).astype(int) + 1
    with np.errstate(invalid="ignore"):
        d = paper_eqs.ik_reading(alpha, beta, z, r=design.r, R=design.R, L=design.leg_length)
    ok = np.all(np.isfinite(d), axis=-1) & np.all(
        np.abs(np.nan_to_num(d, nan=np.inf)) <= design.stroke, axis=-1
    )
    reason = np.where(~np.all(np.isfinite(d), axis=-1), ik.REACH * 10, np.where(ok, 0, ik.STROKE * 10))
    return ok, reason


def _reason_text(code: int) -> str:
    reason, leg = divmod(int(code), 10)
    text = ik.REASONS[reason]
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
        return math.degrees(self.low), math.degrees(self.high)


def _ends_at(design: Design, axis: str, z: np.ndarray, model: str) -> tuple[np.ndarray, np.ndarray]:
    """Coarse-then-bisected ends (lo, hi) [rad] of the interval around 0 at each height z (M,)."""
    step = math.radians(SCAN_DEG)
    grid = np.arange(-SPAN_DEG, SPAN_DEG + SCAN_DEG / 2, SCAN_DEG)
    grid_rad = np.radians(grid)
    centre = int(np.argmin(np.abs(grid)))
    A, Z = np.meshgrid(grid_rad, z, indexing="xy")  # (M, K)
    ok, _ = _feasible(design, axis, A.ravel(), Z.ravel(), model)
    ok = ok.reshape(A.shape)
    lo = np.full(len(z), np.nan)
    hi = np.full(len(z), np.nan)
    rows = np.flatnonzero(ok[:, centre])
    if rows.size == 0:
        return lo, hi
    sub = ok[rows]
    # First failure to the right and to the left of the centre.
    right = sub[:, centre:]
    r_fail = np.where(right.all(axis=1), right.shape[1], np.argmin(right, axis=1))
    left = sub[:, : centre + 1][:, ::-1]
    l_fail = np.where(left.all(axis=1), left.shape[1], np.argmin(left, axis=1))
    for sign, fail, out in ((1.0, r_fail, hi), (-1.0, l_fail, lo)):
        good = grid_rad[centre] + sign * (fail - 1) * step
        bad = good + sign * step
        open_end = fail >= (right.shape[1] if sign > 0 else left.shape[1])
        zr = z[rows]
        for _ in range(32):  # 0.5 deg / 2^32: about 1e-10 deg
            mid = 0.5 * (good + bad)
            feasible, _ = _feasible(design, axis, mid, zr, model)
            good = np.where(feasible, mid, good)
            bad = np.where(feasible, bad, mid)
        out[rows] = np.where(open_end, sign * math.radians(SPAN_DEG), good)
    return lo, hi


def angle_range(design: Design, axis: str, z: str | float = "home", model: str = "exact") -> Interval:
    """The range of alpha (``axis="alpha"``, beta = 0) or beta (alpha = 0) around 0.

    Args:
        design: The design, with the limits to apply (see :func:`unlimited`).
        axis: ``"alpha"`` or ``"beta"``.
        z: ``"home"`` (z0), ``"any"`` (best over all heights) or a height [m].
        model: ``"exact"`` (:mod:`puu_pin.kinematics.inverse`) or ``"paper"`` (eqs 1-3 as read, stroke only).
    """
    if axis not in ("alpha", "beta"):
        raise ValueError(f"axis must be 'alpha' or 'beta'; got {axis!r}")
    if model not in ("exact", "paper"):
        raise ValueError(f"model must be 'exact' or 'paper'; got {model!r}")
    if design.mobility != "2R1T":
        raise ValueError(f"tilt ranges need mobility '2R1T'; this design is {design.mobility!r}")
    z0 = design.home_height
    if z == "home":
        levels = np.array([z0])
    elif z == "any":
        levels = np.linspace(z0 - 1.05 * design.stroke, z0 + 1.05 * design.stroke, Z_LEVELS)
    else:
        levels = np.array([float(z)])
    lo, hi = _ends_at(design, axis, levels, model)
    if np.all(np.isnan(hi)):
        return Interval(math.nan, math.nan, math.nan, math.nan, "0 is not feasible", "0 is not feasible")
    ends = []
    for values, pick in ((lo, np.nanargmin), (hi, np.nanargmax)):
        k = int(pick(values))
        if z == "any" and len(levels) > 1:
            # Refine the height around the best level.
            spacing = levels[1] - levels[0]
            fine = np.linspace(levels[k] - spacing, levels[k] + spacing, 41)
            f_lo, f_hi = _ends_at(design, axis, fine, model)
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


def _design_for(design: Design, assumption: str) -> Design:
    return design if ASSUMPTIONS[assumption]["u_joints"] else unlimited(design)


def ranges(design: Design) -> dict[str, dict[str, Interval]]:
    """The alpha and beta ranges under every assumption: ``{assumption: {"alpha": .., "beta": ..}}``."""
    out = {}
    for name, spec in ASSUMPTIONS.items():
        d = _design_for(design, name)
        out[name] = {axis: angle_range(d, axis, spec["z"], spec["model"]) for axis in ("alpha", "beta")}
    return out


def max_tilt(design: Design, u_joints: bool) -> dict[str, float]:
    """Largest tilt [deg] about x and about y over all heights, each with the other angle 0.

    Returns ``{"x_deg", "y_deg", "x_range_deg", "y_range_deg"}``; the maximum tilt is the larger
    magnitude of the two ends.
    """
    d = design if u_joints else unlimited(design)
    a = angle_range(d, "alpha", "any")
    b = angle_range(d, "beta", "any")
    return {
        "x_deg": max(abs(v) for v in a.degrees()),
        "y_deg": max(abs(v) for v in b.degrees()),
        "x_range_deg": a.degrees(),
        "y_range_deg": b.degrees(),
    }


def actuator_curves(
    design: Design, axis: str, angles_deg: np.ndarray, theta0s_deg: tuple[float, ...] = (60, 65, 70, 75, 80)
) -> dict[float, np.ndarray]:
    """Actuator positions d (K, 3) [m] against alpha (beta = 0) or beta (alpha = 0) at z0.

    One array per initial angle theta0 (R = r + L cos theta0 and z0 = L sin theta0 follow it);
    no limits are applied (the paper's Fig. 5 axes); NaN where a leg cannot reach.
    """
    out = {}
    angles = np.radians(np.asarray(angles_deg, dtype=float))
    for theta in theta0s_deg:
        d = design.replace(theta0=math.radians(theta))
        zero = np.zeros_like(angles)
        alpha, beta = (angles, zero) if axis == "alpha" else (zero, angles)
        out[float(theta)] = ik.solve(d, check_limits=False, alpha=alpha, beta=beta, z=d.home_height).d
    return out


@dataclass
class Row:
    """One claim: the paper's value beside the model's under each assumption.

    Attributes:
        claim: What is claimed.
        unit: Unit of the numbers.
        paper: The paper's value (a number, a pair or text).
        model: Value per assumption (column name -> value).
        note: What limits it, or how to read it.
    """

    claim: str
    unit: str
    paper: Any
    model: dict[str, Any] = field(default_factory=dict)
    note: str = ""


def _fmt(value: Any) -> str:
    if isinstance(value, tuple):
        return "(" + ", ".join(_fmt(v) for v in value) + ")"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.1f}"
    return str(value)


def claims(design: Design | None = None) -> list[Row]:
    """Every Section 7 / Conclusions claim beside the exact model (default design: the paper's)."""
    base = design or Design()
    rows: list[Row] = []
    rng = ranges(base)
    for axis, key, about in (("alpha", "alpha_range_deg", "x"), ("beta", "beta_range_deg", "y")):
        other = "beta" if axis == "alpha" else "alpha"
        values = {name: tuple(round(v, 2) for v in r[axis].degrees()) for name, r in rng.items()}
        stops = "; ".join(f"{name}: {r[axis].why_low} / {r[axis].why_high}" for name, r in rng.items())
        rows.append(
            Row(
                f"{axis} range at {other} = 0 (tilt about {about})",
                "deg",
                PAPER[key],
                values,
                f"what fails past the low / high end -- {stops}",
            )
        )
    for u, label in ((False, "stroke, any z"), (True, "stroke+U, any z")):
        tilt = max_tilt(base, u)
        rows.append(
            Row(
                f"max tilt about x ({label})",
                "deg",
                PAPER["max_tilt_x_deg"],
                {label: round(tilt["x_deg"], 2)},
                f"range {_fmt(tilt['x_range_deg'])} deg",
            )
        )
        rows.append(
            Row(
                f"max tilt about y ({label})",
                "deg",
                PAPER["max_tilt_y_deg"],
                {label: round(tilt["y_deg"], 2)},
                f"range {_fmt(tilt['y_range_deg'])} deg",
            )
        )
    rows += _leg_length_rows(base)
    rows += _initial_angle_rows(base)
    rows += _figure5_rows(base)
    return rows


def leg_length_variants(base: Design) -> dict[str, Callable[[float], Design]]:
    """The two readings of the paper's leg-length study: name -> (L [m] -> design).

    The paper does not say what else changes with L: either theta0 stays (and R = r + L cos
    theta0 grows with L), or the base radius R stays (and theta0 = acos((R - r) / L) follows).
    """
    return {
        f"theta0 = {math.degrees(base.theta0):.4g} deg, R = r + L cos theta0": lambda L: base.replace(
            leg_length=L
        ),
        f"R = {base.R * 1e3:.2f} mm fixed, theta0 derived": lambda L: Design.from_base_radius(
            base.R,
            **{
                k: v
                for k, v in base.replace(leg_length=L).to_dict().items()
                if k not in ("theta0", "base_radius")
            },
        ),
    }


def percent_change(before: float, after: float) -> float:
    """Change from ``before`` to ``after`` in percent of ``before``."""
    return 100.0 * (after - before) / before


def _leg_length_rows(base: Design) -> list[Row]:
    rows = []
    for variant, build in leg_length_variants(base).items():
        for u in (False, True):
            t50, t100 = max_tilt(build(LEG_STUDY_M[0]), u), max_tilt(build(LEG_STUDY_M[1]), u)
            label = "stroke+U, any z" if u else "stroke, any z"
            for about, key, pkey in (
                ("x", "x_deg", "leg_50_100_tilt_x_pct"),
                ("y", "y_deg", "leg_50_100_tilt_y_pct"),
            ):
                change = percent_change(t50[key], t100[key])
                rows.append(
                    Row(
                        f"max tilt about {about}, L 50 -> 100 mm ({variant})",
                        "%",
                        PAPER[pkey],
                        {label: round(change, 2)},
                        f"{t50[key]:.2f} -> {t100[key]:.2f} deg",
                    )
                )
    return rows


def _initial_angle_rows(base: Design) -> list[Row]:
    rows = []
    thetas = THETA0_STUDY_DEG
    for u in (False, True):
        label = "stroke+U, any z" if u else "stroke, any z"
        tilts = [max_tilt(base.replace(theta0=math.radians(t)), u) for t in thetas]
        xs = tuple(round(t["x_deg"], 1) for t in tilts)
        ys = tuple(round(t["y_deg"], 1) for t in tilts)
        rows.append(
            Row(
                f"max tilt about x vs theta0 = {thetas} deg",
                "deg",
                PAPER["theta0_tilt_x_trend"],
                {label: xs},
                trend(xs),
            )
        )
        rows.append(
            Row(
                f"max tilt about y vs theta0 = {thetas} deg",
                "deg",
                PAPER["theta0_tilt_y_trend"],
                {label: ys},
                trend(ys),
            )
        )
    return rows


def trend(values: tuple[float, ...]) -> str:
    """``"increases"``, ``"decreases"``, ``"constant"`` or ``"not monotonic"`` along ``values``."""
    diffs = np.diff(values)
    if np.all(diffs > 0):
        return "increases"
    if np.all(diffs < 0):
        return "decreases"
    if np.all(diffs == 0):
        return "constant"
    return "not monotonic"


def _figure5_rows(base: Design) -> list[Row]:
    rows = []
    alphas = np.array([-40.0, -20.0, 0.0, 20.0, 40.0, 60.0])
    curves = actuator_curves(base, "alpha", alphas)
    for theta, d in curves.items():
        text = ", ".join(
            f"{a:+.0f}: ({', '.join('nan' if np.isnan(x) else f'{1e3 * x:+.1f}' for x in row)})"
            for a, row in zip(alphas, d, strict=True)
        )
        rows.append(
            Row(
                f"Fig 5a: d1, d2, d3 [mm] vs alpha [deg], beta = 0, z0, theta0 = {theta:.0f} deg",
                "mm",
                "curves only",
                {"exact, no limits": text},
            )
        )
    betas = np.array([-75.0, -40.0, 0.0, 40.0, 80.0, 120.0])
    for theta, d in actuator_curves(base, "beta", betas).items():
        text = ", ".join(
            f"{b:+.0f}: ({', '.join('nan' if np.isnan(x) else f'{1e3 * x:+.1f}' for x in row)})"
            for b, row in zip(betas, d, strict=True)
        )
        rows.append(
            Row(
                f"Fig 5b: d1, d2, d3 [mm] vs beta [deg], alpha = 0, z0, theta0 = {theta:.0f} deg",
                "mm",
                "curves only",
                {"exact, no limits": text},
            )
        )
    # The qualitative statements of Section 3 and 7.
    fine = np.linspace(-40.0, 40.0, 81)
    d_beta = actuator_curves(base, "beta", fine, (math.degrees(base.theta0),))[math.degrees(base.theta0)]
    same = np.nanmax(np.abs(d_beta[:, 1] - d_beta[:, 2]))
    rows.append(
        Row(
            "tilt about y: legs 2 and 3 at the same position",
            "mm",
            "yes",
            {"exact, no limits": f"max |d2 - d3| = {1e3 * same:.2e} mm over beta in -40..40 deg"},
        )
    )
    d_alpha = actuator_curves(base, "alpha", fine, (math.degrees(base.theta0),))[math.degrees(base.theta0)]
    rows.append(
        Row(
            "tilt about x: leg 1 stays positive, legs 2 and 3 change sign",
            "mm",
            "yes",
            {
                "exact, no limits": f"d1 in [{1e3 * np.nanmin(d_alpha[:, 0]):+.2f}, "
                f"{1e3 * np.nanmax(d_alpha[:, 0]):+.2f}] mm; d2 in [{1e3 * np.nanmin(d_alpha[:, 1]):+.1f}, "
                f"{1e3 * np.nanmax(d_alpha[:, 1]):+.1f}] mm over alpha in -40..40 deg"
            },
        )
    )
    at20 = actuator_curves(base, "alpha", np.array([20.0]))
    d2 = tuple(round(1e3 * float(v[0, 1]), 2) for v in at20.values())
    rows.append(
        Row(
            "d2 at alpha = 20 deg vs theta0 = (60, 65, 70, 75, 80) deg",
            "mm",
            "decreases as theta0 grows",
            {"exact, no limits": d2},
            trend(d2),
        )
    )
    return rows


def format_claims(rows: list[Row]) -> str:
    """The rows as plain text, one block per claim (units in the headers)."""
    lines = []
    for row in rows:
        lines.append(f"{row.claim} [{row.unit}]")
        lines.append(f"    paper: {_fmt(row.paper)}")
        for name, value in row.model.items():
            lines.append(f"    model ({name}): {_fmt(value)}")
        if row.note:
            lines.append(f"    note: {row.note}")
    return "\n".join(lines)


def as_dicts(rows: list[Row]) -> list[dict[str, Any]]:
    """The rows as JSON-able dictionaries."""
    return [
        {"claim": r.claim, "unit": r.unit, "paper": r.paper, "model": r.model, "note": r.note} for r in rows
    ]


__all__ = [
    "ASSUMPTIONS",
    "LEG_STUDY_M",
    "PAPER",
    "THETA0_STUDY_DEG",
    "Interval",
    "Row",
    "actuator_curves",
    "angle_range",
    "as_dicts",
    "claims",
    "format_claims",
    "leg_length_variants",
    "max_tilt",
    "percent_change",
    "ranges",
    "trend",
    "unlimited",
]
