"""Eqs 1-3 of the paper: the inverse kinematics of the platform, as printed and as read.

d_i [m] of each leg for the platform pose (alpha, beta [rad], z of O' [m]); conventions, leg
labelling and the meaning of ``*_printed`` / ``*_reading`` in :mod:`puu_pin.paper.notation`.
"""

from __future__ import annotations

import numpy as np

from puu_pin.paper.notation import LEGS_EQ1_3, PRINTED_SQRT3_2, SQRT3_2, nan_sqrt, to_conventions, trig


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
    ca, sa, _cb, sb = trig(alpha, beta)
    return r * ca * sb + z - nan_sqrt(L**2 - (r * ca - R) ** 2 + (r * sa * sb) ** 2)


def eq2_printed(alpha, beta, z, *, r: float, R: float, L: float):
    """Eq (2) as printed: d_2 [m] of the paper's leg 2 (``CONVENTIONS`` leg 3, phi = 240 deg).

    Printed::

        d_2 = 0.5 r cos a sin b - 0.866 r sin a + z
              - sqrt(L^2 - (0.5R - 0.5r cos a)^2 + (0.866R - 0.5r sin a sin b - 0.866r cos a)^2)   (2)

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, _cb, sb = trig(alpha, beta)
    k = PRINTED_SQRT3_2
    root = nan_sqrt(L**2 - (0.5 * R - 0.5 * r * ca) ** 2 + (k * R - 0.5 * r * sa * sb - k * r * ca) ** 2)
    return 0.5 * r * ca * sb - k * r * sa + z - root


def eq3_printed(alpha, beta, z, *, r: float, R: float, L: float):
    """Eq (3) as printed: d_3 [m] of the paper's leg 3 (``CONVENTIONS`` leg 2, phi = 120 deg).

    Printed::

        d_3 = 0.5 r cos a sin b + 0.866 r sin a + z
              - sqrt(L^2 - (0.5R - 0.5r cos a)^2 + (0.866r cos a - 0.866R - 0.5r sin a sin b)^2)   (3)

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, _cb, sb = trig(alpha, beta)
    k = PRINTED_SQRT3_2
    root = nan_sqrt(L**2 - (0.5 * R - 0.5 * r * ca) ** 2 + (k * r * ca - k * R - 0.5 * r * sa * sb) ** 2)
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
    ca, sa, cb, sb = trig(alpha, beta)
    return -r * ca * sb + z - nan_sqrt(L**2 - ((r * cb - R) ** 2 + (r * sa * sb) ** 2))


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
    ca, sa, cb, sb = trig(alpha, beta)
    k = SQRT3_2
    root = nan_sqrt(L**2 - ((0.5 * R - 0.5 * r * cb) ** 2 + (k * R - 0.5 * r * sa * sb - k * r * ca) ** 2))
    return 0.5 * r * ca * sb - k * r * sa + z - root


def eq3_reading(alpha, beta, z, *, r: float, R: float, L: float):
    """Reading of eq (3): d_3 [m] of the paper's leg 3 (``CONVENTIONS`` leg 2, phi = 120 deg).

    Read as::

        d_3 = 0.5 r cos a sin b + (sqrt3/2) r sin a + z
              - sqrt(L^2 - [(0.5R - 0.5r cos b)^2 + ((sqrt3/2)r cos a - (sqrt3/2)R - 0.5r sin a sin b)^2])

    Changes as in :func:`eq2_reading`. No parasitic motion.

    Args and returns as :func:`eq1_printed`.
    """
    ca, sa, cb, sb = trig(alpha, beta)
    k = SQRT3_2
    root = nan_sqrt(L**2 - ((0.5 * R - 0.5 * r * cb) ** 2 + (k * r * ca - k * R - 0.5 * r * sa * sb) ** 2))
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
