"""Draw docs/accuracy_deflection.png: the tip deflection of the default design under a 30 N thrust.

Run: python docs/accuracy_figure.py. The thrust acts on the bit along -k (k the drill axis),
actuators 1e7 N/m each (the documented ASSUMPTION), legs rigid or elastic aluminium (70 GPa).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import puu_pin
from puu_pin.report.plots.accuracy import deflection_figure
from puu_pin.report.plots.canvas import save

OUT = Path(__file__).with_name("accuracy_deflection.png")
THRUST = 30.0


def main() -> None:
    """Compute the deflections, print the home values and save the figure."""
    robot = puu_pin.load()
    tip_home, _ = robot.drill_tip(np.zeros(3))
    s = np.linspace(-0.5, 0.5, 41)
    d = robot.tool_ik(np.full(s.shape, tip_home[2]), alpha=s, beta=np.zeros_like(s))
    _, rot = robot.drill_tip(d)
    wrench = np.concatenate([-THRUST * rot[:, :, 2], np.zeros((len(s), 3))], axis=1)
    home_wrench = wrench[len(s) // 2]
    deflections, home = {}, {}
    for legs in ("rigid", "elastic"):
        deflections[legs] = robot.tip_deflection(d, wrench, legs=legs)
        home[legs] = robot.tip_deflection(np.zeros(3), home_wrench, legs=legs)
        print(f"{legs}: home deflection {home[legs][:3] * 1e6} um, rotation {home[legs][3:] * 1e6} urad")
    save(deflection_figure(s, deflections, home, THRUST), OUT)


if __name__ == "__main__":
    main()
