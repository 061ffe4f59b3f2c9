"""Eq 10 of the paper: the velocity relation A U_dot = B V_dot, its A and B as printed and as read.

A (3, 3) [m] is diagonal, B (3, 3) [m^2/rad for the angle columns, m for the z column], J = A^-1 B
[m/rad, m/m]; :func:`jacobians_printed` and :func:`jacobians_reading` return them in
``CONVENTIONS`` leg order. Conventions in :mod:`puu_pin.paper.notation`.
"""

from __future__ import annotations

import math

import numpy as np

from puu_pin.paper.ik_equations import ik_reading
from puu_pin.paper.notation import LEGS_EQ10, PRINTED_SQRT3_2, SQRT3_2, to_conventions, trig


def abbreviations(alpha, beta) -> dict[str, np.ndarray]:
    """The abbreviations of eq 10 as printed.

    Printed::

        a = cos a cos b, b = sin a sin b, c = cos a sin b, d = cos b sin b, e = sin a cos b,
        f = cos a sin b

    ``f`` is defined twice: as printed it equals ``c``. Both names are used (A uses f; B uses c
    and f side by side, e.g. B_1's ``r^2 c f``); the derivation of B_5 (see :func:`B_printed`)
    needs exactly cos a sin b where f stands, so the duplicate is a redundant name, not a
    misprinted value. ``d`` (cos b sin b, not the displacements d_i) appears in no entry; it is
    what B_5's terms 0.25 r^2 (f a + b e) add up to. The reading uses the printed values.
    """
    ca, sa, cb, sb = trig(alpha, beta)
    return {"a": ca * cb, "b": sa * sb, "c": ca * sb, "d": cb * sb, "e": sa * cb, "f": ca * sb}


def _stack33(entries) -> np.ndarray:
    flat = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in entries))
    return np.stack(flat, axis=-1).reshape(*flat[0].shape, 3, 3)


def A_printed(alpha, beta, z, d, *, r: float) -> np.ndarray:  # noqa: N802 - the paper\'s symbol
    """The A matrix of eq (10) as printed, (..., 3, 3) [m], rows in the paper's leg order.

    Printed::

        A = diag(r f + z - d_1,  0.5 r f - d_2 + z + 0.866 r sin a,  0.5 r f - d_3 + z - 0.866 r sin a)

    A_ii is the vertical rise a_iz - d_i of leg i (compare eq 1: a_1z = z + r f), i.e. our
    normalisation (:func:`puu_pin.kinematics.velocity_maps`); B's z column (B_3 = A_11) confirms that B is
    l_i . da_i/dv_j with no factor 2. The sin(alpha) signs of A_22, A_33 are those of
    ``CONVENTIONS`` legs 2, 3 (counter-clockwise), against eqs 2-3 and B_6, B_9 (clockwise):
    under :data:`LEGS_EQ10` they are typos.

    Args:
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        z: Height of O' [m].
        d: (..., 3) displacements (d_1, d_2, d_3) in the paper's leg order [m].
        r: Platform joint radius [m].
    """
    sa = np.sin(np.asarray(alpha, dtype=float))
    f = abbreviations(alpha, beta)["f"]
    d = np.asarray(d, dtype=float)
    d1, d2, d3 = d[..., 0], d[..., 1], d[..., 2]
    k = PRINTED_SQRT3_2
    zero = 0.0 * (f + d1)
    return _stack33(
        [
            r * f + z - d1, zero, zero,
            zero, 0.5 * r * f - d2 + z + k * r * sa, zero,
            zero, zero, 0.5 * r * f - d3 + z - k * r * sa,
        ]
    )  # fmt: skip


