"""pink: differential IK of the drill tip to a target, the loop closures as hard constraints.

Usage: python examples/pink_ik.py [DIR]   (DIR holds 3puu.urdf and 3puu.yaml from
``puu-pin urdf --out DIR``; without it they are written to a temporary folder first).

Each closure is a ``RelativeFrameTask`` (leg tip relative to its platform anchor, target the
identity) passed to ``solve_ik`` as a hard equality constraint, not as a cost; the QP solver is
``"proxqp"`` (the one qpsolvers finds with proxsuite installed). Prints the tip error and the
closure residual at the end.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

try:
    import pink
    from pink.tasks import FrameTask, RelativeFrameTask
except ImportError:
    sys.exit("this example needs pink: pip install 'puu_pin[interop]'")

OFFSET = np.array([0.002, -0.001, -0.005])
"""Target of the drill tip relative to its home position, world frame [m]."""

DT = 1e-2
"""Integration step of the differential IK [s]."""

STEPS = 400


def _export(folder: Path) -> Path:
    """Write 3puu.urdf and 3puu.yaml of the paper's design (the only use of puu_pin here)."""
    import puu_pin
    from puu_pin.description import write_description

    write_description(puu_pin.Design(), folder)
    return folder


def _closure_residual(model: pin.Model, data: pin.Data, q: np.ndarray, loops: list) -> float:
    pin.framesForwardKinematics(model, data, q)
    worst = 0.0
    for frame1, frame2 in loops:
        relative = data.oMf[model.getFrameId(frame1)].actInv(data.oMf[model.getFrameId(frame2)])
        worst = max(worst, float(np.max(np.abs(pin.log6(relative).vector))))
    return worst


def run(folder: Path) -> dict[str, float]:
    """Solve the IK; return the final tip error [m], closure residual and the steps used."""
    model = pin.buildModelFromUrdf(str(folder / "3puu.urdf"))
    data = model.createData()
    loops = yaml.safe_load((folder / "3puu.yaml").read_text())["closed_loop"]
    configuration = pink.Configuration(model, data, pin.neutral(model))
    target = configuration.get_transform_frame_to_world("drill_tip").copy()
    target.translation = target.translation + OFFSET
    tip = FrameTask("drill_tip", position_cost=1.0, orientation_cost=0.0)
    tip.set_target(target)
    closures = []
    for frame1, frame2 in loops:
        closure = RelativeFrameTask(frame2, frame1, position_cost=1.0, orientation_cost=1.0)
        closure.set_target(pin.SE3.Identity())
        closures.append(closure)
    steps = STEPS
    for k in range(STEPS):
        velocity = pink.solve_ik(configuration, [tip], DT, solver="proxqp", constraints=closures)
        configuration.integrate_inplace(velocity, DT)
        error = float(np.linalg.norm(tip.compute_error(configuration)[:3]))
        if error < 1e-9:
            steps = k + 1
            break
    q = configuration.q
    tip_error = float(
        np.linalg.norm(
            configuration.get_transform_frame_to_world("drill_tip").translation - target.translation
        )
    )
    return {"tip_error_m": tip_error, "residual": _closure_residual(model, data, q, loops), "steps": steps}


def main(argv: list[str]) -> int:
    """Run on the folder given, or on files exported to a temporary folder."""
    with tempfile.TemporaryDirectory() as scratch:
        figures = run(Path(argv[0]) if argv else _export(Path(scratch)))
    print(f"drill tip error after {figures['steps']} steps: {figures['tip_error_m']:.3g} m")
    print(f"closure residual (log6, m and rad): {figures['residual']:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
