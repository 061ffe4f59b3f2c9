"""Eqs 7-9 of the paper: its forward kinematics, one coordinate at a time, as printed and as read.

alpha [rad] by eq 7, beta [rad] by eq 8 and z [m] by eq 9 from the actuator displacements, each
under its own assumption (the other coordinates zero); :func:`fk_printed` and :func:`fk_reading`
chain them. Conventions in :mod:`puu_pin.paper.notation`.
"""

from __future__ import annotations

import math

import numpy as np

from puu_pin.paper.notation import nan_sqrt

ROUNDING = 1e-12
"""Arguments of acos within this of 1 are taken as 1 in :func:`eq7_root_fixed` (rounding only)."""


def eq7_printed(z, D, *, r: float, R: float, L: float):
    """Eq (7) as printed: alpha [rad], "assuming beta and translation along z are zero".

    Printed::

        alpha = cos^-1[(R + sqrt(L^2 - (z - D)^2)) / r]      (7)

    It is eq 1 as printed, at beta = 0, solved for cos(alpha), with D = d_1. Since R > r and the
    root is >= 0, the argument exceeds 1 for every input: NaN everywhere (no clipping here).

    Args:
        z: Height of O' [m]; under the paper's assumption the home height z0.
        D: Actuator displacement d_1 [m].
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].
    """
    with np.errstate(invalid="ignore"):
        return np.arccos((R + nan_sqrt(L**2 - (np.asarray(z, dtype=float) - D) ** 2)) / r)


def eq7_root_fixed(z, D, *, r: float, R: float, L: float):
    """Eq (7) with the other root, ``R - sqrt(...)``: the inverse of the printed eq 1 at beta = 0.

    This is the only root that gives alpha = 0 at home. It still inverts eq 1's typo ``r cos a``
    (the x gap of leg 1): in truth leg 1, on the x axis, does not feel alpha except through the
    parasitic x = r (1 - cos a) / 2, which *shrinks* its gap; the argument is then 1 + x / r > 1
    and the result NaN for every alpha != 0 of the exact model. No consistent reading of eq 7 as
    an inversion of leg 1 exists; :func:`eq7_reading` uses a leg that alpha moves.
    """
    x = (R - nan_sqrt(L**2 - (np.asarray(z, dtype=float) - D) ** 2)) / r
    # At home the argument is 1 up to rounding (1 + 2e-16 would be NaN); only that is clipped.
    x = np.where(np.abs(x - 1.0) < ROUNDING, 1.0, x)
    with np.errstate(invalid="ignore"):
        return np.arccos(x)


def _first_root(P, Q, C):
    """The root of P sin x + Q cos x = C continuous with x = 0 at C = Q: atan2(P, Q) - acos(C / h).

    P sin x + Q cos x = h cos(x - atan2(P, Q)), h = hypot(P, Q); x - atan2(P, Q) in [-pi, 0] is the
    branch that passes through home (it holds while x < atan2(P, Q)). NaN if |C| > h (no closure).
    """
    h = np.hypot(P, Q)
    with np.errstate(invalid="ignore"):
        return np.arctan2(P, Q) - np.arccos(C / h)


def eq7_reading(z, d_2, *, r: float, R: float, L: float):
    """Reading of eq (7): alpha [rad] from the leg at phi = 120 deg, with beta = 0 as assumed.

    Read as the closed-form inverse of the read eq 3 (``CONVENTIONS`` leg 2) at beta = 0: with
    w = z - d_2, the leg closes when (w + (sqrt3/2) r sin a)^2 + (R - r)^2/4 + 3 (R - r cos a)^2/4
    = L^2, i.e.::

        sqrt3 w r sin a - 1.5 R r cos a = L^2 - w^2 - 0.75 r^2 - 0.25 (R - r)^2 - 0.75 R^2

    solved by :func:`_first_root` (valid for alpha below about 134 deg at the paper's design).
    "Translation along z is zero" is read as z = z0, the home height, which the caller passes.
    No parasitic motion.

    Args:
        z: Height of O' [m].
        d_2: Actuator displacement of the leg at phi = 120 deg [m] (the paper's D).
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].
    """
    w = np.asarray(z, dtype=float) - d_2
    P = math.sqrt(3.0) * w * r
    Q = -1.5 * R * r + 0.0 * w
    C = L**2 - w**2 - 0.75 * r**2 - 0.25 * (R - r) ** 2 - 0.75 * R**2
    return _first_root(P, Q, C)