def B_printed(alpha, beta, z, d, *, r: float, R: float, length_unit: float = 1.0) -> np.ndarray:  # noqa: N802 - the paper\'s symbol
    """The B matrix of eq (10) as printed, (..., 3, 3), rows in the paper's leg order.

    Printed (a..f of :func:`abbreviations`; B = [[B_1, B_2, B_3], [B_4, B_5, B_6], [B_7, B_8, B_9]],
    columns alpha_dot, beta_dot, z_dot)::

        B_1 = d_1 r b + r b z - r^2 e - r^2 c f - r^2 f b
        B_2 = r^2 f a + r z a - r a d_1 - r^2 b c
        B_3 = r f + z - d_1
        B_4 = 0.5 d_2 r b + 0.866 r d_2 cos a - 0.25 r^2 f b - 0.48 r f cos a - 0.5 r z b
              - 0.866 z r cos a + 0.48 r^2 b sin a + 0.64 r c - 0.25 r R sin a + 0.25 r^2 c
              + 0.25 r f b - 0.48 r^2 b sin a + 0.48 r^2 f cos a - 0.644 r^2 c - 0.48 r R f
              + 0.64 R r sin a
        B_5 = -0.5 d_2 r a + 0.25 r^2 f a + 0.5 r z a - 0.48 a r^2 sin a + 0.25 r^2 b e
              - 0.48 r R e + 0.48 r^2 e cos a
        B_6 = 0.5 r f - d_2 - 0.866 r sin a
        B_7 = 0.5 d_2 r b + 0.866 r d_2 cos a - 0.25 r^2 f b + 0.48 r f cos a - 0.5 r z b
              - 0.866 z r cos a - 0.48 r^2 b sin a - 0.64 r c - 0.25 r R sin a + 0.25 r^2 c
              + 0.25 r f b + 0.48 r^2 b sin a + 0.48 r^2 f cos a - 0.644 r^2 c - 0.48 r R f
              - 0.64 R r sin a
        B_8 = -0.5 d_2 r a + 0.25 r^2 f a + 0.5 r z a + 0.48 a r^2 sin a + 0.25 r^2 b e
              - 0.48 r R e - 0.48 r^2 e cos a
        B_9 = 0.5 r f - d_2 + 0.866 r sin a

    What the entries show (the reading, :func:`B_reading`, is the exact derivative instead):

    * B was derived from eqs 1-3 as the authors had them, not from eqs 4-6 as the text says:
      B_5 is term for term l_2 . da_2/db of eq 2's leg with eq 2's x gap ``0.5 r cos a`` (no
      beta in it): 0.5 r a (z - d_2) + 0.25 r^2 (f a + b e) - 0.48 r R e, the pair
      -0.48 r^2 (a sin a - e cos a) being zero; the correct factor of r R e is sqrt(3)/4 = 0.433.
      B_2 is likewise eq 1's leg up to ``- r^2 b c`` for ``+ r^2 b e``. So the rows follow eqs
      1-3's labelling (:data:`LEGS_EQ10`) and eq 1's sign of the beta term.
    * B_4 and B_7 are not dimensionally homogeneous: ``0.48 r f cos a``, ``0.64 r c`` and
      ``0.25 r f b`` are m among m^2 terms, each evidently short of a factor r. The printed entry
      therefore depends on the unit it is evaluated in (``length_unit``). With the factor r put
      back, pairs cancel and B_4 leaves -r (0.866 cos a + 0.5 b)(z - d_2) + 0.246 r^2 c
      + 0.39 r R sin a - 0.48 r R f, against the exact (leg at 240 deg, no parasitic motion)
      -r ((sqrt3/2) cos a + 0.5 b)(z - d_2) + 0.75 r R sin a - (sqrt3/4) r R c: the leading term
      agrees, the rest has no consistent reading.
    * The decimals 0.48 and 0.64 sit where sqrt(3)/4 = 0.433 and 3/4 = 0.75 belong; they are not
      roundings of them (0.48 = 0.8 * 0.6, 0.64 = 0.8^2, as if 0.8 stood for 0.866 and 0.6 for
      0.5). 0.644 next to 0.64 is a further slip.
    * Row 3 uses d_2 throughout (B_7, B_8, B_9): d_3 was meant. B_6 and B_9 lack the ``+ z`` of
      B_3 (the z column must equal A's diagonal, l_iz). B_7 at home equals B_4 at home
      (-0.866 r z0), where the two legs must be mirror images (+-).

    Args:
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        z: Height of O' [m].
        d: (..., 3) displacements in the paper's leg order [m] (row 3 reads d_2, as printed).
        r: Platform joint radius [m].
        R: Base rail radius [m].
        length_unit: The unit [m] the printed formula is evaluated in: 1.0 for SI (default),
            1e-3 for mm (the paper's working unit). Inputs are converted to it and the entries
            converted back to SI as m^2 (alpha, beta columns) and m (z column); only B_4 and B_7
            change with it.

    Returns:
        B (..., 3, 3) [m^2/rad for the angle columns, m for the z column].
    """
    u = float(length_unit)
    r, R = r / u, R / u
    z = np.asarray(z, dtype=float) / u
    d = np.asarray(d, dtype=float) / u
    ab = abbreviations(alpha, beta)
    a, b, c, e, f = ab["a"], ab["b"], ab["c"], ab["e"], ab["f"]
    sa, ca = np.sin(np.asarray(alpha, dtype=float)), np.cos(np.asarray(alpha, dtype=float))
    d1, d2 = d[..., 0], d[..., 1]
    B1 = d1 * r * b + r * b * z - r**2 * e - r**2 * c * f - r**2 * f * b
    B2 = r**2 * f * a + r * z * a - r * a * d1 - r**2 * b * c
    B3 = r * f + z - d1
    B4 = (
        0.5 * d2 * r * b + 0.866 * r * d2 * ca - 0.25 * r**2 * f * b - 0.48 * r * f * ca - 0.5 * r * z * b
        - 0.866 * z * r * ca + 0.48 * r**2 * b * sa + 0.64 * r * c - 0.25 * r * R * sa + 0.25 * r**2 * c
        + 0.25 * r * f * b - 0.48 * r**2 * b * sa + 0.48 * r**2 * f * ca - 0.644 * r**2 * c - 0.48 * r * R * f
        + 0.64 * R * r * sa
    )  # fmt: skip
    B5 = (
        -0.5 * d2 * r * a + 0.25 * r**2 * f * a + 0.5 * r * z * a - 0.48 * a * r**2 * sa + 0.25 * r**2 * b * e
        - 0.48 * r * R * e + 0.48 * r**2 * e * ca
    )  # fmt: skip
    B6 = 0.5 * r * f - d2 - 0.866 * r * sa
    B7 = (
        0.5 * d2 * r * b + 0.866 * r * d2 * ca - 0.25 * r**2 * f * b + 0.48 * r * f * ca - 0.5 * r * z * b
        - 0.866 * z * r * ca - 0.48 * r**2 * b * sa - 0.64 * r * c - 0.25 * r * R * sa + 0.25 * r**2 * c
        + 0.25 * r * f * b + 0.48 * r**2 * b * sa + 0.48 * r**2 * f * ca - 0.644 * r**2 * c - 0.48 * r * R * f
        - 0.64 * R * r * sa
    )  # fmt: skip
    B8 = (
        -0.5 * d2 * r * a + 0.25 * r**2 * f * a + 0.5 * r * z * a + 0.48 * a * r**2 * sa + 0.25 * r**2 * b * e
        - 0.48 * r * R * e - 0.48 * r**2 * e * ca
    )  # fmt: skip
    B9 = 0.5 * r * f - d2 + 0.866 * r * sa
    B = _stack33([B1, B2, B3, B4, B5, B6, B7, B8, B9])
    return B * np.array([u**2, u**2, u])


