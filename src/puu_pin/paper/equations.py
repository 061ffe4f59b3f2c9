"""The kinematics of Fernandes & Selvakumar (RoSMa 2018) as printed, and what it evidently meant.

Layer: kinematics (paper). Pure numpy on plain numbers; imports nothing above the kinematics.

Every printed equation of the paper's Sections 3-4 (eqs 1-9, eq 10 with its A and B matrices and
the abbreviations a..f) is here twice:

* ``*_printed``: the formula exactly as printed, symbol for symbol, including its typos and the
  rounded decimals (0.866, 0.48, 0.64, 0.644). Nothing is fixed, even where the result is
  meaningless (NaN from ``acos`` of a number above 1, a leg that closes with ``+`` under the
  root); the docstring quotes the equation.
* ``*_reading``: the documented reading of what the equation evidently meant, with each change
  named. The readings keep the paper's model: the platform centre stays on the z axis and does
  not turn about z, i.e. they neglect the parasitic motion (x, y, gamma) of the 2R1T platform.
  The exact model is :mod:`puu_pin.kinematics.inverse` / :mod:`puu_pin.kinematics.forward` /
   :mod:`puu_pin.kinematics.jacobians`;
  :mod:`puu_pin.paper.check` measures both against it.

Units and conventions. Every function takes SI (m, rad) and returns SI. The paper's symbols keep
their names (``r``, ``R``, ``L``, ``d``, ``D``, ``Z``, ``z_1`` ...). Its angles alpha, beta and
its z are those of ``CONVENTIONS.md`` (R = Rx(alpha) Ry(beta), z the height of O' with
z = z0 = L sin(theta0) at home, the paper's "z = 65.77 mm"), and its d_i is ours: the slider
position along +z from home (the corrected eqs 1-3 give d = 0 at home and dd_i/dz = 1).

Leg labelling. The paper never states its leg numbering in the text, and its equations do not
agree on it. Eqs 2-3 (and B, derived from them, see :func:`B_printed`) put leg 2 where joint 2
*sinks* as alpha grows, which is ``CONVENTIONS`` leg 3 (phi = 240 deg): the paper numbers legs 2
and 3 clockwise there (equivalently, its alpha has the opposite sign; for eqs 1-3 the two
readings are the same function). Eqs 5-6 and the A matrix put leg 2 where joint 2 *rises* with
alpha: counter-clockwise, as ``CONVENTIONS``. The tuples :data:`LEGS_EQ1_3`,
:data:`LEGS_EQ4_6` and :data:`LEGS_EQ10` record this per equation group; symbol-level functions
(``eq2_printed`` ...) return the paper's leg, group-level functions (``ik_printed`` ...) return
arrays in ``CONVENTIONS`` order.

Design values. The paper's text gives r = 50 mm, L = 70 mm, theta0 = 70 deg and z = 65.77 mm;
its Table 1 says "Radius of moving platform 75 mm". ``CONVENTIONS.md`` fixes r = 50 mm (the
text). Note that z0 = L sin(theta0) = 65.778 mm does not depend on r, so z = 65.77 mm (65.778
truncated, not rounded) cannot decide between 50 and 75 mm; only the text's statement does.
The paper never gives the base radius R; we use the ``Design`` value R = r + L cos(theta0),
the only one that closes the home pose at theta0.
"""

from __future__ import annotations

import math

import numpy as np

from puu_pin.design import Design

# ---------------------------------------------------------------------------------------------
# Constants of the paper
# ---------------------------------------------------------------------------------------------
PRINTED_SQRT3_2 = 0.866
"""The paper's 0.866 for sqrt(3)/2 = 0.8660254 (relative error -2.9e-5; 0.5^2 + 0.866^2 = 0.999956)."""

SQRT3_2 = math.sqrt(3.0) / 2.0
"""sin(120 deg): what 0.866 stands for in the readings."""

