"""Draw docs/mobility.png: the constraint wrenches of the legs, seen from above, at home.

Run: python docs/mobility_figure.py (needs puu_pin and matplotlib). Left, the 2R1T layout: each
leg (P-R-S) transmits a force through its distal U centre a_i along the tangent t_i. Right, the
3T layout: each leg transmits a couple along its leg direction s_i (drawn as its horizontal part;
the vertical part is labelled).
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from puu_pin import Design
from puu_pin.kinematics.legs import LEG_ANGLES

OUT = Path(__file__).with_name("mobility.png")


def _base(ax, design: Design) -> None:
    theta = np.linspace(0.0, 2.0 * math.pi, 200)
    R, r = design.R * 1e3, design.r * 1e3
    ax.plot(R * np.cos(theta), R * np.sin(theta), color="0.75", lw=1, ls="--")
    ax.fill(r * np.cos(theta), r * np.sin(theta), color="#33a65a", alpha=0.25)
    for k, phi in enumerate(LEG_ANGLES):
        u = np.array([math.cos(phi), math.sin(phi)])
        ax.plot(*zip(R * u, r * u, strict=True), color="#f08c1a", lw=4, solid_capstyle="round")
        ax.plot(*(R * u), "s", color="#2659bf", ms=9)
        ax.plot(*(r * u), "o", color="0.15", ms=6)
        ax.annotate(f"leg {k + 1}", R * u * 1.18, ha="center", va="center", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-110, 110)
    ax.set_ylim(-105, 105)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.grid(alpha=0.2)


def main() -> None:
    """Draw the figure and write it beside this script."""
    design = Design()
    r = design.r * 1e3
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 5.8))
    _base(left, design)
    _base(right, design)
    for phi in LEG_ANGLES:
        u = np.array([math.cos(phi), math.sin(phi)])
        t = np.array([-math.sin(phi), math.cos(phi)])
        a = r * u
        left.annotate(
            "", a + 28 * t, a - 28 * t, arrowprops={"arrowstyle": "-|>", "color": "crimson", "lw": 2}
        )
        left.text(*(a + 36 * t + 6 * u), "$f_i$ along $t_i$", color="crimson", fontsize=8, ha="center")
        # Couple along s_i = (-cos(theta0) u_i, sin(theta0)): draw its horizontal part.
        s_h = -math.cos(design.theta0) * u
        start = a - 40 * s_h
        for length in (120, 100):  # a double arrowhead marks a couple (moment vector)
            right.annotate(
                "", start + length * s_h, start, arrowprops={"arrowstyle": "-|>", "color": "navy", "lw": 2}
            )
        right.text(*(start + 135 * s_h), "$m_i$ along $s_i$", color="navy", fontsize=8, ha="center")
    left.set_title(
        "2R1T: each leg is P-R-S; its constraint wrench is a force\n"
        "through the distal U centre along $t_i$. Three such forces block\n"
        "$v_x, v_y, \\omega_z$; free: $\\omega_x, \\omega_y, v_z$ (x, y, $\\gamma$ parasitic)",
        fontsize=9,
    )
    right.set_title(
        "3T: parallel inner / outer U axes; each leg's constraint wrench\n"
        f"is a couple along $s_i$ (double arrow; horizontal part shown, vertical\n"
        f"part sin$\\theta_0$ = {math.sin(design.theta0):.2f}). Three independent couples block all "
        "rotations",
        fontsize=9,
    )
    fig.suptitle(
        "Constraint wrenches of the 3-PUU legs at home, seen from above (default design)", fontsize=11
    )
    fig.tight_layout(rect=(0, 0.02, 1, 0.97))
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
