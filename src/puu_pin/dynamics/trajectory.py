"""Trajectories in task coordinates: minimum-jerk motions and a drilling feed.

A :class:`Trajectory` holds sample times and the task coordinates with their first two
derivatives: (alpha, beta, z) [rad, rad, m] for the 2R1T layout, (x, y, z) [m] for 3T
(``Design.coordinates``). Every segment is a polynomial in time evaluated in closed form, so
a generator can be sampled at any times (``t=``), not only on its own grid.

Drilling along the drill axis. The drill axis is -R e_z (``puu_pin.kinematics.tool``); in both layouts the
only translation available at a fixed orientation is along world z (2R1T: x, y and gamma are
parasitic functions of alpha and beta), so a constant feed *along the drill axis* needs a
vertical axis: alpha = beta = 0 for 2R1T, any x, y for 3T. :func:`drilling_feed` holds that
orientation, approaches the entry point, feeds at constant speed and retracts; the approach
and retract are quintics whose end velocities match the feed, so position, velocity and
acceleration are continuous (the jerk jumps at the phase changes).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from puu_pin.design import Design
from puu_pin.exceptions import UnreachablePoseError
from puu_pin.kinematics import parasitic_motion

PHASES = ("hold", "approach", "drill", "retract")
"""Names of the phase codes of :attr:`Trajectory.phase`."""

DEFAULT_RATE = 1000.0
"""Samples per second of the generators [Hz]."""


@dataclass(frozen=True)
class Trajectory:
    """Sampled task-space motion.

    Attributes:
        t: (N,) sample times [s], strictly increasing.
        coords: (N, 3) task coordinates (SI: rad, rad, m or m, m, m).
        coords_dot: (N, 3) their rates.
        coords_ddot: (N, 3) their accelerations.
        names: Coordinate names, ``Design.coordinates``.
        phase: (N,) int codes into :data:`PHASES`.
        meta: Generator facts (entry point, axis, feed...), SI, units in the key names.
    """

    t: np.ndarray
    coords: np.ndarray
    coords_dot: np.ndarray
    coords_ddot: np.ndarray
    names: tuple[str, str, str]
    phase: np.ndarray
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size == 0:
            raise ValueError(f"t must be a non-empty 1-D array; got shape {t.shape}")
        for name in ("coords", "coords_dot", "coords_ddot"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != (t.size, 3):
                raise ValueError(f"{name} must have shape ({t.size}, 3); got {a.shape}")
            if not np.all(np.isfinite(a)):
                k = int(np.argwhere(~np.isfinite(a))[0, 0])
                raise ValueError(f"{name} must be finite; not at sample {k}")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError("t must be finite and strictly increasing")

    def __len__(self) -> int:
        return int(np.size(self.t))

    @property
    def duration(self) -> float:
        """t[-1] - t[0] [s]."""
        return float(self.t[-1] - self.t[0])

    def in_phase(self, name: str) -> np.ndarray:
        """(N,) mask of the samples in phase ``name`` (one of :data:`PHASES`)."""
        return self.phase == PHASES.index(name)

    def __getitem__(self, index) -> Trajectory:
        idx = np.atleast_1d(np.arange(len(self))[index])
        return Trajectory(
            self.t[idx],
            self.coords[idx],
            self.coords_dot[idx],
            self.coords_ddot[idx],
            self.names,
            self.phase[idx],
            dict(self.meta),
        )


# ---------------------------------------------------------------------------------------------
# Polynomial segments
# ---------------------------------------------------------------------------------------------
def quintic(s, T: float, p0, v0, a0, p1, v1, a1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic from (p0, v0, a0) at s = 0 to (p1, v1, a1) at s = T, evaluated at s (N,).

    Boundary values are (3,) vectors; returns position, velocity, acceleration (N, 3). s outside
    [0, T] is clipped (the motion holds its end states' polynomial values at the ends).
    """
    if not T > 0:
        raise ValueError(f"segment duration must be positive; got {T!r}")
    p0, v0, a0, p1, v1, a1 = (np.asarray(x, dtype=float) for x in (p0, v0, a0, p1, v1, a1))
    dp = p1 - p0
    c3 = (20 * dp - (8 * v1 + 12 * v0) * T - (3 * a0 - a1) * T**2) / (2 * T**3)
    c4 = (-30 * dp + (14 * v1 + 16 * v0) * T + (3 * a0 - 2 * a1) * T**2) / (2 * T**4)
    c5 = (12 * dp - 6 * (v1 + v0) * T + (a1 - a0) * T**2) / (2 * T**5)
    s = np.clip(np.asarray(s, dtype=float), 0.0, T)[:, None]
    pos = p0 + s * (v0 + s * (0.5 * a0 + s * (c3 + s * (c4 + s * c5))))
    vel = v0 + s * (a0 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))
    acc = a0 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))
    return pos, vel, acc


