"""The dynamics layer.

Trajectories, closed-loop inverse dynamics, drilling loads, the drilling feed under load,
constrained forward simulation and the exact Lagrangian (CasADi, loaded on first use). Imports only
the kinematics layer and below.
"""

from puu_pin.dynamics.energy import Envelope, energies, envelope
from puu_pin.dynamics.feed import FeedDynamics, feed_dynamics, write_feed_csv
from puu_pin.dynamics.inputs import motion_samples
from puu_pin.dynamics.joint_space import (
    InverseDynamicsResult,
    inverse_dynamics,
    inverse_dynamics_sample,
    inverse_dynamics_state,
)
from puu_pin.dynamics.loads import (
    CONSTANT_THRUST,
    CONSTANT_TORQUE,
    DEFAULT_POINT_ANGLE,
    MAX_THRUST,
    CuttingConditions,
    DrillingLoad,
    ToolLoad,
    along,
)
from puu_pin.dynamics.one_sample import sample_forces
from puu_pin.dynamics.simulation import ComputedTorque, SimulationResult, simulate
from puu_pin.dynamics.solver import MAX_CONDITION, SolverCache, solver_cache
from puu_pin.dynamics.task_space import (
    configurations_of_coordinates,
    inverse_dynamics_pose,
    task_space_forces,
)
from puu_pin.dynamics.trajectory import (
    DEFAULT_RATE,
    PHASES,
    Feed,
    Trajectory,
    drilling_feed,
    minimum_jerk,
    quintic,
)


def __getattr__(name: str):
    # LagrangianModel needs CasADi: imported only when asked for, so the layer stays light.
    if name == "LagrangianModel":
        from puu_pin.dynamics.lagrangian import LagrangianModel

        return LagrangianModel
    raise AttributeError(f"module 'puu_pin.dynamics' has no attribute {name!r}")


__all__ = [
    "CONSTANT_THRUST",
    "CONSTANT_TORQUE",
    "DEFAULT_POINT_ANGLE",
    "DEFAULT_RATE",
    "MAX_CONDITION",
    "MAX_THRUST",
    "PHASES",
    "ComputedTorque",
    "CuttingConditions",
    "DrillingLoad",
    "Envelope",
    "Feed",
    "FeedDynamics",
    "InverseDynamicsResult",
    "LagrangianModel",
    "SimulationResult",
    "SolverCache",
    "ToolLoad",
    "Trajectory",
    "along",
    "configurations_of_coordinates",
    "drilling_feed",
    "energies",
    "envelope",
    "feed_dynamics",
    "inverse_dynamics",
    "inverse_dynamics_pose",
    "inverse_dynamics_sample",
    "inverse_dynamics_state",
    "minimum_jerk",
    "motion_samples",
    "quintic",
    "sample_forces",
    "simulate",
    "solver_cache",
    "task_space_forces",
    "write_feed_csv",
]