TEXT_PLATFORM_RADIUS = 0.050
"""r [m] of Section 3's text ("The radius of the moving platform is considered to be 50mm")."""

TABLE1_PLATFORM_RADIUS = 0.075
"""r [m] of Table 1 ("Radius of moving platform 75 mm"); disagrees with the text."""

PRINTED_LEG_LENGTH = 0.070
"""L [m], text and Table 1 agree ("70 mm")."""

PRINTED_THETA0 = math.radians(70.0)
"""Initial (home) leg angle [rad], text and Table 1 agree ("70 degrees")."""

PRINTED_HOME_HEIGHT = 0.06577
"""The text's "z = 65.77 mm" [m]; L sin(70 deg) = 65.778 mm, so this is truncated."""

LEGS_EQ1_3 = (0, 2, 1)
"""Eqs 1-3: the paper's leg k (0-based) is ``CONVENTIONS`` leg ``LEGS_EQ1_3[k]`` (2 and 3 swapped)."""

LEGS_EQ4_6 = (0, 1, 2)
"""Eqs 4-6: the paper's legs are numbered as in ``CONVENTIONS``."""

LEGS_EQ10 = LEGS_EQ1_3
"""Eq 10: B was derived from eqs 1-3 (see :func:`B_printed`), so it shares their labelling."""


def to_conventions(values: np.ndarray, legs: tuple[int, int, int], axis: int = -1) -> np.ndarray:
    """Reorder leg-indexed values from a paper labelling to ``CONVENTIONS`` order.

    The labellings used here are involutions, so the same call converts back.

    Args:
        values: Array with a leg axis of length 3.
        legs: :data:`LEGS_EQ1_3`, :data:`LEGS_EQ4_6` or :data:`LEGS_EQ10`.
        axis: The leg axis.
    """
    return np.take(np.asarray(values), list(legs), axis=axis)


def _trig(alpha, beta):
    a = np.asarray(alpha, dtype=float)
    b = np.asarray(beta, dtype=float)
    return np.cos(a), np.sin(a), np.cos(b), np.sin(b)


def _sqrt(x):
    # The printed radicands go negative on purpose-free inputs; NaN marks that, without a warning.
    with np.errstate(invalid="ignore"):
        return np.sqrt(x)


# ---------------------------------------------------------------------------------------------
# Eqs 1-3: inverse kinematics of the platform
# ---------------------------------------------------------------------------------------------
def eq1_printed(alpha, beta, z, *, r: float, R: float, L: float):
    """Eq (1) as printed: d_1 [m] of the paper's leg 1 (``CONVENTIONS`` leg 1).

    Printed::

        d_1 = r cos a sin b + z - sqrt(L^2 - (r cos a - R)^2 + (r sin a sin b)^2)      (1)

    Args:
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        z: Height of the platform centre O' [m].
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].

    Returns:
        d_1 [m]; NaN where the printed radicand is negative.
    """
    ca, sa, _cb, sb = _trig(alpha, beta)
    return r * ca * sb + z - _sqrt(L**2 - (r * ca - R) ** 2 + (r * sa * sb) ** 2)


def eq2_printed(alpha, beta, z, *, r: float, R: float, L: float):
    """Eq (2) as printed: d_2 [m] of the paper's leg 2 (``CONVENTIONS`` leg 3, phi = 240 deg).

    Printed::

        d_2 = 0.5 r cos a sin b - 0.866 r sin a + z
              - sqrt(L^2 - (0.5R - 0.5r cos a)^2 + (0.866R - 0.5r sin a sin b - 0.866r cos a)^2)   (2)

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, _cb, sb = _trig(alpha, beta)
    k = PRINTED_SQRT3_2
    root = _sqrt(L**2 - (0.5 * R - 0.5 * r * ca) ** 2 + (k * R - 0.5 * r * sa * sb - k * r * ca) ** 2)
    return 0.5 * r * ca * sb - k * r * sa + z - root


def eq3_printed(alpha, beta, z, *, r: float, R: float, L: float):
    """Eq (3) as printed: d_3 [m] of the paper's leg 3 (``CONVENTIONS`` leg 2, phi = 120 deg).

    Printed::

        d_3 = 0.5 r cos a sin b + 0.866 r sin a + z
              - sqrt(L^2 - (0.5R - 0.5r cos a)^2 + (0.866r cos a - 0.866R - 0.5r sin a sin b)^2)   (3)

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, _cb, sb = _trig(alpha, beta)
    k = PRINTED_SQRT3_2
    root = _sqrt(L**2 - (0.5 * R - 0.5 * r * ca) ** 2 + (k * r * ca - k * R - 0.5 * r * sa * sb) ** 2)
    return 0.5 * r * ca * sb + k * r * sa + z - root