MAX_SAMPLES = 2_000_000
"""Most samples of a default time grid (about 1 GB of states along a trajectory)."""

MAX_FEED_RATE = 0.1
"""Fastest drilling feed accepted [m/s] (100 mm/s; bone is drilled at about 0.1 to 10 mm/s)."""


def _grid(duration: float, rate: float) -> np.ndarray:
    if not rate > 0:
        raise ValueError(f"rate must be positive; got {rate!r}")
    n = round(duration * rate)
    return np.linspace(0.0, duration, n + 1)


def minimum_jerk(
    start,
    goal,
    duration: float,
    names: tuple[str, str, str] = ("alpha", "beta", "z"),
    t: np.ndarray | None = None,
    rate: float = DEFAULT_RATE,
) -> Trajectory:
    """Point-to-point minimum-jerk motion (rest to rest) in task coordinates.

    Args:
        start: (3,) start coordinates (SI).
        goal: (3,) goal coordinates.
        duration: Motion time [s] > 0.
        names: Coordinate names (``Design.coordinates``).
        t: Sample times [s] (default a grid at ``rate``); outside [0, duration] the motion rests.
        rate: Samples per second of the default grid [Hz].
    """
    start, goal = (np.asarray(x, dtype=float).reshape(3) for x in (start, goal))
    if not (np.all(np.isfinite(start)) and np.all(np.isfinite(goal))):
        raise ValueError("start and goal must be finite")
    tt = _grid(duration, rate) if t is None else np.asarray(t, dtype=float)
    zero = np.zeros(3)
    pos, vel, acc = quintic(tt, duration, start, zero, zero, goal, zero, zero)
    phase = np.full(tt.size, PHASES.index("approach"))
    return Trajectory(tt, pos, vel, acc, tuple(names), phase, {"duration_s": float(duration)})


# ---------------------------------------------------------------------------------------------
# Drilling feed
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Feed:
    """Parameters of a drilling feed (SI).

    Attributes:
        hold: The two held coordinates: (alpha, beta) [rad] for 2R1T (must be 0, see the module
            docstring), (x, y) [m] for 3T.
        start_z: Platform height at the start and end [m]; None = the home height z0.
        approach: Distance the tip travels down to the entry point [m].
        depth: Hole depth drilled at constant feed [m].
        feed_rate: Feed speed along the drill axis [m/s].
        approach_time: Duration of the approach [s].
        retract_time: Duration of the retract back to start_z [s].
    """

    hold: tuple[float, float] = (0.0, 0.0)
    start_z: float | None = None
    approach: float = 0.010
    depth: float = 0.003
    feed_rate: float = 0.003
    approach_time: float = 0.5
    retract_time: float = 0.5

    @property
    def drill_time(self) -> float:
        """Duration of the constant feed, depth / feed_rate [s]."""
        return self.depth / self.feed_rate

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return self.approach_time + self.drill_time + self.retract_time


