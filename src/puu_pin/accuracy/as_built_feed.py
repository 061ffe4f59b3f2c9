"""The drilling feed under the drilling load for an as-built robot (what ``puu-pin dynamics`` runs).

The same feed as :func:`puu_pin.dynamics.feed_dynamics` (the commanded task coordinates of
:func:`~puu_pin.dynamics.drilling_feed`), and the same load model, but every pose is the as-built
closure's: the readings from the as-built IK, the drill tip and axis from the as-built FK, the
tip speed from the as-built platform twist (:mod:`puu_pin.accuracy.as_built_jacobians`), and the
forces from the as-built task-space inverse dynamics. The hole's entry point stays where the feed
puts it (the nominal tip at the entry): the bone does not move with the robot's errors, so an
as-built tip that sits lower starts cutting earlier.
"""

from __future__ import annotations

import numpy as np

from puu_pin.accuracy.as_built_dynamics import inverse_dynamics_pose
from puu_pin.accuracy.as_built_jacobians import velocity_maps
from puu_pin.accuracy.as_built_kinematics import fk, ik
from puu_pin.description import Mechanism
from puu_pin.dynamics import (
    DEFAULT_RATE,
    DrillingLoad,
    Feed,
    FeedDynamics,
    ToolLoad,
    Trajectory,
)
from puu_pin.dynamics.feed import run_feed
from puu_pin.kinematics import tool_pose


def tool_load(mechanism: Mechanism, trajectory: Trajectory, load: DrillingLoad) -> ToolLoad:
    """The drilling wrench along a feed of the as-built robot (tip and axis of its closure).

    Raises:
        ValueError: A trajectory without an entry point (not from ``drilling_feed``).
    """
    if "entry_tip_m" not in trajectory.meta or "axis" not in trajectory.meta:
        raise ValueError("the trajectory has no entry point: build it with dynamics.drilling_feed")
    design = mechanism.design
    entry = np.asarray(trajectory.meta["entry_tip_m"], dtype=float)
    entry_axis = np.asarray(trajectory.meta["axis"], dtype=float)
    d = ik(mechanism, **dict(zip(design.coordinates, trajectory.coords.T, strict=True)))
    pose = fk(design, d)
    tip, rot = tool_pose(design, pose)
    axis = rot[..., :, 2]  # drill_tip's z axis points along the drill, away from the platform
    p = np.stack([pose.x, pose.y, pose.z], axis=-1)
    twist = np.einsum("nij,nj->ni", velocity_maps(mechanism, trajectory.coords).twist, trajectory.coords_dot)
    speed = np.einsum("ni,ni->n", twist[:, :3] + np.cross(twist[:, 3:], tip - p), axis)
    depth = (tip - entry) @ entry_axis
    wrench = load.wrench(design, depth, (depth > 0) & (speed > 0), axis)
    return ToolLoad(wrench=wrench, depth=depth, tip=tip, axis=axis, tip_speed=speed)


def feed_dynamics(
    mechanism: Mechanism,
    feed: Feed | None = None,
    rate_hz: float = DEFAULT_RATE,
    load: DrillingLoad | None = None,
    apply_load: bool = True,
    reactions: bool = False,
) -> FeedDynamics:
    """Actuator forces of the as-built robot along a drilling feed under the drilling load.

    Args as :func:`puu_pin.dynamics.feed_dynamics` (gravity the model's, (0, 0, -9.81) m/s^2).

    Raises:
        ValueError: A malformed feed. UnreachablePoseError: The feed leaves the as-built reach
            or limits. KinematicsError: A pose that does not close.
    """
    return run_feed(
        mechanism,
        feed,
        rate_hz,
        load,
        apply_load,
        reactions,
        tool_load=tool_load,
        inverse_dynamics=inverse_dynamics_pose,
    )
