"""puu_pin: the 3-PUU bone-drilling parallel manipulator as a closed-loop Pinocchio model.

Start with :func:`load`, which returns a :class:`Robot` for a :class:`Design`. The higher
layers are imported on first use, so ``import puu_pin`` stays light:
:func:`workspace` (collision-aware workspace), :func:`plan_drilling`, :func:`simulate`,
:class:`Trajectory` and :class:`Pose`.
"""

from importlib import import_module
from typing import Any

from puu_pin.design import Design
from puu_pin.exceptions import (
    DesignError,
    KinematicsError,
    PuuPinError,
    SingularPoseError,
    UnreachablePoseError,
)
from puu_pin.robot import Robot, load
from puu_pin.version import __version__

_LAZY = {
    "Pose": "kinematics.pose",
    "Trajectory": "dynamics.trajectory",
    "plan_drilling": "analysis.drilling_plan",
    "simulate": "dynamics.simulation",
    "workspace": "analysis.workspace_grid",
}
"""Public names of the higher layers and the module that defines each."""

__all__ = [
    "Design",
    "DesignError",
    "KinematicsError",
    "Pose",
    "PuuPinError",
    "Robot",
    "SingularPoseError",
    "Trajectory",
    "UnreachablePoseError",
    "__version__",
    "load",
    "plan_drilling",
    "simulate",
    "workspace",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(f".{_LAZY[name]}", __name__), name)
    # Submodules load on first attribute access too (``puu_pin.dynamics.trajectory.drilling_feed``).
    try:
        return import_module(f".{name}", __name__)
    except ModuleNotFoundError as error:
        if error.name != f"{__name__}.{name}":
            raise
    raise AttributeError(f"module 'puu_pin' has no attribute {name!r}")