def eq1_reading(alpha, beta, z, *, r: float, R: float, L: float):
    """Reading of eq (1): d_1 [m] of leg 1 for the platform turned by Rx(alpha) Ry(beta) about O'.

    Read as::

        d_1 = -r cos a sin b + z - sqrt(L^2 - [(r cos b - R)^2 + (r sin a sin b)^2])

    Changes to the printed eq 1, each forced by the geometry a_1 = (0, 0, z) + r Rx(a) Ry(b) e_x
    = (r cos b, r sin a sin b, z - r cos a sin b):

    * The parenthesis: the squared horizontal gap is subtracted whole (the printed ``+`` of
      the second square is the misplaced bracket).
    * ``r cos a`` -> ``r cos b`` in the x gap: leg 1 lies on the x axis, a rotation about x
      cannot move its joint along x. (As printed, the x component r cos a, with the y and z
      components r sin a sin b and r cos a sin b, is not a unit vector times r.)
    * ``+ r cos a sin b`` -> ``- r cos a sin b``: with eqs 2-3's ``+ 0.5 r cos a sin b`` the three
      joint heights must sum to 3z for a rigid rotation about O'; eq 4's ``- r sin b`` agrees.

    The platform centre stays at (0, 0, z) with no turn about z: the parasitic motion is
    neglected, so this is exact only at alpha = beta = 0.

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, cb, sb = _trig(alpha, beta)
    return -r * ca * sb + z - _sqrt(L**2 - ((r * cb - R) ** 2 + (r * sa * sb) ** 2))


def eq2_reading(alpha, beta, z, *, r: float, R: float, L: float):
    """Reading of eq (2): d_2 [m] of the paper's leg 2 (``CONVENTIONS`` leg 3, phi = 240 deg).

    Read as::

        d_2 = 0.5 r cos a sin b - (sqrt3/2) r sin a + z
              - sqrt(L^2 - [(0.5R - 0.5r cos b)^2 + ((sqrt3/2)R - 0.5r sin a sin b - (sqrt3/2)r cos a)^2])

    Changes: the parenthesis (as in eq 1), ``0.5r cos a`` -> ``0.5r cos b`` in the x gap (as in
    eq 1), 0.866 -> sqrt(3)/2. The signs of the sin(alpha) terms are those of the joint at
    phi = 240 deg, so the paper's leg 2 is our leg 3 (see the module docstring). No parasitic
    motion.

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, cb, sb = _trig(alpha, beta)
    k = SQRT3_2
    root = _sqrt(L**2 - ((0.5 * R - 0.5 * r * cb) ** 2 + (k * R - 0.5 * r * sa * sb - k * r * ca) ** 2))
    return 0.5 * r * ca * sb - k * r * sa + z - root


