"""puu_pin.paper.*_equations: the printed equations, their readings, and both against the exact model.

Expected values are derived independently here (closed forms of the geometry at special poses,
a distance-constraint IK built from rotation matrices, finite differences), never copied from
the module's output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from puu_pin.design import Design
from puu_pin.kinematics.inverse import COS, SIN, ik, parasitic_motion
from puu_pin.kinematics.jacobians import velocity_maps
from puu_pin.kinematics.pose import rotation_xyz
from puu_pin.kinematics.tool import tool_ik
from puu_pin.paper import fk_equations, ik_equations, notation, tool_equations, velocity_equations

DESIGN = Design()
SYM = {"r": DESIGN.r, "R": DESIGN.R, "L": DESIGN.leg_length}
Z0 = DESIGN.home_height
S3 = math.sqrt(3.0) / 2.0


def _designs(seed: int, n: int) -> list[Design]:
    rng = np.random.default_rng(seed)
    return [
        Design(
            platform_radius=rng.uniform(0.03, 0.09),
            leg_length=rng.uniform(0.05, 0.14),
            theta0=math.radians(rng.uniform(40.0, 80.0)),
        )
        for _ in range(n)
    ]


def _sym(design: Design) -> dict[str, float]:
    return {"r": design.r, "R": design.R, "L": design.leg_length}


def _fixed_centre_ik(design: Design, alpha, beta, z) -> np.ndarray:
    """Distance-constraint IK with O' held at (0, 0, z) and R = Rx Ry: the paper's model, built
    from rotation matrices and the CONVENTIONS leg angles (independent of the equation modules' algebra)."""
    rot = rotation_xyz(alpha, beta, np.zeros_like(np.asarray(alpha, float)))
    u = np.stack([COS[:, 0], SIN[:, 0], np.zeros(3)], axis=-1)  # (3 legs, 3)
    a = np.einsum("...jk,ik->...ij", rot, design.r * u)
    a[..., 2] += np.asarray(z, float)[..., None]
    gap = a[..., :2] - design.R * u[:, :2]
    return a[..., 2] - np.sqrt(design.leg_length**2 - np.sum(gap**2, axis=-1))


# ---------------------------------------------------------------------------------------------
# Eqs 1-3
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("design", [DESIGN, *_designs(3, 5)])
def test_reading_is_zero_at_home_and_exact_model_agrees(design):
    z0 = design.home_height
    d = ik_equations.ik_reading(0.0, 0.0, z0, **_sym(design))
    assert np.max(np.abs(d)) < 1e-12
    assert np.max(np.abs(ik(design, alpha=0.0, beta=0.0, z=z0))) < 1e-12


def test_reading_matches_exact_ik_where_parasitic_motion_vanishes():
    # x, y, gamma all vanish only at alpha = beta = 0 (beta = 0 alone leaves x = r (1 - cos a) / 2).
    rng = np.random.default_rng(11)
    z = Z0 + rng.uniform(-0.03, 0.03, 50)
    x, y, gamma = parasitic_motion(np.zeros(50), np.zeros(50), DESIGN.r)
    assert np.max(np.abs(np.concatenate([x, y, gamma]))) == 0.0
    d_exact = ik(DESIGN, alpha=np.zeros(50), beta=np.zeros(50), z=z)
    d_read = ik_equations.ik_reading(0.0, 0.0, z, **SYM)
    np.testing.assert_allclose(d_read, d_exact, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d_read, (z - Z0)[:, None] * np.ones(3), rtol=0, atol=1e-12)


def test_parasitic_x_is_not_zero_at_beta_zero():
    alpha = np.radians(20.0)
    x, y, gamma = parasitic_motion(alpha, 0.0, DESIGN.r)
    assert x == pytest.approx(DESIGN.r * (1 - math.cos(alpha)) / 2, rel=1e-12)
    assert x > 1e-3  # 1.5 mm
    assert abs(y) < 1e-15 and abs(gamma) < 1e-15


def test_reading_differs_from_exact_by_the_parasitic_x_at_beta_zero():
    # At beta = 0 the exact platform is shifted by x = r (1 - cos a)/2 along +x, no y, no gamma.
    # Leg 1's horizontal gap shrinks from R - r to R - r - x; legs 2, 3 gain x along x.
    r, R, L = DESIGN.r, DESIGN.R, DESIGN.leg_length
    rng = np.random.default_rng(5)
    alpha = np.radians(rng.uniform(-40, 40, 30))
    z = Z0 + rng.uniform(-0.01, 0.01, 30)
    x = r * (1 - np.cos(alpha)) / 2
    d_exact = ik(DESIGN, alpha=alpha, beta=0.0 * alpha, z=z, check_limits=False)
    d_read = ik_equations.ik_reading(alpha, 0.0, z, **SYM)
    diff1 = np.sqrt(L**2 - (R - r - x) ** 2) - np.sqrt(L**2 - (R - r) ** 2)
    gap23_read = 0.25 * (R - r) ** 2 + 0.75 * (R - r * np.cos(alpha)) ** 2
    gap23_exact = (x + (R - r) / 2) ** 2 + 0.75 * (R - r * np.cos(alpha)) ** 2
    diff23 = np.sqrt(L**2 - gap23_exact) - np.sqrt(L**2 - gap23_read)
    np.testing.assert_allclose(d_read[:, 0] - d_exact[:, 0], diff1, rtol=0, atol=1e-13)
    np.testing.assert_allclose(d_read[:, 1] - d_exact[:, 1], diff23, rtol=0, atol=1e-13)
    np.testing.assert_allclose(d_read[:, 2] - d_exact[:, 2], diff23, rtol=0, atol=1e-13)
    # Measured at alpha = 30 deg: the neglected parasitic x (3.35 mm) costs +1.12 mm on leg 1
    # and -0.72 mm on legs 2 and 3.
    at30 = ik_equations.ik_reading(np.radians(30), 0.0, Z0, **SYM) - ik(
        DESIGN, alpha=np.radians(30), beta=0.0, z=Z0
    )
    np.testing.assert_allclose(at30, [1.1242e-3, -0.7220e-3, -0.7220e-3], atol=1e-7)


@pytest.mark.parametrize("design", [DESIGN, *_designs(7, 3)])
def test_reading_is_the_fixed_centre_distance_constraint(design):
    # Checks the corrections (cos b in the x gap, the bracket, the sign of eq 1's beta term,
    # sqrt(3)/2) and the relabelling of legs 2, 3 against a matrix-built model.
    rng = np.random.default_rng(17)
    alpha, beta = np.radians(rng.uniform(-30, 30, (2, 200)))
    z = design.home_height + rng.uniform(-0.01, 0.01, 200)
    np.testing.assert_allclose(
        ik_equations.ik_reading(alpha, beta, z, **_sym(design)),
        _fixed_centre_ik(design, alpha, beta, z),
        atol=1e-13,
    )


def test_symbol_level_readings_are_the_paper_legs():
    # eq 2 describes the leg at 240 deg (CONVENTIONS leg 3), eq 3 the leg at 120 deg.
    alpha, beta, z = 0.3, -0.2, Z0
    ref = _fixed_centre_ik(DESIGN, np.array(alpha), np.array(beta), np.array(z))
    assert ik_equations.eq1_reading(alpha, beta, z, **SYM) == pytest.approx(ref[0], abs=1e-14)
    assert ik_equations.eq2_reading(alpha, beta, z, **SYM) == pytest.approx(ref[2], abs=1e-14)
    assert ik_equations.eq3_reading(alpha, beta, z, **SYM) == pytest.approx(ref[1], abs=1e-14)


def test_printed_eq2_eq3_differ_from_reading_at_home_by_the_bracket_typo():
    # At home the printed radicand of eqs 2-3 is L^2 - (R-r)^2/4 + 0.866^2 (R-r)^2 instead of
    # L^2 - (R-r)^2: leg 2 and 3 are off by z0 - sqrt(L^2 + (0.866^2 - 1/4)(R - r)^2).
    r, R, L = DESIGN.r, DESIGN.R, DESIGN.leg_length
    expected = Z0 - math.sqrt(L**2 + (0.866**2 - 0.25) * (R - r) ** 2)
    for f in (ik_equations.eq2_printed, ik_equations.eq3_printed):
        assert f(0.0, 0.0, Z0, **SYM) == pytest.approx(expected, abs=1e-15)
    assert expected == pytest.approx(-6.2394e-3, abs=1e-7)  # -6.24 mm at the paper's design
    # Leg 1's typo term (r sin a sin b) vanishes at home: the printed eq 1 is 0 there.
    assert abs(ik_equations.eq1_printed(0.0, 0.0, Z0, **SYM)) < 1e-15


def test_printed_eq1_bracket_typo_difference_off_home():
    # Printed root sqrt(L^2 - X^2 + Y^2) against the bracketed sqrt(L^2 - X^2 - Y^2), with the
    # printed X = r cos a - R and Y = r sin a sin b; everything else of eq 1 kept as printed.
    r, R, L = DESIGN.r, DESIGN.R, DESIGN.leg_length
    rng = np.random.default_rng(23)
    alpha, beta = np.radians(rng.uniform(-30, 30, (2, 100)))
    X, Y = r * np.cos(alpha) - R, r * np.sin(alpha) * np.sin(beta)
    bracketed = r * np.cos(alpha) * np.sin(beta) + Z0 - np.sqrt(L**2 - X**2 - Y**2)
    diff = ik_equations.eq1_printed(alpha, beta, Z0, **SYM) - bracketed
    np.testing.assert_allclose(diff, np.sqrt(L**2 - X**2 - Y**2) - np.sqrt(L**2 - X**2 + Y**2), atol=1e-15)
    assert np.max(np.abs(diff)) > 1e-4


def test_printed_ik_is_far_from_exact_and_z_enters_as_a_shift():
    rng = np.random.default_rng(29)
    alpha, beta = np.radians(rng.uniform(-30, 30, (2, 50)))
    d_exact = ik(DESIGN, alpha=alpha, beta=beta, z=np.full(50, Z0), check_limits=False)
    err = ik_equations.ik_printed(alpha, beta, Z0, **SYM) - d_exact
    assert np.max(np.abs(err)) > 0.01  # centimetres: the sign typo of eq 1 alone is 2 r cos a sin b
    shifted = ik_equations.ik_printed(alpha, beta, Z0 + 0.004, **SYM) - ik_equations.ik_printed(
        alpha, beta, Z0, **SYM
    )
    np.testing.assert_allclose(shifted, 0.004, atol=1e-15)


def test_readings_are_unit_homogeneous():
    rng = np.random.default_rng(31)
    alpha, beta = np.radians(rng.uniform(-30, 30, (2, 20)))
    k = 1e3  # metres -> millimetres
    mm = {name: k * value for name, value in SYM.items()}
    np.testing.assert_allclose(
        ik_equations.ik_reading(alpha, beta, k * Z0, **mm),
        k * ik_equations.ik_reading(alpha, beta, Z0, **SYM),
        atol=1e-9,
    )


# ---------------------------------------------------------------------------------------------
# Eqs 4-6
# ---------------------------------------------------------------------------------------------
def test_tool_printed_at_home_and_root_fix():
    r, R, L = DESIGN.r, DESIGN.R, DESIGN.leg_length
    tip = Z0 - DESIGN.drill_offset
    printed = tool_equations.tool_ik_printed(tip, 0.0, 0.0, DESIGN)
    np.testing.assert_allclose(printed, Z0 - math.sqrt(L**2 + (R - r) ** 2), atol=1e-15)  # -8.2 mm
    assert printed[0] == pytest.approx(-8.2025e-3, abs=1e-6)
    np.testing.assert_allclose(tool_equations.tool_ik_root_fixed(tip, 0.0, 0.0, DESIGN), 0.0, atol=1e-15)


def test_tool_reading_is_exact_tool_ik_without_parasitic_motion():
    rng = np.random.default_rng(37)
    tip = Z0 - DESIGN.drill_offset + rng.uniform(-0.01, 0.01, 40)
    np.testing.assert_allclose(
        tool_equations.tool_ik_reading(tip, 0.0, 0.0, DESIGN),
        tool_ik(DESIGN, tip, alpha=0.0 * tip, beta=0.0 * tip),
        atol=1e-13,
    )
    alpha, beta = np.radians(rng.uniform(-30, 30, (2, 40)))
    z = tip + DESIGN.drill_offset * np.cos(alpha) * np.cos(beta)
    np.testing.assert_allclose(
        tool_equations.tool_ik_reading(tip, alpha, beta, DESIGN),
        _fixed_centre_ik(DESIGN, alpha, beta, z),
        atol=1e-13,
    )


# ---------------------------------------------------------------------------------------------
# Eqs 7-9
# ---------------------------------------------------------------------------------------------
def test_eq7_printed_is_nan_everywhere():
    rng = np.random.default_rng(41)
    d = rng.uniform(-0.04, 0.04, 100)
    z = Z0 + rng.uniform(-0.02, 0.02, 100)
    assert np.all(np.isnan(fk_equations.eq7_printed(z, d, **SYM)))  # (R + root) / r > R / r = 1.48


def test_eq7_root_fixed_fails_on_exact_data_as_documented():
    alpha = np.radians(np.array([-30.0, -10.0, 10.0, 30.0]))
    d = ik(DESIGN, alpha=alpha, beta=0.0 * alpha, z=np.full(4, Z0))
    x, _y, _g = parasitic_motion(alpha, 0.0, DESIGN.r)
    argument = (DESIGN.R - np.sqrt(DESIGN.leg_length**2 - (Z0 - d[:, 0]) ** 2)) / DESIGN.r
    np.testing.assert_allclose(argument, 1 + x / DESIGN.r, rtol=1e-12)
    assert np.all(np.isnan(fk_equations.eq7_root_fixed(Z0, d[:, 0], **SYM)))
    assert fk_equations.eq7_root_fixed(Z0, 0.0, **SYM) == 0.0


def test_eq7_eq8_readings_invert_the_read_ik_under_their_assumptions():
    rng = np.random.default_rng(43)
    angle = np.radians(rng.uniform(-40, 40, 100))
    z = Z0 + rng.uniform(-0.01, 0.01, 100)
    d = ik_equations.ik_reading(angle, 0.0, z, **SYM)
    np.testing.assert_allclose(fk_equations.eq7_reading(z, d[:, 1], **SYM), angle, atol=1e-11)
    d = ik_equations.ik_reading(0.0, angle, z, **SYM)
    np.testing.assert_allclose(fk_equations.eq8_reading(z, d[:, 0], **SYM), angle, atol=1e-11)


def test_eq8_printed_inverts_printed_eq1_and_so_flips_beta():
    rng = np.random.default_rng(47)
    beta = np.radians(rng.uniform(-30, 30, 50))
    np.testing.assert_allclose(
        fk_equations.eq8_printed(Z0, ik_equations.eq1_printed(0.0, beta, Z0, **SYM), **SYM), beta, atol=1e-12
    )
    d1_exact = ik(DESIGN, alpha=0.0 * beta, beta=beta, z=np.full(50, Z0))[:, 0]
    printed = fk_equations.eq8_printed(Z0, d1_exact, **SYM)
    big = np.abs(beta) > np.radians(5)
    assert np.all(np.sign(printed[big]) == -np.sign(beta[big]))


def test_eq9_is_exact_at_zero_tilt():
    rng = np.random.default_rng(53)
    z = Z0 + rng.uniform(-0.03, 0.03, 30)
    d = ik(DESIGN, alpha=0.0 * z, beta=0.0 * z, z=z)
    np.testing.assert_allclose(fk_equations.eq9_printed(d[:, 0], **SYM), z, atol=1e-13)
    np.testing.assert_allclose(fk_equations.eq9_reading(d, **SYM), z, atol=1e-13)


def test_printed_fk_chain_is_degenerate():
    rng = np.random.default_rng(59)
    d = rng.uniform(-0.03, 0.03, (40, 3))
    alpha, beta, z = fk_equations.fk_printed(d, **SYM)
    assert np.all(np.isnan(alpha))
    np.testing.assert_allclose(beta, 0.0, atol=1e-12)
    np.testing.assert_allclose(z, d[:, 0] + Z0, atol=1e-13)


# ---------------------------------------------------------------------------------------------
# Eq 10
# ---------------------------------------------------------------------------------------------
def test_abbreviations_f_is_c():
    ab = velocity_equations.abbreviations(0.3, -0.7)
    assert ab["f"] == ab["c"] == pytest.approx(math.cos(0.3) * math.sin(-0.7), abs=1e-16)
    assert ab["d"] == pytest.approx(math.cos(-0.7) * math.sin(-0.7), abs=1e-16)


def test_printed_a_b_at_home_against_exact():
    r, z0 = DESIGN.r, Z0
    A = velocity_equations.A_printed(0.0, 0.0, z0, np.zeros(3), r=r)
    B = velocity_equations.B_printed(0.0, 0.0, z0, np.zeros(3), r=r, R=DESIGN.R)
    np.testing.assert_allclose(A, z0 * np.eye(3), atol=1e-16)
    exact = velocity_maps(DESIGN, np.array([[0.0, 0.0, z0]]))
    B_exact_paper_rows = notation.to_conventions(exact.B[0], notation.LEGS_EQ10, axis=0)
    np.testing.assert_allclose(exact.A[0], z0 * np.eye(3), atol=1e-16)
    # What the exact model says at home (paper's row order: legs at 0, 240, 120 deg).
    expected_exact = np.array(
        [[0.0, -r * z0, z0], [-S3 * r * z0, 0.5 * r * z0, z0], [S3 * r * z0, 0.5 * r * z0, z0]]
    )
    np.testing.assert_allclose(B_exact_paper_rows, expected_exact, atol=1e-16)
    # What the paper prints there: B_2 of the wrong sign, 0.866 for sqrt(3)/2, B_7 with B_4's
    # sign, B_6 and B_9 without z.
    expected_printed = np.array(
        [[0.0, r * z0, z0], [-0.866 * r * z0, 0.5 * r * z0, 0.0], [-0.866 * r * z0, 0.5 * r * z0, 0.0]]
    )
    np.testing.assert_allclose(B, expected_printed, atol=1e-16)
    assert abs(B[1, 0] - B_exact_paper_rows[1, 0]) == pytest.approx((S3 - 0.866) * r * z0, rel=1e-9)


def test_read_a_b_at_home_equal_exact():
    # The parasitic rates vanish at home, so the paper's model is exact to first order there.
    A, B, J = velocity_equations.jacobians_reading(0.0, 0.0, Z0, **SYM)
    exact = velocity_maps(DESIGN, np.array([[0.0, 0.0, Z0]]))
    np.testing.assert_allclose(A, exact.A[0], atol=1e-16)
    np.testing.assert_allclose(B, exact.B[0], atol=1e-16)
    np.testing.assert_allclose(J, exact.J[0], atol=1e-15)


def test_read_jacobian_is_the_derivative_of_the_read_ik():
    rng = np.random.default_rng(61)
    h = np.array([1e-6, 1e-6, 1e-7])
    for _ in range(20):
        v = np.array([*np.radians(rng.uniform(-30, 30, 2)), Z0 + rng.uniform(-0.01, 0.01)])
        J_fd = np.stack(
            [
                (
                    ik_equations.ik_reading(*(v + h[j] * np.eye(3)[j]), **SYM)
                    - ik_equations.ik_reading(*(v - h[j] * np.eye(3)[j]), **SYM)
                )
                / (2 * h[j])
                for j in range(3)
            ],
            axis=-1,
        )
        _A, _B, J = velocity_equations.jacobians_reading(*v, **SYM)
        np.testing.assert_allclose(J, J_fd, rtol=1e-6, atol=1e-9)


def test_read_jacobian_differs_from_exact_away_from_home():
    alpha, beta = np.radians(20.0), np.radians(-15.0)
    _A, _B, J = velocity_equations.jacobians_reading(alpha, beta, Z0, **SYM)
    exact = velocity_maps(DESIGN, np.array([[alpha, beta, Z0]])).J[0]
    scale = np.array([1 / DESIGN.r, 1 / DESIGN.r, 1.0])
    rel = np.linalg.norm((J - exact) * scale) / np.linalg.norm(exact * scale)
    assert 0.01 < rel < 0.5
    np.testing.assert_allclose(J[:, 2], 1.0, atol=1e-12)  # vertical rails: dd/dz = 1 in both
    np.testing.assert_allclose(exact[:, 2], 1.0, atol=1e-12)


def test_printed_b4_b7_depend_on_the_length_unit_by_their_three_metre_terms():
    rng = np.random.default_rng(67)
    alpha, beta = np.radians(rng.uniform(-30, 30, (2, 30)))
    d = rng.uniform(-0.02, 0.02, (30, 3))
    z = Z0 + rng.uniform(-0.01, 0.01, 30)
    si = velocity_equations.B_printed(alpha, beta, z, d, r=DESIGN.r, R=DESIGN.R)
    mm = velocity_equations.B_printed(alpha, beta, z, d, r=DESIGN.r, R=DESIGN.R, length_unit=1e-3)
    same = np.ones((3, 3), dtype=bool)
    same[1, 0] = same[2, 0] = False
    np.testing.assert_allclose(mm[:, same], si[:, same], rtol=1e-12, atol=1e-18)
    ab = velocity_equations.abbreviations(alpha, beta)
    r, ca = DESIGN.r, np.cos(alpha)
    metre_terms_4 = -0.48 * r * ab["f"] * ca + 0.64 * r * ab["c"] + 0.25 * r * ab["f"] * ab["b"]
    metre_terms_7 = 0.48 * r * ab["f"] * ca - 0.64 * r * ab["c"] + 0.25 * r * ab["f"] * ab["b"]
    # A metre term T evaluated in mm and read back as m^2 is T * 1e-3 instead of T.
    np.testing.assert_allclose(si[:, 1, 0] - mm[:, 1, 0], metre_terms_4 * (1 - 1e-3), rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(si[:, 2, 0] - mm[:, 2, 0], metre_terms_7 * (1 - 1e-3), rtol=1e-9, atol=1e-18)


def test_printed_jacobians_relabel_rows_consistently():
    rng = np.random.default_rng(71)
    alpha, beta = np.radians(rng.uniform(-30, 30, 2))
    d = ik(DESIGN, alpha=alpha, beta=beta, z=Z0)
    A, B, J = velocity_equations.jacobians_printed(alpha, beta, Z0, d, r=DESIGN.r, R=DESIGN.R)
    Ap = velocity_equations.A_printed(alpha, beta, Z0, d[[0, 2, 1]], r=DESIGN.r)
    Bp = velocity_equations.B_printed(alpha, beta, Z0, d[[0, 2, 1]], r=DESIGN.r, R=DESIGN.R)
    np.testing.assert_allclose(np.diag(A), np.diag(Ap)[[0, 2, 1]], atol=1e-16)
    np.testing.assert_allclose(B, Bp[[0, 2, 1]], atol=1e-16)
    np.testing.assert_allclose(A @ J, B, atol=1e-15)


def test_to_conventions_is_an_involution():
    x = np.arange(12.0).reshape(4, 3)
    for legs in (notation.LEGS_EQ1_3, notation.LEGS_EQ4_6, notation.LEGS_EQ10):
        np.testing.assert_array_equal(notation.to_conventions(notation.to_conventions(x, legs), legs), x)
