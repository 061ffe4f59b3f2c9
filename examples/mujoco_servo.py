"""MuJoCo: the position-servo MJCF holds home and tracks the drilling feed, no controller written.

Usage: python examples/mujoco_servo.py [DIR]   (DIR holds 3puu.xml from
``puu-pin urdf --mjcf --actuators position --out DIR``; without it the file is written to a
temporary folder first). The controls are the slider target displacements [m]; MuJoCo's servos
(kp, kv in the file) do the rest. Prints the hold sag, the feed tracking error and the weld error.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

try:
    import mujoco
except ImportError:
    sys.exit("this example needs mujoco: pip install 'puu_pin[interop]'")

HOLD_SECONDS = 1.0
SETTLE_SECONDS = 0.1
"""Time after the release from rest in which the servos take up the weight [s] (not scored)."""

FEED = 0.005
"""The drill tip goes this far down the drill axis (vertical at home) [m]."""

FEED_SECONDS = 1.0


def _export(folder: Path) -> Path:
    """Write 3puu.xml (position servos) of the paper's design (the only use of puu_pin here)."""
    import puu_pin
    from puu_pin.description import write_mjcf

    write_mjcf(puu_pin.Design(), folder, actuators="position")
    return folder


def _weld_error(data) -> float:
    return float(np.max(np.abs(data.efc_pos[data.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY])))


def run(folder: Path) -> dict[str, float]:
    """Hold home, then feed; return sag [m], tracking error [m] and weld error [m or rad]."""
    model = mujoco.MjModel.from_xml_path(str(folder / "3puu.xml"))
    data = mujoco.MjData(model)
    tip = model.body("drill_tip").id
    mujoco.mj_forward(model, data)
    home = data.xpos[tip].copy()
    weld = sag = tracking = 0.0
    for k in range(round(HOLD_SECONDS / model.opt.timestep)):
        mujoco.mj_step(model, data)
        if k * model.opt.timestep >= SETTLE_SECONDS:
            weld = max(weld, _weld_error(data))
            sag = max(sag, float(np.linalg.norm(data.xpos[tip] - home)))
    steps = round((FEED_SECONDS + 0.5) / model.opt.timestep)
    for k in range(steps):
        s = min(k * model.opt.timestep / FEED_SECONDS, 1.0)
        s = s**3 * (10 - 15 * s + 6 * s * s)  # smooth start and stop
        # Equal slider displacements move the platform, and so the tip, straight down.
        data.ctrl[:] = -FEED * s
        mujoco.mj_step(model, data)
        weld = max(weld, _weld_error(data))
        tracking = max(tracking, float(np.linalg.norm(data.xpos[tip] - home + [0.0, 0.0, FEED * s])))
    return {
        "sag_m": sag,
        "tracking_m": tracking,
        "weld": weld,
        "final_depth_m": float(home[2] - data.xpos[tip][2]),
    }


def main(argv: list[str]) -> int:
    """Run on the folder given, or on the file exported to a temporary folder."""
    with tempfile.TemporaryDirectory() as scratch:
        figures = run(Path(argv[0]) if argv else _export(Path(scratch)))
    print(f"hold: drill tip sag {figures['sag_m']:.3g} m (static force / kp)")
    print(f"feed: {figures['final_depth_m'] * 1e3:.4f} mm down, tracking error {figures['tracking_m']:.3g} m")
    print(f"largest weld error after the release: {figures['weld']:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