def drilling_feed(
    design: Design,
    feed: Feed | None = None,
    t: np.ndarray | None = None,
    rate: float = DEFAULT_RATE,
) -> Trajectory:
    """Approach, constant feed along the (vertical) drill axis, retract.

    The default plan lasts 2 s: 10 mm approach in 0.5 s, 3 mm drilled at 3 mm/s, 0.5 s retract.

    Args:
        design: The design (home height, mobility, drill offset).
        feed: The :class:`Feed`; default ``Feed()``.
        t: Sample times [s] (default a grid at ``rate`` over the plan's duration).
        rate: Samples per second of the default grid [Hz].

    Returns:
        A :class:`Trajectory` with phases approach / drill / retract and ``meta`` holding the
        entry point of the tip ``entry_tip_m``, the drill axis ``axis`` (world), ``feed_rate_m_s``,
        ``depth_m``, ``drill_start_s`` and ``drill_end_s``.

    Raises:
        ValueError: Non-positive durations, distances or feed, a feed above
            :data:`MAX_FEED_RATE`; a tilted 2R1T drill.
    """
    plan = feed or Feed()
    for name in ("approach", "depth", "feed_rate", "approach_time", "retract_time"):
        value = getattr(plan, name)
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"Feed.{name} must be a positive finite number; got {value!r}")
    if plan.feed_rate > MAX_FEED_RATE:  # 1e308 mm/s drilled nothing between two samples
        raise ValueError(
            f"Feed.feed_rate = {plan.feed_rate!r} m/s is invalid: a drilling feed is at most "
            f"{MAX_FEED_RATE:g} m/s ({MAX_FEED_RATE * 1e3:g} mm/s)"
        )
    hold = np.asarray(plan.hold, dtype=float).reshape(2)
    if not np.all(np.isfinite(hold)):
        raise ValueError("Feed.hold must be finite")
    if design.mobility == "2R1T" and np.any(hold != 0.0):
        raise ValueError(
            "a 2R1T platform at a fixed tilt can translate only along world z, not along a tilted "
            f"drill axis; hold must be (0, 0) for a feed along the axis, got {tuple(hold)}"
        )
    z_start = design.home_height if plan.start_z is None else float(plan.start_z)
    z_entry = z_start - plan.approach
    z_bottom = z_entry - plan.depth
    # A vertical translation moves every slider by the same amount as the platform: the feed
    # stays inside the stroke when its lowest and highest heights do.
    low, high = z_bottom - design.home_height, z_start - design.home_height
    if low < -design.stroke or high > design.stroke:
        # the same error as the IK's for a pose past the stroke (every leg at once: leg None)
        margin = design.stroke - max(-low, high)
        raise UnreachablePoseError(
            None,
            "stroke exceeded",
            margin,
            detail=f"the feed (approach {plan.approach * 1e3:.6g} mm + depth {plan.depth * 1e3:.6g} mm "
            f"from z = {z_start * 1e3:.6g} mm) runs the actuators from {high * 1e3:.6g} mm to "
            f"{low * 1e3:.6g} mm, outside the stroke of +-{design.stroke * 1e3:g} mm",
        )
    if t is None and plan.duration * rate > MAX_SAMPLES:
        raise ValueError(
            f"the feed lasts {plan.duration:.6g} s: at {rate:g} Hz that is {plan.duration * rate:.3g} "
            f"samples, more than {MAX_SAMPLES}; raise the feed rate or lower the sample rate"
        )
    t1 = plan.approach_time
    t2 = t1 + plan.drill_time
    t3 = t2 + plan.retract_time
    tt = _grid(t3, rate) if t is None else np.asarray(t, dtype=float)
    down = -plan.feed_rate  # the platform moves down: the axis -e_z is the feed direction

    pos = np.zeros((tt.size, 3))
    vel = np.zeros_like(pos)
    acc = np.zeros_like(pos)
    pos[:, :2] = hold
    phase = np.empty(tt.size, dtype=int)
    a = tt < t1
    b = (tt >= t1) & (tt < t2)
    c = tt >= t2
    zero = np.zeros(1)
    za, va, aa = quintic(tt[a], t1, [z_start], zero, zero, [z_entry], [down], zero)
    pos[a, 2], vel[a, 2], acc[a, 2] = za[:, 0], va[:, 0], aa[:, 0]
    pos[b, 2] = z_entry + down * (tt[b] - t1)
    vel[b, 2] = down
    zc, vc, ac = quintic(tt[c] - t2, plan.retract_time, [z_bottom], [down], zero, [z_start], zero, zero)
    pos[c, 2], vel[c, 2], acc[c, 2] = zc[:, 0], vc[:, 0], ac[:, 0]
    phase[a], phase[b], phase[c] = PHASES.index("approach"), PHASES.index("drill"), PHASES.index("retract")
    phase[tt >= t3] = PHASES.index("hold")
    phase[tt < 0] = PHASES.index("hold")

    entry_tip = np.zeros(3)
    entry_tip[2] = z_entry - design.drill_offset
    if design.mobility == "3T":
        entry_tip[:2] = hold
    else:
        x, y, _ = parasitic_motion(0.0, 0.0, design.r)
        entry_tip[:2] = (float(x), float(y))
    meta = {
        "entry_tip_m": entry_tip,
        "axis": np.array([0.0, 0.0, -1.0]),
        "feed_rate_m_s": plan.feed_rate,
        "depth_m": plan.depth,
        "drill_start_s": t1,
        "drill_end_s": t2,
        "duration_s": t3,
    }
    return Trajectory(tt, pos, vel, acc, design.coordinates, phase, meta)
