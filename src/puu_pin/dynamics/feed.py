"""The drilling feed under the drilling load: one pipeline for the CLI, the study and the sweeps.

The feed of :func:`~puu_pin.dynamics.trajectory.drilling_feed` (approach, constant feed along the
drill axis, retract), the drilling wrench along it (:func:`~puu_pin.dynamics.loads.along`; by
default the process model's forces at the feed's rate, :meth:`~puu_pin.dynamics.DrillingLoad.default`),
the inverse dynamics of every sample (:func:`~puu_pin.dynamics.task_space.inverse_dynamics_pose`)
and its force and power envelope.
``puu-pin dynamics``, the study's dynamics and drilling-plan sections and the sweeps'
``peak_force_N`` criterion all call :func:`feed_dynamics`.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from puu_pin.description import GRAVITY, Mechanism, build_mechanism
from puu_pin.dynamics.energy import Envelope, envelope
from puu_pin.dynamics.joint_space import InverseDynamicsResult
from puu_pin.dynamics.loads import DrillingLoad, ToolLoad, along
from puu_pin.dynamics.task_space import inverse_dynamics_pose
from puu_pin.dynamics.trajectory import DEFAULT_RATE, PHASES, Feed, Trajectory, drilling_feed
from puu_pin.kinematics import model_of
from puu_pin.output_files import open_output


@dataclass
class FeedDynamics:
    """The inverse dynamics of a drilling feed, SI.

    Attributes:
        trajectory: The sampled feed.
        tool: The drilling wrench along it (computed, and shown, even where ``applied`` is False).
        result: The inverse dynamics of every sample (joint reactions if asked for).
        envelope: Force and power envelope over the samples.
        load: The drilling-load model used (thrust [N], torque [N m]).
        applied: Whether the drilling wrench acts on the tool.
    """

    trajectory: Trajectory
    tool: ToolLoad
    result: InverseDynamicsResult
    envelope: Envelope
    load: DrillingLoad
    applied: bool

    def load_dict(self) -> dict[str, object]:
        """The load as shown and saved: thrust, torque, their source (SI, units in the keys), applied."""
        return {**self.load.as_dict(), "applied": self.applied}


def feed_dynamics(
    mechanism: Mechanism,
    feed: Feed | None = None,
    rate_hz: float = DEFAULT_RATE,
    load: DrillingLoad | None = None,
    apply_load: bool = True,
    gravity: np.ndarray | None = None,
    reactions: bool = False,
) -> FeedDynamics:
    """Actuator forces along a drilling feed under the drilling load.

    Args:
        mechanism: The Pinocchio model of the design.
        feed: The feed (default :class:`~puu_pin.dynamics.trajectory.Feed`).
        rate_hz: Samples per second [Hz].
        load: The drilling-load model (default :meth:`~puu_pin.dynamics.loads.DrillingLoad.default`:
            the process model's forces in human cortical bone at the feed's rate, 1000 rpm and the
            design's bit).
        apply_load: Apply the drilling wrench (False: inertia and gravity only).
        gravity: (3,) gravity in the robot's base frame [m/s^2]; default the model's, (0, 0, -9.81).
            A base tilted to drill an oblique hole sees gravity tilted by the inverse of its
            rotation. Another gravity gets a model of its own; ``mechanism`` is not changed.
        reactions: Also compute every joint's reaction wrench (``result.joint_reactions``).

    Raises:
        ValueError: A gravity that is not a finite (3,) vector; a malformed feed.
        UnreachablePoseError: When the feed leaves the design's reach or limits.
    """
    if gravity is not None:
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be a finite (3,) vector [m/s^2]; got {gravity!r}")
        if not np.array_equal(g, GRAVITY):
            # The solver cache reads the model's gravity once: a fresh model, set before its first use.
            mechanism = build_mechanism(mechanism.design)
            mechanism.model.gravity.linear = g
    return run_feed(
        mechanism,
        feed,
        rate_hz,
        load,
        apply_load,
        reactions,
        tool_load=lambda m, trajectory, drilling: along(m.design, trajectory, drilling, model=model_of(m)),
        inverse_dynamics=inverse_dynamics_pose,
    )


def run_feed(
    mechanism: Mechanism,
    feed: Feed | None,
    rate_hz: float,
    load: DrillingLoad | None,
    apply_load: bool,
    reactions: bool,
    *,
    tool_load: Callable[[Mechanism, Trajectory, DrillingLoad], ToolLoad],
    inverse_dynamics: Callable[..., InverseDynamicsResult],
) -> FeedDynamics:
    """The feed's samples, its tool load and the inverse dynamics along it, for a robot model.

    The steps every feed shares; ``tool_load(mechanism, trajectory, load)`` and
    ``inverse_dynamics(mechanism, coords, coords_dot, coords_ddot, wrench, reactions=...)`` are
    :func:`feed_dynamics`' (the mechanism's kinematic model: the closed forms, or the as-built
    closure for a design with deviations).
    """
    trajectory = drilling_feed(mechanism.design, feed, rate=rate_hz)  # checks the feed first
    load = load or DrillingLoad.default(mechanism.design, trajectory.meta["feed_rate_m_s"])
    tool = tool_load(mechanism, trajectory, load)
    result = inverse_dynamics(
        mechanism,
        trajectory.coords,
        trajectory.coords_dot,
        trajectory.coords_ddot,
        tool.wrench if apply_load else None,
        reactions=reactions,
    )
    return FeedDynamics(trajectory, tool, result, envelope(result, trajectory.t), load, apply_load)


_FEED_COLUMNS = (
    ["t_s", "phase"]
    + [f"d{i}_m" for i in (1, 2, 3)]
    + [f"f{i}_N" for i in (1, 2, 3)]
    + [f"power{i}_W" for i in (1, 2, 3)]
    + ["depth_m", "thrust_N", "torque_Nm"]
)
"""The columns of :func:`write_feed_csv`'s file."""

_FEED_ROW = "%.6f,%s," + ",".join(["%.9e"] * (len(_FEED_COLUMNS) - 2)) + "\r\n"  # csv.writer's line end


def write_feed_csv(path: str | Path, feed: FeedDynamics) -> Path:
    """One row per sample: time, phase, d, f, power and the load, SI units in the column names.

    The rows are formatted in one pass over Python floats (``%.6f`` for the time, ``%.9e`` for
    the numbers, csv's CRLF line end): the bytes of ``csv.writer`` writing each value formatted
    alone, which neither a number's text nor a phase name needs quoting for
    (tests/test_feed_csv.py holds it to that route).
    """
    path = Path(path)
    traj, res, tool = feed.trajectory, feed.result, feed.tool
    n = len(traj)
    power = res.force * res.d_dot
    table = np.column_stack(
        [res.d[:n], res.force[:n], power[:n], tool.depth[:n], tool.wrench[:n, 2], tool.wrench[:n, 5]]
    )
    phases = [PHASES[k] for k in traj.phase[:n].tolist()]
    rows = zip(traj.t[:n].tolist(), phases, table.tolist(), strict=True)
    with open_output(path, "w", newline="") as handle:
        csv.writer(handle).writerow(_FEED_COLUMNS)
        handle.writelines(_FEED_ROW % (t, phase, *values) for t, phase, values in rows)
    return path
