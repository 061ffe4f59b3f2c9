"""Heat of a drilling run in the bone: the cutting power entering at the moving tip.

The power P = torque * omega + thrust * feed [W] (omega the spindle speed [rad/s], feed the tip's
speed along the hole) enters the bone, times ``heat_fraction``, over the drill's cross-section at
the tip's depth; :func:`puu_pin.process.conduct` carries it through the bone (axisymmetric about
the hole, cortical bone's properties throughout, the drilled volume not removed) during the run
and a cooling time after it. ``heat_fraction = 1`` (default) is the upper bound: all the cutting
work heats the bone, none leaves with the chips, the drill or irrigation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puu_pin.exceptions import InvalidValueError
from puu_pin.process import NECROSIS_CEM43, BoneThermal, Grid, ThermalResult, conduct

DEFAULT_PROPERTIES = BoneThermal()

HEAT_LIMITS = {
    "cool_time": (0.0, 600.0),
    "radius": (1e-3, 0.05),
    "dr": (1e-5, 1e-3),
    "dz": (1e-5, 1e-3),
    "dt": (1e-4, 1.0),
    "margin": (1e-4, 0.02),
    "threshold_cem43": (1e-6, 1e6),
}
"""Accepted ranges of :class:`HeatOptions` (SI); the grid is also held to 200 000 cells."""

MAX_HEAT_STEPS = 100_000
"""Most time steps of one heat solve."""


@dataclass(frozen=True)
class HeatOptions:
    """Grid, time step and assumptions of the heat solve (SI).

    Attributes:
        heat_fraction: Share of the cutting power that enters the bone (1 = upper bound).
        cool_time: Time simulated after the run [s].
        radius: Outer radius of the bone cylinder, held at body temperature [m].
        dr, dz: Cell size [m]; dt: time step [s].
        margin: Bone modelled before the entry and past the deepest tip [m].
        threshold_cem43: Dose of thermal necrosis [CEM43 min] (Eriksson & Albrektsson 1983).
        properties: Bone thermal properties.
    """

    heat_fraction: float = 1.0
    cool_time: float = 20.0
    radius: float = 8e-3
    dr: float = 0.125e-3
    dz: float = 0.25e-3
    dt: float = 0.02
    margin: float = 3e-3
    threshold_cem43: float = NECROSIS_CEM43
    properties: BoneThermal = DEFAULT_PROPERTIES

    def __post_init__(self) -> None:
        if not 0 <= self.heat_fraction <= 1:
            raise InvalidValueError("HeatOptions.heat_fraction", self.heat_fraction, "a fraction in [0, 1]")
        for name, (low, high) in HEAT_LIMITS.items():
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
                raise InvalidValueError(f"HeatOptions.{name}", value, f"a number in [{low:g}, {high:g}] (SI)")


@dataclass
class HeatFigures:
    """What the heat did (SI; temperatures in degC).

    Attributes:
        temperature_max_c: Highest temperature at the hole wall (the first ring outside the drill).
        necrosis_radius: Largest distance from the hole's axis where the dose reached the
            threshold [m] (0 when nowhere).
        cem43_wall: Largest dose at the hole wall [CEM43 min].
        heat_in, heat_stored, heat_lost: [J].
        thermal: The full solution (grid, end and peak temperatures, dose).
        threshold: The necrosis threshold used [CEM43 min].
    """

    temperature_max_c: float
    necrosis_radius: float
    cem43_wall: float
    heat_in: float
    heat_stored: float
    heat_lost: float
    thermal: ThermalResult
    threshold: float = NECROSIS_CEM43


def heat_of_run(
    t: np.ndarray,
    depth: np.ndarray,
    power: np.ndarray,
    diameter: float,
    options: HeatOptions | None = None,
) -> HeatFigures:
    """The temperature field of a run from its tip depths [m] and cutting powers [W] over time [s]."""
    opt = options or HeatOptions()
    s_max = float(np.max(depth))
    z0, z1 = -opt.margin, max(s_max, 0.0) + opt.margin
    nz = max(math.ceil((z1 - z0) / opt.dz), 2)
    nr = max(math.ceil(opt.radius / opt.dr), 4)
    grid = Grid.uniform(opt.radius, nr, z0, z1, nz)
    a = 0.5 * diameter
    inside = grid.r < a
    if not inside.any():
        inside[0] = True
    ring_share = np.where(inside, grid.volume[0] / grid.volume[0][inside].sum(), 0.0)
    wall = int(np.argmax(~inside))
    duration = float(t[-1]) + opt.cool_time
    steps = max(math.ceil(duration / opt.dt), 1)
    if steps > MAX_HEAT_STEPS:
        raise InvalidValueError(
            "HeatOptions.dt", opt.dt, f"at most {MAX_HEAT_STEPS} steps over {duration:.4g} s"
        )
    tt = np.arange(steps + 1) * (duration / steps)
    # the run's power and depth averaged over each thermal step (the energy is kept exactly)
    energy = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    e_steps = np.diff(np.interp(tt, t, energy, right=energy[-1])) * opt.heat_fraction
    tip = np.interp(0.5 * (tt[1:] + tt[:-1]), t, depth)
    layer = np.clip(np.searchsorted(grid.z_edges, tip) - 1, 0, nz - 1)
    in_bone = tip >= 0.0  # no heat in the air before the entry

    def cell_power(k: int, tk: float) -> np.ndarray:
        q = np.zeros((nz, nr))
        if in_bone[k - 1] and e_steps[k - 1] > 0:
            q[layer[k - 1]] = ring_share * e_steps[k - 1] / (tt[k] - tt[k - 1])
        return q

    res = conduct(grid, tt, cell_power, opt.properties, ends="body")
    dosed = res.cem43 >= opt.threshold_cem43
    radius = float(grid.r_edges[1:][dosed.any(axis=0)].max()) if dosed.any() else 0.0
    return HeatFigures(
        float(res.peak_c[:, wall].max()),
        radius,
        float(res.cem43[:, wall].max()),
        res.heat_in,
        res.heat_stored,
        res.heat_lost,
        res,
        opt.threshold_cem43,
    )
