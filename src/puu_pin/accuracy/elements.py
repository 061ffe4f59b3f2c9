"""The elastic elements of a leg: material, section, beam compliance, actuator and U-joint springs.

ASSUMPTION (stated wherever it is used): the legs are solid round aluminium bars, Young's modulus
70 GPa and Poisson's ratio 0.33; the design gives only their radius, length and density
(``leg_radius``, ``leg_length``, ``link_density``). Both are parameters with these defaults.

ASSUMPTION: the actuator axial stiffness defaults to 1e7 N/m, the order of a small ball-screw
linear stage (screw, nut and bearings in series); pass the measured value of the real actuator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puu_pin.design import Design
from puu_pin.exceptions import AccuracyError

YOUNGS_MODULUS = 70e9
"""ASSUMPTION: Young's modulus of the leg material [Pa] (aluminium)."""

POISSON_RATIO = 0.33
"""ASSUMPTION: Poisson's ratio of the leg material (aluminium)."""

ACTUATOR_STIFFNESS = 1e7
"""ASSUMPTION: default axial stiffness of each linear actuator [N/m]."""


def _positive(name: str, value: object) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise AccuracyError(name, value, "a finite positive number") from None
    if not math.isfinite(v) or v <= 0.0:
        raise AccuracyError(name, value, "a finite positive number")
    return v


def actuator_stiffnesses(value: object) -> np.ndarray:
    """Per-leg actuator axial stiffness (3,) [N/m] from a scalar or one value per leg.

    Raises:
        AccuracyError: Non-numeric, non-finite or non-positive values, or not 1 or 3 of them.
    """
    arr = np.atleast_1d(np.asarray(value, dtype=object))
    if arr.ndim != 1 or arr.size not in (1, 3):
        raise AccuracyError(
            "actuator_stiffness", value, "a positive number [N/m] or three of them, one per leg"
        )
    k = np.array([_positive("actuator_stiffness", v) for v in arr])
    return np.broadcast_to(k, (3,)).copy()


@dataclass(frozen=True)
class LegSection:
    """The elastic constants of one leg, a solid round bar between its two U-joint centres.

    Attributes:
        length: Beam length L, U-joint centre to centre [m].
        axial: Axial stiffness EA/L [N/m].
        EI: Bending rigidity E pi r^4 / 4 [N m^2].
        GJ: Torsional rigidity G pi r^4 / 2 [N m^2].
    """

    length: float
    axial: float
    EI: float
    GJ: float

    @classmethod
    def of(
        cls, design: Design, youngs_modulus: float = YOUNGS_MODULUS, poisson_ratio: float = POISSON_RATIO
    ) -> LegSection:
        """The section of the design's legs for a material (defaults: the aluminium ASSUMPTION)."""
        E = _positive("youngs_modulus", youngs_modulus)
        nu = float(poisson_ratio)
        if not math.isfinite(nu) or not -1.0 < nu < 0.5:
            raise AccuracyError("poisson_ratio", poisson_ratio, "a number in (-1, 0.5)")
        rad, L = design.leg_radius, design.leg_length
        G = E / (2.0 * (1.0 + nu))
        area = math.pi * rad**2
        inertia = math.pi * rad**4 / 4.0
        return cls(L, E * area / L, E * inertia, G * 2.0 * inertia)

    def compliance(self) -> np.ndarray:
        """6x6 compliance of the beam's distal end (clamped proximal end), beam frame, z along it.

        Ordered (linear, angular); the load is (force, moment) at the distal end. Euler-Bernoulli
        cantilever: a force F_x gives F_x L^3 / 3EI along x and F_x L^2 / 2EI about +y.
        """
        L, EI = self.length, self.EI
        c = np.zeros((6, 6))
        c[0, 0] = c[1, 1] = L**3 / (3.0 * EI)
        c[2, 2] = 1.0 / self.axial
        c[3, 3] = c[4, 4] = L / EI
        c[5, 5] = L / self.GJ
        c[0, 4] = c[4, 0] = L**2 / (2.0 * EI)
        c[1, 3] = c[3, 1] = -(L**2) / (2.0 * EI)
        return c


def joint_compliances(value: object) -> tuple[float, float]:
    """(linear [m/N], angular [rad/(N m)]) compliance of every U-joint centre, from a pair.

    Raises:
        AccuracyError: Not two finite non-negative numbers.
    """
    try:
        lin, ang = (float(v) for v in value)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise AccuracyError(
            "joint_compliance", value, "a pair (linear m/N, angular rad/(N m)) of non-negative numbers"
        ) from None
    if not (math.isfinite(lin) and math.isfinite(ang)) or lin < 0 or ang < 0:
        raise AccuracyError(
            "joint_compliance", value, "a pair (linear m/N, angular rad/(N m)) of non-negative numbers"
        )
    return lin, ang
