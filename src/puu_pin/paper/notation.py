"""The notation of the paper's kinematics: its constants, leg labellings and shared helpers.

Fernandes & Selvakumar (RoSMa 2018), Sections 3-4. Every printed equation (eqs 1-9, eq 10 with
its A and B matrices and the abbreviations a..f) is implemented twice, one module per group
(:mod:`~puu_pin.paper.ik_equations` eqs 1-3, :mod:`~puu_pin.paper.tool_equations` eqs 4-6,
:mod:`~puu_pin.paper.fk_equations` eqs 7-9, :mod:`~puu_pin.paper.velocity_equations` eq 10),
pure numpy on plain numbers:

* ``*_printed``: the formula exactly as printed, symbol for symbol, including its typos and the
  rounded decimals (0.866, 0.48, 0.64, 0.644). Nothing is fixed, even where the result is
  meaningless (NaN from ``acos`` of a number above 1, a leg that closes with ``+`` under the
  root); the docstring quotes the equation.
* ``*_reading``: the documented reading of what the equation evidently meant, with each change
  named. The readings keep the paper's model: the platform centre stays on the z axis and does
  not turn about z, i.e. they neglect the parasitic motion (x, y, gamma) of the 2R1T platform.
  The exact model is :mod:`puu_pin.kinematics` (its IK, FK and velocity maps);
  :mod:`puu_pin.paper.kinematic_checks` measures both against it.

Units and conventions. Every function takes SI (m, rad) and returns SI. The paper's symbols keep
their names (``r``, ``R``, ``L``, ``d``, ``D``, ``Z``, ``z_1`` ...). Its angles alpha, beta and
its z are those of ``CONVENTIONS.md`` (R = Rx(alpha) Ry(beta), z the height of O' with
z = z0 = L sin(theta0) at home, the paper's "z = 65.77 mm"), and its d_i is ours: the slider
position along +z from home (the corrected eqs 1-3 give d = 0 at home and dd_i/dz = 1).

Leg labelling. The paper never states its leg numbering in the text, and its equations do not
agree on it. Eqs 2-3 (and B, derived from them, see
:func:`~puu_pin.paper.velocity_equations.B_printed`) put leg 2 where joint 2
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


def trig(alpha, beta) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """cos(alpha), sin(alpha), cos(beta), sin(beta) of angles [rad], as float arrays."""
    a = np.asarray(alpha, dtype=float)
    b = np.asarray(beta, dtype=float)
    return np.cos(a), np.sin(a), np.cos(b), np.sin(b)


def nan_sqrt(x) -> np.ndarray:
    """The square root, NaN where ``x`` is negative (no warning)."""
    # The printed radicands go negative on purpose-free inputs; NaN marks that, without a warning.
    with np.errstate(invalid="ignore"):
        return np.sqrt(x)
