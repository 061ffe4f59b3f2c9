"""Thrust and torque of a twist drill in bone, fitted to the shipped measurements.

Model (mechanistic form of metal drilling, a power law in the chip load):

    thrust = K_T (D / D0)^0.8 (h / h0)^b_T,    torque = K_Q (D / D0)^1.8 (h / h0)^b_Q,

h = feed / (speed_rpm / 60) the feed per revolution [m], D the drill diameter, (D0, h0) the
table's reference (its mean diameter and feed per revolution). K and b are fitted per table by
least squares on the logarithms. The tables vary the spindle speed at one feed and one diameter,
so b is the data's exponent of the feed per revolution: the speed enters only through h.

ASSUMPTION, labelled wherever used: the diameter exponents 0.8 (thrust) and 1.8 (torque) are
M. C. Shaw and C. J. Oxford's for twist drills in metals ("On the drilling of metals 2 - the
torque and thrust in drilling", Transactions of the ASME 79, 139-148, 1957); no shipped table
varies the diameter. Outside a table's feeds, speeds and diameters the fit extrapolates: the
report gives each table's range.

Named materials: ``human_cortical`` and ``synthetic_femur`` (MacAvelia et al. 2012),
``bovine_cortical`` (Orelaja et al. 2020, feed assumed, see its file), ``cancellous`` (human
cortical scaled by the density relation at :data:`~puu_pin.process.density.CANCELLOUS_DENSITY`).
A number (or array) instead of a name is a CT number [HU]: human cortical scaled by the density
relation, zero below its bone threshold.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from puu_pin.exceptions import InvalidValueError
from puu_pin.process.density import CANCELLOUS_DENSITY, DensityRelation, strength_scale
from puu_pin.process.tables import ForceTable, tables

THRUST_DIAMETER_EXPONENT = 0.8
"""ASSUMPTION: thrust ~ D^0.8 (Shaw & Oxford 1957, metals)."""
TORQUE_DIAMETER_EXPONENT = 1.8
"""ASSUMPTION: torque ~ D^1.8 (Shaw & Oxford 1957, metals)."""

DEFAULT_BONE = "human_cortical"
"""The bone of every default load: the robot drills human femoral and long bones (the paper's
purpose), whose femoral shaft is MacAvelia et al. 2012's human cortical table."""

DEFAULT_SPEED_RPM = 1000.0
"""Spindle speed of every default load and run [rpm]: the lowest speed of both shipped tables
(MacAvelia et al. 2012: 1000, 1250, 1500 rpm; Orelaja et al. 2020: 1000, 1500 rpm), so the default
needs no extrapolation in speed, and the one of the three with the largest measured thrust and
torque (the forces fall with speed), the conservative choice for the robot's loads."""

DERIVED = {"cancellous": ("human_cortical", CANCELLOUS_DENSITY)}
"""Materials defined through the density relation: name -> (fitted material, density [kg/m^3])."""

LIMITS = {
    "feed": (1e-5, 0.05, "m/s"),
    "speed_rpm": (50.0, 100_000.0, "rpm"),
    "diameter": (0.3e-3, 12e-3, "m"),
}
"""Accepted ranges of the inputs of :func:`forces` (drilling bone, not a model's validity)."""


@dataclass(frozen=True)
class ForceFit:
    """The fitted law of one table (SI).

    Attributes:
        material, table: Material and file names.
        h0, d0: Reference feed per revolution [m] and diameter [m].
        thrust_k, thrust_b: K_T [N] and the feed-per-revolution exponent of the thrust.
        torque_k, torque_b: K_Q [N m] and the exponent of the torque.
    """

    material: str
    table: str
    h0: float
    d0: float
    thrust_k: float
    thrust_b: float
    torque_k: float
    torque_b: float

    def evaluate(self, feed, speed_rpm, diameter) -> tuple[np.ndarray, np.ndarray]:
        """(thrust [N], torque [N m]) of the law, broadcast over the inputs."""
        h = np.asarray(feed, dtype=float) / (np.asarray(speed_rpm, dtype=float) / 60.0)
        dd = np.asarray(diameter, dtype=float) / self.d0
        thrust = self.thrust_k * dd**THRUST_DIAMETER_EXPONENT * (h / self.h0) ** self.thrust_b
        torque = self.torque_k * dd**TORQUE_DIAMETER_EXPONENT * (h / self.h0) ** self.torque_b
        return thrust, torque