def eq8_printed(z, D, *, r: float, R: float, L: float):
    """Eq (8) as printed: beta [rad], "assuming alpha and translation along z are zero".

    Printed::

        beta = sin^-1[(D - z + sqrt(L^2 - (r - R)^2)) / r]      (8)

    It is eq 1 as printed at alpha = 0 solved for sin(beta), with D = d_1: it keeps eq 1's sign
    typo (so it returns about -beta) and its constant gap r - R (the true gap r cos b - R).

    Args as :func:`eq7_printed`.
    """
    with np.errstate(invalid="ignore"):
        return np.arcsin((D - np.asarray(z, dtype=float) + nan_sqrt(L**2 - (r - R) ** 2)) / r)


def eq8_reading(z, d_1, *, r: float, R: float, L: float):
    """Reading of eq (8): beta [rad] from leg 1 with alpha = 0 as assumed.

    Read as the closed-form inverse of the read eq 1 at alpha = 0: with w = z - d_1, the leg
    closes when (w - r sin b)^2 + (R - r cos b)^2 = L^2, i.e.::

        2 w r sin b + 2 R r cos b = w^2 + r^2 + R^2 - L^2

    solved by :func:`_first_root` (valid for beta < atan2(w, R), about 41 deg at home).
    Changes to the printed eq 8: the sign of beta (eq 1's typo), and the gap r cos b - R in
    place of the constant r - R. No parasitic motion.

    Args:
        z: Height of O' [m].
        d_1: Actuator displacement of leg 1 [m] (the paper's D).
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].
    """
    w = np.asarray(z, dtype=float) - d_1
    return _first_root(2.0 * w * r, 2.0 * R * r + 0.0 * w, w**2 + r**2 + R**2 - L**2)


def eq9_printed(D, *, r: float, R: float, L: float):
    """Eq (9) as printed: z [m], "alpha and beta are zero".

    Printed::

        z = D + sqrt(L^2 - (r - R)^2)      (9)

    Exact when alpha = beta = 0 (then d_1 = d_2 = d_3 = D and there is no parasitic motion).

    Args:
        D: Actuator displacement [m] (all three equal under the assumption; we pass d_1).
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].
    """
    return np.asarray(D, dtype=float) + nan_sqrt(L**2 - (r - R) ** 2)


def eq9_reading(d, *, r: float, R: float, L: float):
    """Reading of eq (9): z [m] = mean(d_1, d_2, d_3) + sqrt(L^2 - (R - r)^2).

    D read as the mean displacement: equal to each d_i under the paper's assumption, and, since
    the three joint heights of a rigid tilt about O' average to z, right to first order in
    alpha and beta otherwise.

    Args:
        d: (..., 3) actuator displacements [m].
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].
    """
    return np.mean(np.asarray(d, dtype=float), axis=-1) + nan_sqrt(L**2 - (R - r) ** 2)


def fk_printed(d, *, r: float, R: float, L: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The paper's forward kinematics chained: z by eq 9, then alpha by eq 7 and beta by eq 8.

    D = d_1 throughout (eqs 7-9 all invert eq 1). Then z - D = sqrt(L^2 - (r - R)^2) identically,
    so eq 8 returns asin(0) = 0 and eq 7 acos((2R - r) / r) = NaN for every input: as printed,
    eqs 7-9 cannot be used together as a forward kinematics.

    Args:
        d: (..., 3) actuator displacements [m], ``CONVENTIONS`` order (leg 1 is leg 1 everywhere).
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].

    Returns:
        alpha [rad], beta [rad], z [m].
    """
    d1 = np.asarray(d, dtype=float)[..., 0]
    z = eq9_printed(d1, r=r, R=R, L=L)
    return eq7_printed(z, d1, r=r, R=R, L=L), eq8_printed(z, d1, r=r, R=R, L=L), z


def fk_reading(d, *, r: float, R: float, L: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The read eqs 7-9 chained: z by eq 9 (mean d), alpha by eq 7 (leg 2), beta by eq 8 (leg 1).

    Each equation keeps its own assumption (beta = 0 for alpha, alpha = 0 for beta); that is the
    paper's method, so away from the axes it is approximate even before the parasitic motion.

    Args and returns as :func:`fk_printed`.
    """
    d = np.asarray(d, dtype=float)
    z = eq9_reading(d, r=r, R=R, L=L)
    return eq7_reading(z, d[..., 1], r=r, R=R, L=L), eq8_reading(z, d[..., 0], r=r, R=R, L=L), z
