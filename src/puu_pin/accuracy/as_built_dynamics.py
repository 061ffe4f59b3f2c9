"""The Robot's inverse dynamics for a design with deviations.

The as-built model (rendered from the xacro with the deviations, so its legs have their as-built
lengths and inertias) is closed by :func:`~puu_pin.accuracy.as_built_kinematics.states`; the
forces then come from the same closed-loop solve as the nominal robot's
(:func:`~puu_pin.dynamics.inverse_dynamics_state`: RNEA on the tree plus the closure multipliers),
which holds for any closed state.
"""

from __future__ import annotations

import numpy as np

from puu_pin.accuracy.as_built_kinematics import states
from puu_pin.description import Mechanism
from puu_pin.dynamics import InverseDynamicsResult, inverse_dynamics_state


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