def eq3_reading(alpha, beta, z, *, r: float, R: float, L: float):
    """Reading of eq (3): d_3 [m] of the paper's leg 3 (``CONVENTIONS`` leg 2, phi = 120 deg).

    Read as::

        d_3 = 0.5 r cos a sin b + (sqrt3/2) r sin a + z
              - sqrt(L^2 - [(0.5R - 0.5r cos b)^2 + ((sqrt3/2)r cos a - (sqrt3/2)R - 0.5r sin a sin b)^2])

    Changes as in :func:`eq2_reading`. No parasitic motion.

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, cb, sb = _trig(alpha, beta)
    k = SQRT3_2
    root = _sqrt(L**2 - ((0.5 * R - 0.5 * r * cb) ** 2 + (k * r * ca - k * R - 0.5 * r * sa * sb) ** 2))
    return 0.5 * r * ca * sb + k * r * sa + z - root


def ik_printed(alpha, beta, z, *, r: float, R: float, L: float) -> np.ndarray:
    """Eqs (1)-(3) as printed, as d (..., 3) [m] in ``CONVENTIONS`` leg order.

    The only conversion is the leg relabelling :data:`LEGS_EQ1_3` (a convention, not a typo).
    """
    paper = np.stack(
        np.broadcast_arrays(
            *(f(alpha, beta, z, r=r, R=R, L=L) for f in (eq1_printed, eq2_printed, eq3_printed))
        ),
        axis=-1,
    )
    return to_conventions(paper, LEGS_EQ1_3)


def ik_reading(alpha, beta, z, *, r: float, R: float, L: float) -> np.ndarray:
    """Eqs (1)-(3) as read (:func:`eq1_reading` ...), as d (..., 3) [m] in ``CONVENTIONS`` order."""
    paper = np.stack(
        np.broadcast_arrays(
            *(f(alpha, beta, z, r=r, R=R, L=L) for f in (eq1_reading, eq2_reading, eq3_reading))
        ),
        axis=-1,
    )
    return to_conventions(paper, LEGS_EQ1_3)


# ---------------------------------------------------------------------------------------------
# Eqs 4-6: inverse kinematics of the tool
# ---------------------------------------------------------------------------------------------
def tool_symbols(design: Design) -> dict[str, float]:
    """Values [m] we give the undefined symbols of eqs 4-6 (the paper defines none of them).

    * ``l`` = L: the only length under a leg's root in eqs 1-3.
    * ``L_1 = L_2 = L_3`` = R: with y_1 = 0, ``L_i - r cos a`` must be the horizontal gap
      R - r of leg i at home, as in eqs 1-3; equal for the three legs by symmetry.
    * ``y_1`` = 0: a horizontal offset of O', which the paper's model (and eqs 1-3) keep at zero.
    * ``z_1`` = -drill_offset: ``Z - z_1`` is the height of O' (compare eq 1's ``z``). Our drill
      hangs drill_offset below O', so with Z the tool-tip height, z_1 = -drill_offset at home.
      The printed formula keeps z_1 constant; the tilt of the drill is not in it.
    """
    return {
        "l": design.leg_length,
        "L_1": design.R,
        "L_2": design.R,
        "L_3": design.R,
        "y_1": 0.0,
        "z_1": -design.drill_offset,
    }


def eq4_printed(Z, alpha, beta, *, z_1: float, l: float, L_1: float, y_1: float, r: float):  # noqa: E741
    """Eq (4) as printed: d_1 [m] for the tool position.

    Printed::

        d_1 = Z - (z_1 + sqrt(l^2 + (L_1 + y_1 - r cos a)^2) + r sin b)      (4)

    Args:
        Z: Tool height [m] (we take the tool-tip height).
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        z_1: Undefined in the paper [m]; see :func:`tool_symbols`.
        l: Undefined in the paper [m]; see :func:`tool_symbols`.
        L_1: Undefined in the paper [m]; see :func:`tool_symbols`.
        y_1: Undefined in the paper [m]; see :func:`tool_symbols`.
        r: Platform joint radius [m].
    """
    ca, _sa, _cb, sb = _trig(alpha, beta)
    return Z - (z_1 + _sqrt(l**2 + (L_1 + y_1 - r * ca) ** 2) + r * sb)


def eq5_printed(Z, alpha, *, z_1: float, l: float, L_2: float, y_1: float, r: float):  # noqa: E741
    """Eq (5) as printed: d_2 [m] for the tool position.

    Printed::

        d_2 = Z - (z_1 + sqrt(l^2 + (L_2 + y_1 - r cos a)^2) - r sin a)      (5)

    Args as :func:`eq4_printed` (no beta: the printed eq 5 has none).
    """
    ca, sa, _cb, _sb = _trig(alpha, 0.0)
    return Z - (z_1 + _sqrt(l**2 + (L_2 + y_1 - r * ca) ** 2) - r * sa)


def eq6_printed(Z, alpha, *, z_1: float, l: float, L_3: float, y_1: float, r: float):  # noqa: E741
    """Eq (6) as printed: d_3 [m] for the tool position.

    Printed::

        d_3 = Z - (z_1 + sqrt(l^2 + (L_3 + y_1 - r cos a)^2) + r sin a)      (6)

    Args as :func:`eq5_printed`.
    """
    ca, sa, _cb, _sb = _trig(alpha, 0.0)
    return Z - (z_1 + _sqrt(l**2 + (L_3 + y_1 - r * ca) ** 2) + r * sa)


def tool_ik_printed(Z, alpha, beta, design: Design) -> np.ndarray:
    """Eqs (4)-(6) as printed with :func:`tool_symbols`, d (..., 3) [m] (``CONVENTIONS`` order)."""
    s = tool_symbols(design)
    r = design.r
    common = {"z_1": s["z_1"], "l": s["l"], "y_1": s["y_1"], "r": r}
    d = (
        eq4_printed(Z, alpha, beta, L_1=s["L_1"], **common),
        eq5_printed(Z, alpha, L_2=s["L_2"], **common),
        eq6_printed(Z, alpha, L_3=s["L_3"], **common),
    )
    return to_conventions(np.stack(np.broadcast_arrays(*d), axis=-1), LEGS_EQ4_6)


def tool_ik_root_fixed(Z, alpha, beta, design: Design) -> np.ndarray:
    """Eqs (4)-(6) with one change only: ``+`` -> ``-`` under the root (``sqrt(l^2 - (...)^2)``).

    This isolates the planar simplification of Fig. 3b (legs 2, 3 at lever arm r instead of
    (sqrt3/2) r, no beta in eqs 5-6, no alpha in eq 4, constant z_1) from the sign typo.
    Returns d (..., 3) [m] in ``CONVENTIONS`` order.
    """
    s = tool_symbols(design)
    ca, sa, _cb, sb = _trig(alpha, beta)
    gap = s["L_1"] + s["y_1"] - design.r * ca  # L_1 = L_2 = L_3
    rise = _sqrt(s["l"] ** 2 - gap**2)
    base = Z - s["z_1"] - rise
    d = (base - design.r * sb, base + design.r * sa, base - design.r * sa)
    return to_conventions(np.stack(np.broadcast_arrays(*d), axis=-1), LEGS_EQ4_6)


def tool_ik_reading(Z, alpha, beta, design: Design) -> np.ndarray:
    """Reading of eqs (4)-(6): the corrected eqs 1-3 at the platform height of the tool tip Z.

    Read as ``d_i = eq_i(alpha, beta, z = Z - z_1)`` with ``z_1 = -drill_offset cos a cos b`` (the
    drill hangs along -z' of the tilted platform, so its tip is drill_offset cos a cos b below
    O'), ``l`` = L, ``-`` under the root, the full horizontal gap of each leg and the joint heights
    of eqs 1-3 (read): eq 4 is leg 1, eq 5 the leg at phi = 120 deg (it rises with alpha, ``- r
    sin a`` inside the bracket), eq 6 the leg at 240 deg; ``r sin a`` of eqs 5-6 is the planar
    (Fig. 3b) stand-in for (sqrt3/2) r sin a + 0.5 r cos a sin b. No parasitic motion: with it,
    this is :func:`puu_pin.kinematics.tool.tool_ik`.

    Returns:
        d (..., 3) [m] in ``CONVENTIONS`` order.
    """
    ca, _sa, cb, _sb = _trig(alpha, beta)
    z = np.asarray(Z, dtype=float) + design.drill_offset * ca * cb
    return ik_reading(alpha, beta, z, r=design.r, R=design.R, L=design.leg_length)


# ---------------------------------------------------------------------------------------------
# Eqs 7-9: forward kinematics, one coordinate at a time
# ---------------------------------------------------------------------------------------------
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
        return np.arccos((R + _sqrt(L**2 - (np.asarray(z, dtype=float) - D) ** 2)) / r)


def eq7_root_fixed(z, D, *, r: float, R: float, L: float):
    """Eq (7) with the other root, ``R - sqrt(...)``: the inverse of the printed eq 1 at beta = 0.

    This is the only root that gives alpha = 0 at home. It still inverts eq 1's typo ``r cos a``
    (the x gap of leg 1): in truth leg 1, on the x axis, does not feel alpha except through the
    parasitic x = r (1 - cos a) / 2, which *shrinks* its gap; the argument is then 1 + x / r > 1
    and the result NaN for every alpha != 0 of the exact model. No consistent reading of eq 7 as
    an inversion of leg 1 exists; :func:`eq7_reading` uses a leg that alpha moves.
    """
    x = (R - _sqrt(L**2 - (np.asarray(z, dtype=float) - D) ** 2)) / r
    # At home the argument is 1 up to rounding (1 + 2e-16 would be NaN); only that is clipped.
    x = np.where(np.abs(x - 1.0) < ROUNDING, 1.0, x)
    with np.errstate(invalid="ignore"):
        return np.arccos(x)


ROUNDING = 1e-12
"""Arguments of acos within this of 1 are taken as 1 in :func:`eq7_root_fixed` (rounding only)."""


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

    Args:
        z: Height of O' [m]; under the paper's assumption the home height z0.
        D: Actuator displacement d_1 [m].
        r: Platform joint radius [m].
        R: Base rail radius [m].
        L: Leg length [m].
    """
    with np.errstate(invalid="ignore"):
        return np.arcsin((D - np.asarray(z, dtype=float) + _sqrt(L**2 - (r - R) ** 2)) / r)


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
    return np.asarray(D, dtype=float) + _sqrt(L**2 - (r - R) ** 2)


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
    return np.mean(np.asarray(d, dtype=float), axis=-1) + _sqrt(L**2 - (R - r) ** 2)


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


# ---------------------------------------------------------------------------------------------
# Eq 10: velocity, A U_dot = B V_dot
# ---------------------------------------------------------------------------------------------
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
    ca, sa, cb, sb = _trig(alpha, beta)
    return {"a": ca * cb, "b": sa * sb, "c": ca * sb, "d": cb * sb, "e": sa * cb, "f": ca * sb}


def _stack33(entries) -> np.ndarray:
    flat = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in entries))
    return np.stack(flat, axis=-1).reshape(*flat[0].shape, 3, 3)


def A_printed(alpha, beta, z, d, *, r: float) -> np.ndarray:  # noqa: N802 - the paper\'s symbol
    """The A matrix of eq (10) as printed, (..., 3, 3) [m], rows in the paper's leg order.

    Printed::

        A = diag(r f + z - d_1,  0.5 r f - d_2 + z + 0.866 r sin a,  0.5 r f - d_3 + z - 0.866 r sin a)

    A_ii is the vertical rise a_iz - d_i of leg i (compare eq 1: a_1z = z + r f), i.e. our
    normalisation (:mod:`puu_pin.kinematics.jacobians`); B's z column (B_3 = A_11) confirms that B is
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
    ca, sa, _cb, sb = _trig(alpha, beta)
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
    ca, sa, cb, sb = _trig(alpha, beta)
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
