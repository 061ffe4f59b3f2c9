"""PyBullet: the exported URDF, the loop closures as fixed constraints, the sliders holding home.

Usage: python examples/pybullet_hold.py [DIR]   (DIR holds 3puu.urdf and 3puu.yaml from
``puu-pin urdf --out DIR``; without it they are written to a temporary folder first).

PyBullet needs three things done by hand, all below: the inertia read from the file
(``URDF_USE_INERTIA_FROM_FILE``, otherwise it is recomputed from the collision shapes), every
default joint motor switched off (PyBullet holds every joint with a velocity motor by default),
and one ``JOINT_FIXED`` constraint per closure. It simulates 1 s at 1 kHz under gravity and prints
the closure drift and the sag of the drill tip, in metres.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

try:
    import pybullet
except ImportError:
    sys.exit("this example needs pybullet: pip install 'puu_pin[interop]'")

SECONDS = 1.0
TIMESTEP = 1e-3
"""Simulation step [s] (1 kHz)."""

SLIDER_FORCE = 500.0
"""Force limit of the slider motors [N], the URDF effort."""


def _export(folder: Path) -> Path:
    """Write 3puu.urdf and 3puu.yaml of the paper's design (the only use of puu_pin here)."""
    import puu_pin
    from puu_pin.description import write_description

    write_description(puu_pin.Design(), folder)
    return folder


def run(folder: Path) -> dict[str, float]:
    """Simulate the hold and return its figures.

    Returns the largest closure drift over the run (position [m], angle [rad]), the largest drill
    tip sag [m] and the total mass PyBullet loaded [kg].
    """
    loops = yaml.safe_load((folder / "3puu.yaml").read_text())
    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setGravity(0, 0, -9.81, physicsClientId=client)
        pybullet.setTimeStep(TIMESTEP, physicsClientId=client)
        body = pybullet.loadURDF(
            str(folder / "3puu.urdf"),
            useFixedBase=True,
            flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=client,
        )
        link = {"base": -1}
        joint = {}
        for j in range(pybullet.getNumJoints(body, physicsClientId=client)):
            info = pybullet.getJointInfo(body, j, physicsClientId=client)
            joint[info[1].decode()] = j
            link[info[12].decode()] = j
        # Switch the default velocity motors off: passive joints must be free.
        for j in joint.values():
            pybullet.setJointMotorControl2(
                body, j, pybullet.VELOCITY_CONTROL, force=0, physicsClientId=client
            )
        # The closure frames are links whose inertial frame is their link frame, so the
        # constraint frames are identities on both sides.
        for frame1, frame2 in loops["closed_loop"]:
            constraint = pybullet.createConstraint(
                body,
                link[frame1],
                body,
                link[frame2],
                pybullet.JOINT_FIXED,
                [0, 0, 0],
                [0, 0, 0],
                [0, 0, 0],
                physicsClientId=client,
            )
            pybullet.changeConstraint(constraint, maxForce=1e4, physicsClientId=client)
        for name in loops["name_mot"]:
            pybullet.setJointMotorControl2(
                body,
                joint[name],
                pybullet.POSITION_CONTROL,
                targetPosition=0.0,
                force=SLIDER_FORCE,
                physicsClientId=client,
            )

        def pose(name: str) -> tuple[np.ndarray, np.ndarray]:
            state = pybullet.getLinkState(
                body, link[name], computeForwardKinematics=True, physicsClientId=client
            )
            return np.array(state[4]), np.array(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)

        tip_home = pose("drill_tip")[0]
        drift = drift_angle = sag = 0.0
        for _ in range(round(SECONDS / TIMESTEP)):
            pybullet.stepSimulation(physicsClientId=client)
            for frame1, frame2 in loops["closed_loop"]:
                (p1, r1), (p2, r2) = pose(frame1), pose(frame2)
                angle = np.arccos(np.clip((np.trace(r1.T @ r2) - 1.0) / 2.0, -1.0, 1.0))
                drift = max(drift, float(np.linalg.norm(p1 - p2)))
                drift_angle = max(drift_angle, float(angle))
            sag = max(sag, float(np.linalg.norm(pose("drill_tip")[0] - tip_home)))
        mass = sum(pybullet.getDynamicsInfo(body, j, physicsClientId=client)[0] for j in link.values())
    finally:
        pybullet.disconnect(client)
    return {"drift_m": drift, "drift_rad": drift_angle, "sag_m": sag, "mass_kg": mass}


def main(argv: list[str]) -> int:
    """Run on the folder given, or on files exported to a temporary folder."""
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(argv[0]) if argv else _export(Path(scratch))
        figures = run(folder)
    print(
        f"closure drift over {SECONDS:g} s at {1 / TIMESTEP:g} Hz: {figures['drift_m']:.3g} m, "
        f"{figures['drift_rad']:.3g} rad"
    )
    print(f"drill tip sag: {figures['sag_m']:.3g} m")
    print(f"total mass: {figures['mass_kg']:.6f} kg")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
