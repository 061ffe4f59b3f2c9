"""Draw docs/accuracy_budget.png: the tip error budget over the drill tilts and along the study's hole.

Run: python docs/accuracy_budget_figure.py. The default load's thrust (the process model in human
cortical bone at 3 mm/s, 1000 rpm, the design's bit: DrillingLoad.default), +-10 um actuator error,
+-0.1 mm on every offset, length and zero, +-1 mrad rail tilts; elastic aluminium legs, 1e7 N/m
actuators (the documented ASSUMPTIONS). The deflection map is blank where the thrust takes the tip
past the small-deflection model.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import puu_pin
from puu_pin.accuracy.maps import tilt_grid, tip_error_map
from puu_pin.analysis import plan_drilling
from puu_pin.analysis.holes import STUDY_HOLE
from puu_pin.dynamics import DrillingLoad
from puu_pin.report.plots.accuracy import budget_figure
from puu_pin.report.plots.canvas import save

OUT = Path(__file__).with_name("accuracy_budget.png")


def main() -> None:
    """Compute the maps, print the headline numbers and save the figure."""
    robot = puu_pin.load()
    alpha, beta, d = tilt_grid(robot, 21)
    grid = tip_error_map(robot, d)
    plan = plan_drilling(robot, *STUDY_HOLE)
    along = tip_error_map(robot, plan.d)
    print(
        f"tilt grid: RMS {np.nanmin(grid.position_rms) * 1e6:.0f}.."
        f"{np.nanmax(grid.position_rms) * 1e6:.0f} um"
    )
    print(f"tilt grid: deflection up to {np.nanmax(grid.deflection) * 1e6:.0f} um")
    outside = grid.reachable & ~np.isfinite(grid.deflection)
    print(f"tilt grid: {outside.sum()} of {grid.reachable.sum()} reachable cells past the linear model")
    print(
        f"plan: RMS {along.position_rms.max() * 1e6:.0f} um, deflection {along.deflection.max() * 1e6:.1f} um"
    )
    print(
        f"plan: worst case {along.budget.position_worst.max() * 1e6:.0f} um; "
        f"largest term {along.budget.largest()}"
    )
    thrust = DrillingLoad.default(robot.design).thrust
    caption = (
        f"{thrust:.4g} N thrust (process model), +-10 um actuators, +-0.1 mm offsets/lengths/zeros, "
        "+-1 mrad rail tilts (uniform); elastic Al legs, 1e7 N/m actuators"
    )
    fig = budget_figure(alpha, beta, grid, plan.tip_depth, along, caption)
    save(fig, OUT)


if __name__ == "__main__":
    main()