def A_reading(alpha, beta, z, d, *, r: float) -> np.ndarray:  # noqa: N802 - the paper\'s symbol
    """Reading of A (eq 10), (..., 3, 3) [m], rows in the paper's leg order (:data:`LEGS_EQ10`).

    Read as A = diag(a_iz - d_i) of the read eqs 1-3::

        A = diag(z - r c - d_1,
                 z + 0.5 r c - (sqrt3/2) r sin a - d_2,
                 z + 0.5 r c + (sqrt3/2) r sin a - d_3)

    Changes: the sign of r f in A_11 (eq 1's sign typo); the signs of the sin(alpha) terms of
    A_22, A_33 (eqs 2-3's labelling); 0.866 -> sqrt(3)/2.
    """
    ca, sa, _cb, sb = trig(alpha, beta)
    c = ca * sb
    d = np.asarray(d, dtype=float)
    k = SQRT3_2
    zero = 0.0 * (c + d[..., 0])
    return _stack33(
        [
            z - r * c - d[..., 0], zero, zero,
            zero, z + 0.5 * r * c - k * r * sa - d[..., 1], zero,
            zero, zero, z + 0.5 * r * c + k * r * sa - d[..., 2],
        ]
    )  # fmt: skip


def B_reading(alpha, beta, z, d, *, r: float, R: float) -> np.ndarray:  # noqa: N802 - the paper\'s symbol
    """Reading of B (eq 10): B_ij = l_i . da_i/dv_j of the read eqs 1-3, paper's leg order.

    The exact derivative of the paper's model (platform centre on the z axis, no turn about z),
    in the paper's normalisation (A = diag(rise), no factor 2), with a..e of
    :func:`abbreviations`::

        B_1 = r b (z - d_1)
        B_2 = r R sin b - r a (z - d_1)
        B_3 = z - r c - d_1
        B_4 = -r ((sqrt3/2) cos a + 0.5 b)(z - d_2) + 0.75 r R sin a - (sqrt3/4) r R c
        B_5 = 0.5 r a (z - d_2) - (sqrt3/4) r R e + 0.25 r R sin b
        B_6 = z + 0.5 r c - (sqrt3/2) r sin a - d_2
        B_7 = r ((sqrt3/2) cos a - 0.5 b)(z - d_3) + 0.75 r R sin a + (sqrt3/4) r R c
        B_8 = 0.5 r a (z - d_3) + (sqrt3/4) r R e + 0.25 r R sin b
        B_9 = z + 0.5 r c + (sqrt3/2) r sin a - d_3

    (derived with sympy from a_i = (0, 0, z) + r Rx(a) Ry(b) u_i; the r^2 terms cancel exactly,
    which is why the printed r^2 terms have no reading). The printed entries cannot be edited
    into these term by term; see :func:`B_printed`.

    Returns:
        B (..., 3, 3) [m^2/rad for the angle columns, m for the z column].
    """
    ca, sa, cb, sb = trig(alpha, beta)
    a, b, c, e = ca * cb, sa * sb, ca * sb, sa * cb
    d = np.asarray(d, dtype=float)
    w1, w2, w3 = z - d[..., 0], z - d[..., 1], z - d[..., 2]
    k = SQRT3_2
    q = math.sqrt(3.0) / 4.0
    return _stack33(
        [
            r * b * w1, r * R * sb - r * a * w1, w1 - r * c,
            -r * (k * ca + 0.5 * b) * w2 + 0.75 * r * R * sa - q * r * R * c,
            0.5 * r * a * w2 - q * r * R * e + 0.25 * r * R * sb,
            w2 + 0.5 * r * c - k * r * sa,
            r * (k * ca - 0.5 * b) * w3 + 0.75 * r * R * sa + q * r * R * c,
            0.5 * r * a * w3 + q * r * R * e + 0.25 * r * R * sb,
            w3 + 0.5 * r * c + k * r * sa,
        ]
    )  # fmt: skip


