"""Plain Pinocchio: the README's five lines as a script, with the closure checked.

Usage: python examples/pinocchio_plain.py [DIR]   (DIR holds 3puu.urdf and 3puu.yaml from
``puu-pin urdf --out DIR``; without it they are written to a temporary folder first). Only
Pinocchio and PyYAML read the files.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml


def _export(folder: Path) -> Path:
    """Write 3puu.urdf and 3puu.yaml of the paper's design (the only use of puu_pin here)."""
    import puu_pin
    from puu_pin.description import write_description

    write_description(puu_pin.Design(), folder)
    return folder


def run(folder: Path) -> dict[str, float]:
    """Load the files and return the closure residual at home and the total mass."""
    # The README's five lines.
    model, collision_model, visual_model = pin.buildModelsFromUrdf(str(folder / "3puu.urdf"))
    loops = yaml.safe_load((folder / "3puu.yaml").read_text())["closed_loop"]
    frames = [[model.frames[model.getFrameId(name)] for name in pair] for pair in loops]
    constraints = [
        pin.RigidConstraintModel(
            pin.ContactType.CONTACT_6D,
            model,
            f1.parentJoint,
            f1.placement,
            f2.parentJoint,
            f2.placement,
            pin.ReferenceFrame.LOCAL,
        )
        for f1, f2 in frames
    ]
    # The check: at q = neutral (home) both welds close.
    data = model.createData()
    q = pin.neutral(model)
    pin.forwardKinematics(model, data, q)
    residual = 0.0
    for constraint in constraints:
        constraint_data = constraint.createData()
        constraint.calc(model, data, constraint_data)
        residual = max(residual, float(np.max(np.abs(pin.log6(constraint_data.c1Mc2).vector))))
    return {
        "residual": residual,
        "mass_kg": pin.computeTotalMass(model),
        "nq": model.nq,
        "geometries": collision_model.ngeoms + visual_model.ngeoms,
    }


def main(argv: list[str]) -> int:
    """Run on the folder given, or on files exported to a temporary folder."""
    with tempfile.TemporaryDirectory() as scratch:
        figures = run(Path(argv[0]) if argv else _export(Path(scratch)))
    print(f"nq = {figures['nq']}, total mass {figures['mass_kg']:.6f} kg")
    print(f"closure residual at home (log6, m and rad): {figures['residual']:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
