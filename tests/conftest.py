import signal
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import puu_pin

# The interrupt tests press Ctrl-C as a terminal does. A runner started as a background job of
# a shell without job control (`cmd &` in a script) has SIGINT ignored, and Python then leaves it
# ignored in this process and in every child: the commands would rightly not stop, and those
# tests would fail for the runner's sake. The suite takes SIGINT as a foreground run has it.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session", params=["2R1T", "3T"])
def robot(request):
    return puu_pin.load(mobility=request.param)


@pytest.fixture(scope="session")
def robot_2r1t():
    return puu_pin.load()


def coords_kw(robot, c):
    """Independent coordinates (..., 3) as the keyword arguments of Robot.ik."""
    return dict(zip(robot.coordinates, np.asarray(c).T, strict=True))


def random_coordinates(robot, n, seed=0, span=1.0):
    """Seeded random independent coordinates, reachable ones only (within limits)."""
    rng = np.random.default_rng(seed)
    design = robot.design
    z0 = design.home_height
    out = []
    while sum(len(o) for o in out) < n:
        m = 4 * n
        if design.mobility == "2R1T":
            c = np.stack(
                [
                    rng.uniform(-0.6, 0.6, m) * span,
                    rng.uniform(-0.6, 0.6, m) * span,
                    z0 + rng.uniform(-0.05, 0.05, m) * span,
                ],
                axis=-1,
            )
        else:
            c = np.stack(
                [
                    rng.uniform(-0.04, 0.04, m) * span,
                    rng.uniform(-0.04, 0.04, m) * span,
                    z0 + rng.uniform(-0.05, 0.05, m) * span,
                ],
                axis=-1,
            )
        _, ok = robot.ik(on_unreachable="nan", **dict(zip(robot.coordinates, c.T, strict=True)))
        out.append(c[ok])
    return np.concatenate(out)[:n]