def _to_conventions_rows(M: np.ndarray, legs: tuple[int, int, int]) -> np.ndarray:
    return to_conventions(M, legs, axis=-2)


def jacobians_printed(
    alpha, beta, z, d, *, r: float, R: float, length_unit: float = 1.0, legs: tuple[int, int, int] = LEGS_EQ10
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A, B and J = A^-1 B of eq 10 as printed, rows in ``CONVENTIONS`` order.

    Args:
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        z: Height of O' [m].
        d: (..., 3) actuator displacements in ``CONVENTIONS`` order [m] (e.g. the exact IK's;
            they are relabelled to the paper's order before the printed formulas see them).
        r: Platform joint radius [m].
        R: Base rail radius [m].
        length_unit: See :func:`B_printed`.
        legs: The paper's labelling of eq 10: :data:`LEGS_EQ10` (that of eqs 1-3 and of B,
            default) or :data:`LEGS_EQ4_6` (that of A's sin(alpha) signs); the paper is not
            consistent, see :func:`A_printed`.

    Returns:
        A (..., 3, 3) [m], B (..., 3, 3) [m^2/rad, m], J (..., 3, 3) [m/rad, m/m].
    """
    dp = to_conventions(d, legs)
    A = _to_conventions_rows(A_printed(alpha, beta, z, dp, r=r), legs)
    B = _to_conventions_rows(B_printed(alpha, beta, z, dp, r=r, R=R, length_unit=length_unit), legs)
    A = to_conventions(A, legs, axis=-1)  # A is diagonal: permute its columns too
    return A, B, np.linalg.solve(A, B)


def jacobians_reading(
    alpha, beta, z, *, r: float, R: float, L: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A, B, J of the read eq 10 at the read eqs 1-3's own d, rows in ``CONVENTIONS`` order.

    Self-consistent: J is the derivative of :func:`ik_reading` (the tests check it by finite
    differences).

    Returns:
        A (..., 3, 3) [m], B (..., 3, 3) [m^2/rad, m], J (..., 3, 3) [m/rad, m/m].
    """
    dp = to_conventions(ik_reading(alpha, beta, z, r=r, R=R, L=L), LEGS_EQ10)
    A = _to_conventions_rows(A_reading(alpha, beta, z, dp, r=r), LEGS_EQ10)
    A = to_conventions(A, LEGS_EQ10, axis=-1)
    B = _to_conventions_rows(B_reading(alpha, beta, z, dp, r=r, R=R), LEGS_EQ10)
    return A, B, np.linalg.solve(A, B)