def _fit_power(h: np.ndarray, y: np.ndarray, h0: float) -> tuple[float, float]:
    """K, b of y = K (h / h0)^b by least squares on the logarithms."""
    a = np.column_stack([np.ones_like(h), np.log(h / h0)])
    (log_k, b), *_ = np.linalg.lstsq(a, np.log(y), rcond=None)
    return float(math.exp(log_k)), float(b)


def fit_table(table: ForceTable) -> ForceFit:
    """The law fitted to one table (diameters normalised by the assumed exponents first)."""
    h = table.feed / (table.speed_rpm / 60.0)
    h0 = float(np.exp(np.mean(np.log(h))))
    d0 = float(np.exp(np.mean(np.log(table.diameter))))
    dd = table.diameter / d0
    tk, tb = _fit_power(h, table.thrust / dd**THRUST_DIAMETER_EXPONENT, h0)
    qk, qb = _fit_power(h, table.torque / dd**TORQUE_DIAMETER_EXPONENT, h0)
    return ForceFit(table.material, table.name, h0, d0, tk, tb, qk, qb)


@functools.lru_cache(maxsize=1)
def fits() -> dict[str, ForceFit]:
    """The fitted law of every shipped material, by material name."""
    return {t.material: fit_table(t) for t in tables()}


def materials() -> tuple[str, ...]:
    """Every named material :func:`forces` accepts."""
    return (*fits(), *DERIVED)


def table_of(bone=DEFAULT_BONE) -> str:
    """The shipped table (file stem, e.g. ``macavelia2012``) :func:`forces` fits ``bone``'s forces to.

    A material defined by density (:data:`DERIVED`) or a CT number [HU] scales another material's
    fit: its table, with ``"scaled by density"``.

    Raises:
        InvalidValueError: An unknown material.
    """
    if not isinstance(bone, str):
        return f"{fits()['human_cortical'].table}, scaled by density"
    if bone in DERIVED:
        return f"{fits()[DERIVED[bone][0]].table}, scaled by density"
    if bone not in fits():
        raise InvalidValueError("bone", bone, f"one of {', '.join(materials())}, or CT numbers [HU]")
    return fits()[bone].table


def _check(name: str, value) -> np.ndarray:
    low, high, unit = LIMITS[name]
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < low) or np.any(a > high):
        raise InvalidValueError(name, value, f"finite values in [{low:g}, {high:g}] {unit}")
    return a


def forces(
    feed,
    speed_rpm,
    diameter,
    bone=DEFAULT_BONE,
    density_relation: DensityRelation | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Thrust [N] and torque [N m] of a twist drill in bone.

    Args:
        feed: Feed rate along the drill axis [m/s] (scalar or array; broadcast with the rest).
        speed_rpm: Spindle speed [rpm].
        diameter: Drill diameter [m].
        bone: A material name (:func:`materials`) or CT numbers [HU] (scalar or array).
        density_relation: HU -> density relation for CT numbers (default :class:`DensityRelation`).

    Returns:
        (thrust, torque) as float arrays of the broadcast shape (0-d for scalars).

    Raises:
        InvalidValueError: An input outside :data:`LIMITS`, an unknown material, a bad CT number.
    """
    f, n, d = _check("feed", feed), _check("speed_rpm", speed_rpm), _check("diameter", diameter)
    if isinstance(bone, str):
        if bone in DERIVED:
            base, rho = DERIVED[bone]
            thrust, torque = fits()[base].evaluate(f, n, d)
            scale = strength_scale(rho)
            return thrust * scale, torque * scale
        if bone not in fits():
            raise InvalidValueError("bone", bone, f"one of {', '.join(materials())}, or CT numbers [HU]")
        return fits()[bone].evaluate(f, n, d)
    relation = density_relation or DensityRelation()
    hu = np.asarray(bone, dtype=float)
    scale = strength_scale(relation.density(hu)) * relation.in_bone(hu)
    thrust, torque = fits()["human_cortical"].evaluate(f, n, d)
    return thrust * scale, torque * scale
