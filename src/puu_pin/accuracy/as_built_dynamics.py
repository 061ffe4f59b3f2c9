"""The Robot's inverse dynamics for a design with deviations, in actuator and in task space.

The as-built model (rendered from the xacro with the deviations, so its legs have their as-built
lengths and inertias) is closed by :func:`~puu_pin.accuracy.as_built_kinematics.states`; the
forces then come from the same closed-loop solve as the nominal robot's
(:func:`~puu_pin.dynamics.inverse_dynamics_state`: RNEA on the tree plus the closure multipliers),
which holds for any closed state. In task space the configurations come from the as-built IK
and the rest is the nominal robot's task-space solve
(:func:`~puu_pin.dynamics.task_space_forces`: [Jc; G] q_dot = [0; c_dot] and its derivative),
which holds for any closed configurations and the platform's true rotations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from puu_pin.accuracy.as_built_kinematics import configuration, fk, ik, states
from puu_pin.description import Mechanism
from puu_pin.dynamics import (
    InverseDynamicsResult,
    Trajectory,
    inverse_dynamics_state,
    motion_samples,
    task_space_forces,
)


def inverse_dynamics(
    mechanism: Mechanism,
    d: np.ndarray,
    d_dot: np.ndarray,
    d_ddot: np.ndarray,
    tool_wrench: np.ndarray | None = None,
    reactions: bool = False,
) -> InverseDynamicsResult:
    """Actuator forces of the as-built robot for readings d [m], d_dot [m/s], d_ddot [m/s^2].

    Args:
        mechanism: The as-built mechanism (its design carries the deviations).
        d: Readings (3,) or (N, 3).
        d_dot: Their rates, the shape of d.
        d_ddot: Their accelerations, the shape of d.
        tool_wrench: (6,) or (N, 6) (force [N]; torque [N m]) on the tool at ``drill_tip``,
            world frame.
        reactions: Also compute every joint's reaction wrench.

    Raises:
        ValueError: Bad shapes or NaN. UnreachablePoseError, KinematicsError: As
            :func:`~puu_pin.accuracy.as_built_kinematics.configuration`. SingularPoseError: A
            Type II singular sample.
    """
    q, q_dot, q_ddot = states(mechanism, d, d_dot, d_ddot)
    return inverse_dynamics_state(mechanism, q, q_dot, q_ddot, tool_wrench, reactions=reactions)


def inverse_dynamics_pose(
    mechanism: Mechanism,
    coords: Any,
    coords_dot: np.ndarray | None = None,
    coords_ddot: np.ndarray | None = None,
    tool_wrench: np.ndarray | None = None,
    check_limits: bool = True,
    reactions: bool = False,
) -> InverseDynamicsResult:
    """Actuator forces of the as-built robot along task coordinates c, c_dot, c_ddot, or a Trajectory.

    c is (alpha, beta, z) [rad, rad, m] for 2R1T, (x, y, z) [m] for 3T, each (3,) or (N, 3); the
    other pose components are the as-built closure's.

    Raises:
        ValueError: Bad shapes or NaN. UnreachablePoseError: A sample out of reach or of the
            limits. KinematicsError: A pose that does not close. SingularPoseError: Type II.
    """
    if isinstance(coords, Trajectory):
        coords, coords_dot, coords_ddot = coords.coords, coords.coords_dot, coords.coords_ddot
    names = ("coords", "coords_dot", "coords_ddot")
    C, Cd, Cdd = motion_samples(names, (coords, coords_dot, coords_ddot), 3)
    design = mechanism.design
    d = ik(mechanism, check_limits=check_limits, **dict(zip(design.coordinates, C.T, strict=True)))
    Q = configuration(mechanism, d)
    rotations = fk(design, d).rotation()
    return task_space_forces(mechanism, (C, Cd, Cdd), Q, rotations, tool_wrench, reactions)
