"""The paper's kinematic equations (eqs 1-10, Table 1), printed and read, against the exact model.

The reference is the exact model of :mod:`puu_pin.kinematics`: :func:`~puu_pin.kinematics.ik`
(closed form with the parasitic x, y, gamma), :func:`~puu_pin.kinematics.velocity_maps`
(A = diag(l_iz), B_ij = l_i . da_i/dv_j, the paper's normalisation of eq 10) and
:func:`~puu_pin.kinematics.tool_pose` (tip of the hanging drill). Nothing is fitted or tuned: the
numbers are those of the formulas at the design's values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from puu_pin.design import Design
from puu_pin.kinematics import full_pose, ik, tool_pose, velocity_maps
from puu_pin.paper.check_types import CheckResult, Context
from puu_pin.paper.fk_equations import (
    eq7_printed,
    eq7_reading,
    eq7_root_fixed,
    eq8_printed,
    eq8_reading,
    eq9_printed,
    eq9_reading,
    fk_printed,
    fk_reading,
)
from puu_pin.paper.ik_equations import ik_printed, ik_reading
from puu_pin.paper.notation import LEGS_EQ4_6, LEGS_EQ10, TABLE1_PLATFORM_RADIUS
from puu_pin.paper.tool_equations import tool_ik_printed, tool_ik_reading, tool_ik_root_fixed
from puu_pin.paper.velocity_equations import jacobians_printed, jacobians_reading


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
            _d_errors(ik_printed(ex.alpha, ex.beta, ex.z, **s), ex.d),
            "as printed; legs 2, 3 relabelled (LEGS_EQ1_3)",
        ),
        _result(
            "ik",
            "1-3",
            "reading",
            ex,
            _d_errors(ik_reading(ex.alpha, ex.beta, ex.z, **s), ex.d),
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
        ("printed", tool_ik_printed, "as printed, symbols of paper.tool_symbols"),
        ("root_fixed", tool_ik_root_fixed, "printed with - under the root (planar model of Fig. 3b)"),
        ("reading", tool_ik_reading, "corrected eqs 1-3 at z = Z + D cos a cos b, no parasitic motion"),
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
        ("printed", eq7_printed(ex.z, ex.d[:, 0], **s), "as printed, D = d_1"),
        ("root_fixed", eq7_root_fixed(ex.z, ex.d[:, 0], **s), "other root R - sqrt, D = d_1"),
        (
            "reading",
            eq7_reading(ex.z, ex.d[:, 1], **s),
            "inverse of read eq 3 (leg at 120 deg), D = d_2",
        ),
    ):
        out.append(
            _result("fk_assumed", "7", name, ex, {"err_alpha_deg": _angle_error_deg(value, ex.alpha)}, note)
        )
    ex = _exact(ctx, zero, grid.angles, z0)
    for name, value, note in (
        ("printed", eq8_printed(ex.z, ex.d[:, 0], **s), "as printed, D = d_1"),
        ("reading", eq8_reading(ex.z, ex.d[:, 0], **s), "inverse of read eq 1, D = d_1"),
    ):
        out.append(
            _result("fk_assumed", "8", name, ex, {"err_beta_deg": _angle_error_deg(value, ex.beta)}, note)
        )
    heights = grid.heights
    ex = _exact(ctx, np.zeros_like(heights), np.zeros_like(heights), heights)
    for name, value, note in (
        ("printed", eq9_printed(ex.d[:, 0], **s), "as printed, D = d_1"),
        ("reading", eq9_reading(ex.d, **s), "D = mean(d)"),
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
        ("printed", fk_printed, "as printed, D = d_1"),
        ("reading", fk_reading, "read eqs 9, 7, 8 chained"),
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
        ("printed", 1.0, LEGS_EQ10, "as printed in SI, exact d, legs 2, 3 relabelled (LEGS_EQ10)"),
        ("printed_mm", 1e-3, LEGS_EQ10, "as printed in mm (B_4, B_7 unit-dependent), else as printed"),
        (
            "printed_ccw",
            1.0,
            LEGS_EQ4_6,
            "as printed in SI, exact d, legs as CONVENTIONS (A's labelling)",
        ),
    ):
        A, B, J = jacobians_printed(
            ex.alpha, ex.beta, ex.z, ex.d, r=design.r, R=design.R, length_unit=unit, legs=legs
        )
        out.append(_result("velocity", "10", name, ex, _jacobian_errors(design, A, B, J, exact), note))
    A, B, J = jacobians_reading(ex.alpha, ex.beta, ex.z, **_symbols(design))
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
    table1 = design.replace(platform_radius=TABLE1_PLATFORM_RADIUS)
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
