"""The bone-drilling process: cutting forces fitted to published data, heat, thermal dose.

No robot here: :func:`forces` (thrust and torque of a twist drill in a named bone or a CT
density), :func:`fit_report`, :func:`cem43` and the axisymmetric conduction solver
:func:`conduct`. :mod:`puu_pin.drilling` drives them along a hole on the robot; the dynamics take
:func:`forces` through :class:`puu_pin.dynamics.DrillingLoad`.
"""

from puu_pin.process.density import CANCELLOUS_DENSITY, CORTICAL_HU, DensityRelation, strength_scale
from puu_pin.process.dose import BREAKPOINT_C, NECROSIS_CEM43, cem43, dose_rate
from puu_pin.process.fit_report import FitReport, FitRow, fit_report
from puu_pin.process.forces import (
    DEFAULT_BONE,
    DEFAULT_SPEED_RPM,
    THRUST_DIAMETER_EXPONENT,
    TORQUE_DIAMETER_EXPONENT,
    ForceFit,
    fits,
    forces,
    materials,
    table_of,
)
from puu_pin.process.properties import BODY_TEMPERATURE_C, CORTICAL_DENSITY, BoneThermal
from puu_pin.process.tables import ForceTable, parse_table, tables
from puu_pin.process.thermal import Grid, ThermalResult, conduct, line_source_rise

__all__ = [
    "BODY_TEMPERATURE_C",
    "BREAKPOINT_C",
    "CANCELLOUS_DENSITY",
    "CORTICAL_DENSITY",
    "CORTICAL_HU",
    "DEFAULT_BONE",
    "DEFAULT_SPEED_RPM",
    "NECROSIS_CEM43",
    "THRUST_DIAMETER_EXPONENT",
    "TORQUE_DIAMETER_EXPONENT",
    "BoneThermal",
    "DensityRelation",
    "FitReport",
    "FitRow",
    "ForceFit",
    "ForceTable",
    "Grid",
    "ThermalResult",
    "cem43",
    "conduct",
    "dose_rate",
    "fit_report",
    "fits",
    "forces",
    "line_source_rise",
    "materials",
    "parse_table",
    "strength_scale",
    "table_of",
    "tables",
]
