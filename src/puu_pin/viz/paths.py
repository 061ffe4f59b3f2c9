"""The actuator paths a viewer plays: from a trajectory, a drilling plan or an array; a demo sweep."""

from __future__ import annotations

from typing import Any

import numpy as np

from puu_pin.robot import Robot


def actuator_path(robot: Robot, trajectory: Any) -> tuple[np.ndarray, float | None]:
    """Actuator displacements (N, 3) [m] and the sample period [s] (None if unknown) of a path.

    Accepts a :class:`~puu_pin.Trajectory` (task coordinates and times), a
    :class:`~puu_pin.analysis.DrillingPlan` (its feed), or an (N, 3) array of displacements.

    Raises:
        ValueError: For an infeasible drilling plan, or an array of another shape.
    """
    if hasattr(trajectory, "coords") and hasattr(trajectory, "t"):
        d = robot.ik(**dict(zip(robot.coordinates, np.asarray(trajectory.coords).T, strict=True)))
        t = np.asarray(trajectory.t, dtype=float)
        return np.atleast_2d(d), float(np.mean(np.diff(t))) if t.size > 1 else None
    if hasattr(trajectory, "d") and hasattr(trajectory, "feasible"):
        if not trajectory.feasible:
            raise ValueError(f"the drilling plan is not feasible ({trajectory.reason}); nothing to play")
        return np.asarray(trajectory.d, dtype=float), None
    d = np.asarray(trajectory, dtype=float)
    if d.ndim != 2 or d.shape[1] != 3 or len(d) == 0:
        raise ValueError(
            "trajectory must be a Trajectory, a DrillingPlan or actuator displacements of shape (N, 3) [m]; "
            f"got shape {d.shape}"
        )
    return d, None


def tilt_sweep(robot: Robot, frames: int = 120) -> np.ndarray:
    """Actuator displacements (frames, 3) [m] of a closed demonstration loop from home.

    The 2R1T platform tilts around a 0.3 rad circle in (alpha, beta), the 3T platform moves
    around a 10 mm circle in (x, y); both bob 10 mm in z.
    """
    t = np.linspace(0.0, 1.0, int(frames))
    design = robot.design
    span = 0.3 if design.mobility == "2R1T" else 0.01
    coords = np.stack(
        [
            span * np.sin(2 * np.pi * t),
            span * (np.cos(2 * np.pi * t) - 1.0),
            design.home_height + 0.01 * np.sin(4 * np.pi * t),
        ],
        -1,
    )
    return robot.ik(**dict(zip(robot.coordinates, coords.T, strict=True)))


__all__ = ["actuator_path", "tilt_sweep"]
