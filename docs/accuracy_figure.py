"""Draw docs/accuracy_deflection.png: the tip deflection of the default design under the default thrust.

Run: python docs/accuracy_figure.py. The thrust is the default load's (the process model in human
cortical bone at 3 mm/s, 1000 rpm, the design's 3.5 mm bit: DrillingLoad.default); ``--constant-load``
draws the former 30 N. It acts on the bit along -k (k the drill axis), actuators 1e7 N/m each (the
documented ASSUMPTION), legs rigid or elastic aluminium (70 GPa). Past the small-deflection model
(tip displacement over 1 % of the leg length) a curve has a gap.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import puu_pin
from puu_pin.dynamics import DrillingLoad
from puu_pin.report.plots.accuracy import deflection_figure
from puu_pin.report.plots.canvas import save

OUT = Path(__file__).with_name("accuracy_deflection.png")


def main() -> None:
    """Compute the deflections, print the home values and save the figure."""
    robot = puu_pin.load()
    load = DrillingLoad.constant() if "--constant-load" in sys.argv else DrillingLoad.default(robot.design)
    thrust = load.thrust
    print(f"thrust {thrust:.4g} N from the {load.source}")
    tip_home, _ = robot.drill_tip(np.zeros(3))
    s = np.linspace(-0.5, 0.5, 41)
    d = robot.tool_ik(np.full(s.shape, tip_home[2]), alpha=s, beta=np.zeros_like(s))
    _, rot = robot.drill_tip(d)
    wrench = np.concatenate([-thrust * rot[:, :, 2], np.zeros((len(s), 3))], axis=1)
    home_wrench = wrench[len(s) // 2]
    deflections, home = {}, {}
    for legs in ("rigid", "elastic"):
        deflections[legs] = robot.tip_deflection(d, wrench, legs=legs, on_large="nan")
        inside = np.isfinite(deflections[legs][:, 0])
        print(f"{legs}: inside the small-deflection model up to |alpha| = {np.abs(s[inside]).max():.3g} rad")
        home[legs] = robot.tip_deflection(np.zeros(3), home_wrench, legs=legs)
        print(f"{legs}: home deflection {home[legs][:3] * 1e6} um, rotation {home[legs][3:] * 1e6} urad")
    save(deflection_figure(s, deflections, home, thrust), OUT)


if __name__ == "__main__":
    main()
