"""Eqs 4-6 of the paper: the inverse kinematics of the tool, as printed, root-fixed and as read.

d_i [m] for the drill direction (alpha, beta [rad]) and the tool height Z [m]. The paper defines
none of the symbols of eqs 4-6 but r; :func:`tool_symbols` gives the values we use. Conventions in
:mod:`puu_pin.paper.notation`.
"""

from __future__ import annotations

import numpy as np

from puu_pin.design import Design
from puu_pin.paper.ik_equations import ik_reading
from puu_pin.paper.notation import LEGS_EQ4_6, nan_sqrt, to_conventions, trig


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
    ca, _sa, _cb, sb = trig(alpha, beta)
    return Z - (z_1 + nan_sqrt(l**2 + (L_1 + y_1 - r * ca) ** 2) + r * sb)


def eq5_printed(Z, alpha, *, z_1: float, l: float, L_2: float, y_1: float, r: float):  # noqa: E741
    """Eq (5) as printed: d_2 [m] for the tool position.

    Printed::

        d_2 = Z - (z_1 + sqrt(l^2 + (L_2 + y_1 - r cos a)^2) - r sin a)      (5)

    Args as :func:`eq4_printed` (no beta: the printed eq 5 has none).
    """
    ca, sa, _cb, _sb = trig(alpha, 0.0)
    return Z - (z_1 + nan_sqrt(l**2 + (L_2 + y_1 - r * ca) ** 2) - r * sa)


def eq6_printed(Z, alpha, *, z_1: float, l: float, L_3: float, y_1: float, r: float):  # noqa: E741
    """Eq (6) as printed: d_3 [m] for the tool position.

    Printed::

        d_3 = Z - (z_1 + sqrt(l^2 + (L_3 + y_1 - r cos a)^2) + r sin a)      (6)

    Args as :func:`eq5_printed`.
    """
    ca, sa, _cb, _sb = trig(alpha, 0.0)
    return Z - (z_1 + nan_sqrt(l**2 + (L_3 + y_1 - r * ca) ** 2) + r * sa)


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
    ca, sa, _cb, sb = trig(alpha, beta)
    gap = s["L_1"] + s["y_1"] - design.r * ca  # L_1 = L_2 = L_3
    rise = nan_sqrt(s["l"] ** 2 - gap**2)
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
    this is :func:`puu_pin.kinematics.tool_ik`.

    Returns:
        d (..., 3) [m] in ``CONVENTIONS`` order.
    """
    ca, _sa, cb, _sb = trig(alpha, beta)
    z = np.asarray(Z, dtype=float) + design.drill_offset * ca * cb
    return ik_reading(alpha, beta, z, r=design.r, R=design.R, L=design.leg_length)
