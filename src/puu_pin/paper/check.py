"""The paper's kinematic equations, printed and read, measured against the exact model.

Layer: analysis, above kinematics (:mod:`puu_pin.paper.equations`, :mod:`puu_pin.kinematics.inverse`,
:mod:`puu_pin.kinematics.jacobians`, :mod:`puu_pin.kinematics.tool`);
the CLI (:mod:`puu_pin.cli.paper_check`) sits on top.

A *check* is a function ``(context) -> list[CheckResult]`` of a :class:`Context` (design,
grid, limits); :data:`CHECKS` lists them in
report order and :func:`register_check` appends one (the dynamics section, eqs 11-13, is meant
to be added that way from :mod:`puu_pin.paper.dynamics`). Each result holds, for one variant
(``printed``, ``reading`` ...) of one equation group, the poses it was evaluated at and signed
errors (variant minus exact) in columns whose names carry their unit: ``err_d1_mm``,
``err_alpha_deg``, ``relerr_J`` (dimensionless). Nothing is fitted or tuned: the numbers are
those of the formulas at the design's values.

The reference is the exact model: :func:`puu_pin.kinematics.inverse.ik` (closed form with the parasitic x, y,
gamma), :func:`puu_pin.kinematics.jacobians.velocity_maps` (A = diag(l_iz), B_ij = l_i . da_i/dv_j, the
paper's normalisation of eq 10) and :func:`puu_pin.kinematics.tool.tool_pose` (tip of the hanging drill).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from puu_pin.design import Design
from puu_pin.kinematics import full_pose, ik, tool_pose, velocity_maps
from puu_pin.paper import equations as paper

KEY_COLUMNS = ("check", "equations", "variant", "alpha_deg", "beta_deg", "z_mm")
"""Leading CSV columns: what was checked, and the platform pose (alpha, beta [deg], z of O' [mm])."""

UNITS = {"mm": "mm", "deg": "deg", "N": "N", "Nm": "N m", "W": "W"}
"""Unit suffixes an error column may end with (``err_<quantity>_<unit>``), and their label."""


def column_unit(column: str) -> str:
    """Unit label of an error column: ``err_d1_mm`` -> ``mm``; ``relerr_*`` -> ``1`` (relative)."""
    if column.startswith("relerr_"):
        return "1"
    suffix = column.rsplit("_", 1)[-1]
    return UNITS.get(suffix, "?")


def column_quantity(column: str) -> str:
    """Quantity of an error column: ``err_d1_mm`` -> ``d1``; ``relerr_det_A`` -> ``det_A``."""
    if column.startswith("relerr_"):
        return column[len("relerr_") :]
    body = column[len("err_") :] if column.startswith("err_") else column
    return body.rsplit("_", 1)[0] if column_unit(column) != "?" else body


@dataclass(frozen=True)
class Grid:
    """Platform poses (alpha, beta, z) of the check, flattened (N,), SI.

    Attributes:
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        z: Height of O' [m].
        angles: The distinct angle values [rad] (used for the one-angle checks of eqs 7, 8).
        heights: The distinct heights [m] (used for eq 9).
    """

    alpha: np.ndarray
    beta: np.ndarray
    z: np.ndarray
    angles: np.ndarray
    heights: np.ndarray

    def __len__(self) -> int:
        return int(self.alpha.size)


def make_grid(
    design: Design,
    angle_max_deg: float = 30.0,
    angle_step_deg: float = 10.0,
    z_offsets_mm: Sequence[float] = (-10.0, 0.0, 10.0),
) -> Grid:
    """The full tensor grid alpha x beta x z: angles in [-max, max] deg, z = z0 + offsets.

    Args:
        design: The design (z0 = its home height).
        angle_max_deg: Largest |alpha| and |beta| [deg].
        angle_step_deg: Step of alpha and beta [deg]; 0 is always on the grid.
        z_offsets_mm: Heights relative to z0 [mm].

    Raises:
        ValueError: For a non-positive step, a negative maximum or no heights.
    """
    if not angle_step_deg > 0 or not angle_max_deg >= 0 or len(z_offsets_mm) == 0:
        raise ValueError(
            f"grid needs angle_step_deg > 0, angle_max_deg >= 0 and at least one z offset; got "
            f"{angle_step_deg}, {angle_max_deg}, {list(z_offsets_mm)}"
        )
    n = math.floor(angle_max_deg / angle_step_deg + 1e-9)
    angles = np.radians(angle_step_deg * np.arange(-n, n + 1))
    heights = design.home_height + 1e-3 * np.asarray(sorted(set(z_offsets_mm)), dtype=float)
    a, b, z = np.meshgrid(angles, angles, heights, indexing="ij")
    return Grid(alpha=a.ravel(), beta=b.ravel(), z=z.ravel(), angles=angles, heights=heights)


@dataclass
class CheckResult:
    """Errors of one variant of one equation group at a set of poses.

    Attributes:
        check: Short name of the check (``ik``, ``tool_ik``, ``fk_assumed`` ...).
        equations: The paper's equation numbers (``"1-3"``).
        variant: ``printed``, ``reading`` or another named variant.
        alpha: (N,) pose alpha [rad].
        beta: (N,) pose beta [rad].
        z: (N,) pose z of O' [m].
        errors: Column name -> (N,) signed error (variant - exact) in the column's unit; NaN
            where the variant has no value (e.g. ``acos`` of a number above 1).
        note: One line on what the variant is.
    """

    check: str
    equations: str
    variant: str
    alpha: np.ndarray
    beta: np.ndarray
    z: np.ndarray
    errors: dict[str, np.ndarray] = field(default_factory=dict)
    note: str = ""

    def __len__(self) -> int:
        return int(np.size(self.alpha))


@dataclass(frozen=True)
class Context:
    """What every check is run on.

    Attributes:
        design: The design.
        grid: The poses.
        check_limits: Keep only poses reachable within the stroke and U-joint limits (else every
            pose whose legs close).
    """

    design: Design
    grid: Grid
    check_limits: bool = True


CheckFunction = Callable[[Context], list[CheckResult]]


@dataclass(frozen=True)
class Check:
    """A named check of the report.

    Attributes:
        name: Short name, the ``check`` column.
        equations: The paper's equation numbers.
        run: ``(context) -> list[CheckResult]``.
        description: What is compared with what, for the report header.
    """

    name: str
    equations: str
    run: CheckFunction
    description: str


# ---------------------------------------------------------------------------------------------
# Exact reference
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Exact:
    """The exact model at the reachable poses of a pose set."""

    alpha: np.ndarray
    beta: np.ndarray
    z: np.ndarray
    d: np.ndarray  # (N, 3) [m]


def _exact(ctx: Context, alpha, beta, z) -> _Exact:
    alpha, beta, z = (np.asarray(v, dtype=float).ravel() for v in np.broadcast_arrays(alpha, beta, z))
    d, ok = ik(ctx.design, on_unreachable="nan", check_limits=ctx.check_limits, alpha=alpha, beta=beta, z=z)
    ok = np.asarray(ok, dtype=bool)
    return _Exact(alpha[ok], beta[ok], z[ok], np.atleast_2d(d[ok]))


def _symbols(design: Design) -> dict[str, float]:
    return {"r": design.r, "R": design.R, "L": design.leg_length}


def _d_errors(d: np.ndarray, exact: np.ndarray) -> dict[str, np.ndarray]:
    e = 1e3 * (np.asarray(d) - exact)
    return {f"err_d{i + 1}_mm": e[:, i] for i in range(3)}


def _result(check: str, eqs: str, variant: str, ex: _Exact, errors: dict, note: str) -> CheckResult:
    return CheckResult(check, eqs, variant, ex.alpha, ex.beta, ex.z, errors, note)


# ---------------------------------------------------------------------------------------------
# Checks of the kinematics (eqs 1-10, Table 1)
# ---------------------------------------------------------------------------------------------
def check_ik(ctx: Context) -> list[CheckResult]:
    """Eqs 1-3 printed and read against the exact IK on the grid (errors in mm)."""
    design, grid = ctx.design, ctx.grid
    ex = _exact(ctx, grid.alpha, grid.beta, grid.z)
    s = _symbols(design)
    return [
        _result(
            "ik",
            "1-3",
            "printed",
            ex,
            _d_errors(paper.ik_printed(ex.alpha, ex.beta, ex.z, **s), ex.d),
            "as printed; legs 2, 3 relabelled (LEGS_EQ1_3)",
        ),
        _result(
            "ik",
            "1-3",
            "reading",
            ex,
            _d_errors(paper.ik_reading(ex.alpha, ex.beta, ex.z, **s), ex.d),
            "corrected, no parasitic motion",
        ),
    ]


def check_tool_ik(ctx: Context) -> list[CheckResult]:
    """Eqs 4-6 against the exact tool IK: d for the exact tool-tip height Z of each grid pose (mm)."""
    design, grid = ctx.design, ctx.grid
    ex = _exact(ctx, grid.alpha, grid.beta, grid.z)
    coords = np.stack([ex.alpha, ex.beta, ex.z], axis=-1)
    tip, _rotation = tool_pose(design, full_pose(design, coords))
    Z = tip[:, 2]
    variants = (
        ("printed", paper.tool_ik_printed, "as printed, symbols of paper.tool_symbols"),
        ("root_fixed", paper.tool_ik_root_fixed, "printed with - under the root (planar model of Fig. 3b)"),
        ("reading", paper.tool_ik_reading, "corrected eqs 1-3 at z = Z + D cos a cos b, no parasitic motion"),
    )
    return [
        _result("tool_ik", "4-6", name, ex, _d_errors(f(Z, ex.alpha, ex.beta, design), ex.d), note)
        for name, f, note in variants
    ]


def _angle_error_deg(value, exact) -> np.ndarray:
    return np.degrees(np.asarray(value, dtype=float) - exact)


def check_fk_assumed(ctx: Context) -> list[CheckResult]:
    """Eqs 7-9 each under its own assumption, from the exact d of poses that satisfy it.

    Eq 7 at beta = 0, z = z0 (alpha over the grid's angles); eq 8 at alpha = 0, z = z0; eq 9 at
    alpha = beta = 0 over the grid's heights. "Translation along z is zero" is read as z = z0,
    which eqs 7 and 8 are then given.
    """
    design, grid = ctx.design, ctx.grid
    s = _symbols(design)
    z0 = design.home_height
    zero = np.zeros_like(grid.angles)
    out: list[CheckResult] = []
    ex = _exact(ctx, grid.angles, zero, z0)
    for name, value, note in (
        ("printed", paper.eq7_printed(ex.z, ex.d[:, 0], **s), "as printed, D = d_1"),
        ("root_fixed", paper.eq7_root_fixed(ex.z, ex.d[:, 0], **s), "other root R - sqrt, D = d_1"),
        (
            "reading",
            paper.eq7_reading(ex.z, ex.d[:, 1], **s),
            "inverse of read eq 3 (leg at 120 deg), D = d_2",
        ),
    ):
        out.append(
            _result("fk_assumed", "7", name, ex, {"err_alpha_deg": _angle_error_deg(value, ex.alpha)}, note)
        )
    ex = _exact(ctx, zero, grid.angles, z0)
    for name, value, note in (
        ("printed", paper.eq8_printed(ex.z, ex.d[:, 0], **s), "as printed, D = d_1"),
        ("reading", paper.eq8_reading(ex.z, ex.d[:, 0], **s), "inverse of read eq 1, D = d_1"),
    ):
        out.append(
            _result("fk_assumed", "8", name, ex, {"err_beta_deg": _angle_error_deg(value, ex.beta)}, note)
        )
    heights = grid.heights
    ex = _exact(ctx, np.zeros_like(heights), np.zeros_like(heights), heights)
    for name, value, note in (
        ("printed", paper.eq9_printed(ex.d[:, 0], **s), "as printed, D = d_1"),
        ("reading", paper.eq9_reading(ex.d, **s), "D = mean(d)"),
    ):
        out.append(_result("fk_assumed", "9", name, ex, {"err_z_mm": 1e3 * (value - ex.z)}, note))
    return out


def check_fk_general(ctx: Context) -> list[CheckResult]:
    """Eqs 7-9 chained as the paper's FK (z by 9, then alpha by 7, beta by 8) on the whole grid."""
    design, grid = ctx.design, ctx.grid
    ex = _exact(ctx, grid.alpha, grid.beta, grid.z)
    s = _symbols(design)
    out = []
    for name, fk, note in (
        ("printed", paper.fk_printed, "as printed, D = d_1"),
        ("reading", paper.fk_reading, "read eqs 9, 7, 8 chained"),
    ):
        alpha, beta, z = fk(ex.d, **s)
        errors = {
            "err_alpha_deg": _angle_error_deg(alpha, ex.alpha),
            "err_beta_deg": _angle_error_deg(beta, ex.beta),
            "err_z_mm": 1e3 * (z - ex.z),
        }
        out.append(_result("fk_general", "7-9", name, ex, errors, note))
    return out


def _relative(M, M_exact, scale=None) -> np.ndarray:
    """Frobenius ||M - M_exact|| / ||M_exact|| per pose, columns first multiplied by ``scale``."""
    M, M_exact = np.asarray(M), np.asarray(M_exact)
    if scale is not None:
        M, M_exact = M * scale, M_exact * scale
    return np.linalg.norm(M - M_exact, axis=(-2, -1)) / np.linalg.norm(M_exact, axis=(-2, -1))


def _jacobian_errors(design: Design, A, B, J, exact) -> dict[str, np.ndarray]:
    # Angle columns [m/rad, m^2/rad] divided by r so that every column is in the units of the
    # z column: the relative norms then weigh a tilt like a translation of the joint circle.
    scale = np.array([1.0 / design.r, 1.0 / design.r, 1.0])
    det_A, det_B = np.linalg.det(A), np.linalg.det(B)
    det_A0, det_B0 = np.linalg.det(exact.A), np.linalg.det(exact.B)
    return {
        "relerr_A": _relative(A, exact.A),
        "relerr_B": _relative(B, exact.B, scale),
        "relerr_J": _relative(J, exact.J, scale),
        "relerr_det_A": (det_A - det_A0) / np.abs(det_A0),
        "relerr_det_B": (det_B - det_B0) / np.abs(det_B0),
    }


def check_velocity(ctx: Context) -> list[CheckResult]:
    """Eq 10's A, B and J = A^-1 B against the exact maps (relative norms, same normalisation).

    The printed matrices get the exact d (so only the matrices are judged), in SI and, since
    B_4 and B_7 are not dimensionally homogeneous, also in mm; and, since the paper's A and B
    disagree on the leg labelling, also in the labelling of A. The reading uses its own d.
    """
    design, grid = ctx.design, ctx.grid
    ex = _exact(ctx, grid.alpha, grid.beta, grid.z)
    exact = velocity_maps(design, np.stack([ex.alpha, ex.beta, ex.z], axis=-1), d=ex.d)
    out = []
    for name, unit, legs, note in (
        ("printed", 1.0, paper.LEGS_EQ10, "as printed in SI, exact d, legs 2, 3 relabelled (LEGS_EQ10)"),
        ("printed_mm", 1e-3, paper.LEGS_EQ10, "as printed in mm (B_4, B_7 unit-dependent), else as printed"),
        (
            "printed_ccw",
            1.0,
            paper.LEGS_EQ4_6,
            "as printed in SI, exact d, legs as CONVENTIONS (A's labelling)",
        ),
    ):
        A, B, J = paper.jacobians_printed(
            ex.alpha, ex.beta, ex.z, ex.d, r=design.r, R=design.R, length_unit=unit, legs=legs
        )
        out.append(_result("velocity", "10", name, ex, _jacobian_errors(design, A, B, J, exact), note))
    A, B, J = paper.jacobians_reading(ex.alpha, ex.beta, ex.z, **_symbols(design))
    out.append(
        _result(
            "velocity",
            "10",
            "reading",
            ex,
            _jacobian_errors(design, A, B, J, exact),
            "derivative of read eqs 1-3 at their own d",
        )
    )
    return out


def check_table1_radius(ctx: Context) -> list[CheckResult]:
    """Exact IK with Table 1's r = 75 mm (R re-derived) minus exact IK with the design's r (mm)."""
    design, grid = ctx.design, ctx.grid
    ex = _exact(ctx, grid.alpha, grid.beta, grid.z)
    table1 = design.replace(platform_radius=paper.TABLE1_PLATFORM_RADIUS)
    d75, ok = ik(
        table1, on_unreachable="nan", check_limits=ctx.check_limits, alpha=ex.alpha, beta=ex.beta, z=ex.z
    )
    d75 = np.where(np.asarray(ok)[:, None], d75, np.nan)
    return [
        _result(
            "table1_radius",
            "Table 1",
            "r_75mm",
            ex,
            _d_errors(d75, ex.d),
            "exact IK at r = 75 mm (Table 1) vs r of the design (text: 50 mm)",
        )
    ]


CHECKS: list[Check] = [
    Check(
        "ik",
        "1-3",
        check_ik,
        "actuator displacements d_i for (alpha, beta, z): printed eqs 1-3 and "
        "their reading vs exact IK with parasitic motion [mm]",
    ),
    Check(
        "tool_ik",
        "4-6",
        check_tool_ik,
        "d_i for the drill direction (alpha, beta) and tool-tip height Z vs exact tool IK [mm]",
    ),
    Check(
        "fk_assumed",
        "7-9",
        check_fk_assumed,
        "each FK equation at poses meeting its own assumption "
        "(eq 7: beta = 0, z = z0; eq 8: alpha = 0, z = z0; eq 9: alpha = beta = 0) [deg, mm]",
    ),
    Check("fk_general", "7-9", check_fk_general, "eqs 9, 7, 8 chained as an FK on the whole grid [deg, mm]"),
    Check(
        "velocity",
        "10",
        check_velocity,
        "A, B, J = A^-1 B vs exact; relative Frobenius norms, angle "
        "columns of B and J divided by r; det relative [1]",
    ),
    Check(
        "table1_radius", "Table 1", check_table1_radius, "effect of Table 1's r = 75 mm on the exact IK [mm]"
    ),
]
"""The checks of the report, in order; :func:`register_check` appends."""


def register_check(check: Check) -> None:
    """Append a check to :data:`CHECKS` (e.g. the dynamics, eqs 11-13); names must be unique.

    Raises:
        ValueError: If a check of that name is already registered.
    """
    if any(c.name == check.name for c in CHECKS):
        raise ValueError(f"a paper check named {check.name!r} is already registered")
    CHECKS.append(check)


def run_checks(
    design: Design | None = None,
    grid: Grid | None = None,
    checks: Iterable[Check] | None = None,
    check_limits: bool = True,
) -> list[CheckResult]:
    """Run the checks (default all of :data:`CHECKS`) on a grid (default :func:`make_grid`).

    Args:
        design: The design; default the paper's (``Design()``).
        grid: The poses; default :func:`make_grid` of the design.
        checks: Which checks; default :data:`CHECKS`.
        check_limits: Keep only the poses the design reaches within its stroke and U-joint
            limits (default); False keeps every pose the legs can close.
    """
    design = Design() if design is None else design
    ctx = Context(design, make_grid(design) if grid is None else grid, check_limits)
    results: list[CheckResult] = []
    for check in CHECKS if checks is None else checks:
        results.extend(check.run(ctx))
    return results


# ---------------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------------
def error_columns(results: Sequence[CheckResult]) -> list[str]:
    """Every error column of the results, in order of first appearance."""
    seen: dict[str, None] = {}
    for result in results:
        for name in result.errors:
            seen.setdefault(name, None)
    return list(seen)


def rows(results: Sequence[CheckResult]) -> list[dict[str, object]]:
    """One dict per (result, pose): :data:`KEY_COLUMNS` then the error columns (None = unused)."""
    columns = error_columns(results)
    out: list[dict[str, object]] = []
    for res in results:
        for k in range(len(res)):
            row: dict[str, object] = {
                "check": res.check,
                "equations": res.equations,
                "variant": res.variant,
                "alpha_deg": math.degrees(float(res.alpha[k])),
                "beta_deg": math.degrees(float(res.beta[k])),
                "z_mm": 1e3 * float(res.z[k]),
            }
            for name in columns:
                row[name] = float(res.errors[name][k]) if name in res.errors else None
            out.append(row)
    return out


def write_checks_csv(results: Sequence[CheckResult], path: str | Path) -> Path:
    """Write :func:`rows` as CSV: empty cell = column unused by that check, ``nan`` = no value."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fieldnames = [*KEY_COLUMNS, *error_columns(results)]
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=fieldnames)
        writer.writeheader()
        for row in rows(results):
            writer.writerow(
                {
                    k: ("" if v is None else (f"{v:.12g}" if isinstance(v, float) else v))
                    for k, v in row.items()
                }
            )
    return path


@dataclass(frozen=True)
class SummaryLine:
    """Statistics of one error column of one result (NaN values left out and counted)."""

    check: str
    equations: str
    variant: str
    quantity: str
    unit: str
    n: int
    nan: int
    max_abs: float
    rms: float


def summarize(results: Sequence[CheckResult]) -> list[SummaryLine]:
    """Max |error| and RMS of every error column of every result."""
    lines = []
    for res in results:
        for name, values in res.errors.items():
            v = np.asarray(values, dtype=float)
            finite = v[np.isfinite(v)]
            lines.append(
                SummaryLine(
                    res.check,
                    res.equations,
                    res.variant,
                    column_quantity(name),
                    column_unit(name),
                    v.size,
                    int(v.size - finite.size),
                    float(np.max(np.abs(finite))) if finite.size else math.nan,
                    float(np.sqrt(np.mean(finite**2))) if finite.size else math.nan,
                )
            )
    return lines


def _fmt(x: float) -> str:
    if not math.isfinite(x):
        return "nan"
    return f"{x:.3g}" if abs(x) < 1e-3 or abs(x) >= 1e4 else f"{x:.4f}"


def format_checks(
    results: Sequence[CheckResult], design: Design, grid: Grid, check_limits: bool = True
) -> str:
    """The report: design, grid, one line per (check, variant, quantity) with units."""
    angles = np.degrees(grid.angles)
    step = float(angles[1] - angles[0]) if angles.size > 1 else 0.0
    offsets = ", ".join(f"{o:g}" for o in 1e3 * (grid.heights - design.home_height))
    kept = (
        "the poses reachable within stroke and U-joint limits"
        if check_limits
        else "every pose whose legs close"
    )
    head = [
        "Paper check: Fernandes & Selvakumar (2018) eqs 1-10 vs the exact closed-loop model",
        f"design: r = {1e3 * design.r:.3f} mm, R = {1e3 * design.R:.3f} mm, "
        f"L = {1e3 * design.leg_length:.3f} mm, "
        f"theta0 = {math.degrees(design.theta0):.2f} deg, z0 = {1e3 * design.home_height:.3f} mm, "
        f"drill_offset = {1e3 * design.drill_offset:.1f} mm",
        f"grid: alpha, beta in {angles[0]:g}..{angles[-1]:g} deg step {step:g} deg; z = z0 + ({offsets}) mm; "
        f"{len(grid)} poses",
        f"each check keeps {kept}",
        "errors = variant - exact; max|err| and rms over the poses with a value; nan = poses without one",
        "",
    ]
    header = ("check", "eqs", "variant", "quantity", "unit", "n", "nan", "max|err|", "rms")
    widths = (14, 8, 11, 9, 5, 4, 4, 11, 11)
    lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip()]
    lines.append("  ".join("-" * w for w in widths))
    for s in summarize(results):
        cells = (s.check, s.equations, s.variant, s.quantity, s.unit, str(s.n), str(s.nan))
        cells = (*cells, _fmt(s.max_abs), _fmt(s.rms))
        lines.append("  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)).rstrip())
    notes = ["", "variants:"]
    seen = set()
    for res in results:
        key = (res.check, res.equations, res.variant)
        if key not in seen and res.note:
            seen.add(key)
            notes.append(f"  {res.check} eq {res.equations} {res.variant}: {res.note}")
    return "\n".join(head + lines + notes) + "\n"
