"""A drilling run simulated in closed loop on the robot, with the process forces along the hole.

The loop, at the control rate (default 1 kHz; :func:`puu_pin.dynamics.simulate`, semi-implicit
Euler on the constrained dynamics, Baumgarte-stabilised closures):

1. The tip: the rigid robot's ``drill_tip`` plus the tip compliance C (at the entry pose,
   :meth:`puu_pin.Robot.tip_compliance`) times the tool wrench; depth s along the hole.
2. The process: thrust and torque of the bone under the drill point at s
   (:meth:`BoneLine.engaged`), at the tip's own feed speed (the fitted law's feed exponent, so a
   stopped drill cuts no more); solved with the compliance by fixed-point iteration.
3. The sensor: thrust plus white noise (``noise_sd``); the detector sees it once the tip is
   in the far cortex (``arm_depth``).
4. The command: feed at ``feed`` until the detector fires; ``latency`` later the feed
   decelerates at ``deceleration`` to rest. Without an alarm it stops at the far surface plus
   ``max_overtravel``.
5. The servo: computed torque in actuator space (kp, kd) with the tool wrench fed forward (as a
   low-passed force sensor would give it: the process wrench without the noise), saturated at
   +-``force_limit``; the stroke is checked every step.

Overdrill is the deepest tip (compliance included, so the recoil when the load vanishes counts)
past the far surface.
"""

from __future__ import annotations

import math

import numpy as np

from puu_pin.drilling.detectors import DETECTORS, Detector, ThresholdDetector
from puu_pin.drilling.heat import HeatOptions, heat_of_run
from puu_pin.drilling.line import BEYOND, BoneLine, line_direction
from puu_pin.drilling.loop import LoopSetup, run_loop
from puu_pin.drilling.run import DrillingRun
from puu_pin.dynamics import DEFAULT_POINT_ANGLE
from puu_pin.exceptions import InvalidValueError
from puu_pin.kinematics import ik
from puu_pin.process import DEFAULT_BONE, DEFAULT_SPEED_RPM, forces, materials

DEFAULT_PLATE = 3e-3
"""Thickness of the default hole's plate of bone [m] (a femoral shaft's cortex is of this order)."""
DEFAULT_DEPTH_BELOW_HOME = 5e-3
"""How far below the untilted home tip the default hole's entry lies [m]."""


def default_hole(design) -> tuple[np.ndarray, np.ndarray]:
    """Entry and target (robot frame) [m] of the default hole: a 3 mm plate, 5 mm below the home tip.

    The study's "Drilling the hole" section, ``puu-pin drill`` without points and the sweep
    criteria ``overdrill_mm`` and ``peak_bone_temperature_c`` drill it.
    """
    z = design.home_height - design.drill_offset - DEFAULT_DEPTH_BELOW_HOME
    return np.array([0.0, 0.0, z]), np.array([0.0, 0.0, z - DEFAULT_PLATE])


FORCE_LIMIT = 500.0
"""ASSUMPTION: actuator force limit [N] (a small ball-screw slider; give the actuators' own)."""


def _plate(entry: np.ndarray, u: np.ndarray, length: float, bone) -> BoneLine:
    """A plate of one bone from the entry to the target (the target on its far surface)."""
    if isinstance(bone, str) and bone not in materials():
        raise InvalidValueError(
            "bone", bone, f"one of {', '.join(materials())}, CT numbers [HU] or a BoneLine"
        )
    value = bone if isinstance(bone, str) else float(bone)
    edges = np.array([-BEYOND, 0.0, length, length + BEYOND])
    return BoneLine(entry, u, length, edges, (None, value, None))


def _feed_line(robot, entry, target) -> tuple[np.ndarray, np.ndarray, float]:
    e, u, length = line_direction(entry, target)  # robot frame
    if np.linalg.norm(u - [0.0, 0.0, -1.0]) > 1e-9:
        raise InvalidValueError(
            "target",
            target,
            "a point straight below the entry in the robot frame: the platform feeds along its base -z "
            "(place the base on an oblique hole with puu_pin.analysis.plan_drilling)",
        )
    if robot.design.mobility == "2R1T" and np.hypot(e[0], e[1]) > 1e-9:
        raise InvalidValueError("entry", entry, "x = y = 0 for the 2R1T layout (the untilted tip's axis)")
    return e, u, length


LIMITS = {
    "latency": (1e-6, 1.0, "s"),
    "deceleration": (1e-3, 1e3, "m/s^2"),
    "max_overtravel": (1e-5, 0.05, "m"),
    "standoff": (1e-5, 0.05, "m"),
    "rate_hz": (100.0, 20_000.0, "Hz"),
    "kp": (1.0, 1e7, "1/s^2"),
    "kd": (0.1, 1e4, "1/s"),
    "force_limit": (1.0, 1e5, "N"),
    "noise_sd": (0.0, 1e3, "N"),
}
"""Accepted ranges of the loop's parameters (feed, speed, diameter: puu_pin.process.forces.LIMITS)."""

MAX_STEPS = 200_000
"""Most control steps of one run (200 s at 1 kHz): a longer run is refused before it starts."""


def _in_range(**values) -> None:
    for name, value in values.items():
        low, high, unit = LIMITS[name]
        if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
            raise InvalidValueError(name, value, f"a number in [{low:g}, {high:g}] {unit}")


def simulate(
    robot,
    entry,
    target,
    feed: float = 2e-3,
    speed_rpm: float = DEFAULT_SPEED_RPM,
    diameter: float | None = None,
    bone=DEFAULT_BONE,
    detector: Detector | str | None = None,
    latency: float = 0.02,
    deceleration: float = 0.5,
    noise_sd: float = 0.5,
    arm_depth: float | None = None,
    max_overtravel: float = 5e-3,
    standoff: float = 0.5e-3,
    rate_hz: float = 1000.0,
    kp: float = 2500.0,
    kd: float = 100.0,
    force_limit: float = FORCE_LIMIT,
    point_angle: float = DEFAULT_POINT_ANGLE,
    heat: HeatOptions | bool = True,
    seed: int = 0,
) -> DrillingRun:
    """Drill from ``entry`` towards ``target`` (robot frame) in closed loop and record the run.

    Args:
        robot: A :class:`puu_pin.Robot`.
        entry: (3,) entry point on the bone [m], robot (base) frame.
        target: (3,) point straight below it (the platform feeds along -z): for a named bone the
            far surface of a plate of that bone; with a :class:`BoneLine` the line's own target.
        feed: Commanded feed speed [m/s].
        speed_rpm: Spindle speed [rpm] (default :data:`puu_pin.process.DEFAULT_SPEED_RPM`).
        diameter: Drill diameter [m] (default the design's bit, 2 * bit_radius).
        bone: Material name, CT number [HU], or a :class:`BoneLine` (from a mesh or a CT); default
            :data:`puu_pin.process.DEFAULT_BONE`.
        detector: A detector, ``"threshold"``, ``"cusum"`` or None (a :class:`ThresholdDetector`).
        latency: From the alarm to the start of the deceleration [s].
        deceleration: Of the feed once stopping [m/s^2].
        noise_sd: Standard deviation of the thrust sensor's noise [N].
        arm_depth: Depth from which the detector listens [m] (default: the far cortex's entry).
        max_overtravel: Past the far surface where the feed stops without an alarm [m].
        standoff: Distance before the entry where the run starts, at rest [m].
        rate_hz: Control and integration rate [Hz].
        kp: Servo position gain [1/s^2] (computed torque in actuator space).
        kd: Servo velocity gain [1/s].
        force_limit: Actuator saturation [N].
        point_angle: Drill point angle [rad] (the point's height sets the engagement).
        heat: :class:`HeatOptions`, True (the defaults) or False (no heat solve).
        seed: Of the sensor noise.

    Raises:
        InvalidValueError: Bad points, parameters, bone or detector.
        UnreachablePoseError: The feed leaves the stroke or the reach.
    """
    e, u, length = _feed_line(robot, entry, target)
    design = robot.design
    diameter = 2.0 * design.bit_radius if diameter is None else diameter
    forces(feed, speed_rpm, diameter)  # checks the three against the process model's ranges
    _in_range(
        latency=latency,
        deceleration=deceleration,
        max_overtravel=max_overtravel,
        standoff=standoff,
        rate_hz=rate_hz,
        kp=kp,
        kd=kd,
        force_limit=force_limit,
        noise_sd=noise_sd,
    )
    line = bone if isinstance(bone, BoneLine) else _plate(e, u, length, bone)
    if isinstance(detector, str):
        if detector not in DETECTORS:
            raise InvalidValueError(
                "detector", detector, f"one of {', '.join(DETECTORS)} or a detector object"
            )
        detector = DETECTORS[detector]()
    detector = detector or ThresholdDetector()
    detector.reset()
    far_exit, arm = line.far_exit, line.far_entry if arm_depth is None else float(arm_depth)
    point = 0.5 * diameter / math.tan(0.5 * point_angle)
    f_nom, q_nom = line.layer_forces(feed, speed_rpm, diameter)
    f_half, q_half = line.layer_forces(0.5 * feed, speed_rpm, diameter)
    with np.errstate(divide="ignore", invalid="ignore"):
        b_f = np.where(f_nom > 0, np.log2(f_nom / np.where(f_half > 0, f_half, 1.0)), 0.0)
        b_q = np.where(q_nom > 0, np.log2(q_nom / np.where(q_half > 0, q_half, 1.0)), 0.0)

    s_end = far_exit + max_overtravel
    hold = (0.0, 0.0) if design.mobility == "2R1T" else (e[0], e[1])
    names = design.coordinates
    z_start = e[2] + standoff + design.drill_offset  # the untilted platform above the start point
    # reach and stroke at both ends of the feed (ik raises naming the leg)
    d_start = ik(design, **{names[0]: hold[0], names[1]: hold[1], "z": z_start})
    ik(design, **{names[0]: hold[0], names[1]: hold[1], "z": z_start - standoff - s_end})

    def d_of(s: float) -> np.ndarray:  # a vertical translation moves every slider by as much
        return d_start - s

    C = np.asarray(robot.tip_compliance(d_of(standoff)))
    dt = 1.0 / rate_hz
    omega = speed_rpm * 2 * math.pi / 60.0
    t_run = (standoff + s_end) / feed + feed / deceleration + latency + 0.3
    n = math.ceil(t_run * rate_hz) + 1
    if n > MAX_STEPS:
        need = f"a run of at most {MAX_STEPS} steps: this one needs {n} ({t_run:.4g} s at {rate_hz:g} Hz)"
        raise InvalidValueError("feed", feed, need)
    t = np.arange(n) * dt
    setup = LoopSetup(
        robot.mechanism,
        C,
        e,
        u,
        d_of(0.0),
        t,
        feed,
        feed / 0.05,  # reach the feed in 50 ms
        deceleration,
        latency,
        standoff,
        s_end,
        arm,
        point,
        line.edges,
        f_nom,
        q_nom,
        b_f,
        b_q,
        noise_sd,
        seed,
        detector,
        kp,
        kd,
        force_limit,
    )
    rec = run_loop(setup)
    depth = rec.depth
    through = np.flatnonzero(depth >= far_exit)
    t_break = float(t[through[0]]) if through.size else None
    overdrill = max(float(depth.max() - far_exit), 0.0)
    recoil = 0.0
    if through.size:
        loaded = max(through[0] - 1, 0)
        w_before = np.concatenate([-rec.thrust[loaded] * u, -rec.torque[loaded] * u])
        recoil = float(-(C @ w_before)[:3] @ u)
    heat_fig = None
    if heat is not False:
        options = heat if isinstance(heat, HeatOptions) else HeatOptions()
        power = rec.torque * omega + rec.thrust * np.maximum(np.gradient(depth, dt), 0.0)
        heat_fig = heat_of_run(t, depth, power, diameter, options)
    opts = {
        "feed_m_s": feed,
        "speed_rpm": speed_rpm,
        "diameter_m": diameter,
        "bone": bone if isinstance(bone, (str, float, int)) else "line",
        "detector": type(detector).__name__,
        "latency_s": latency,
        "deceleration_m_s2": deceleration,
        "noise_sd_N": noise_sd,
        "arm_depth_m": arm,
        "rate_hz": rate_hz,
        "seed": seed,
        "entry_m": e.tolist(),
        "target_m": (e + length * u).tolist(),
    }
    return DrillingRun(
        t,
        depth,
        rec.thrust,
        rec.torque,
        rec.measured,
        rec.tip,
        rec.tip_rigid,
        rec.actuator_forces,
        rec.d,
        rec.feed_command,
        rec.depth_command,
        t_break,
        rec.detected_time,
        rec.stop_time,
        overdrill,
        far_exit,
        recoil,
        heat_fig,
        opts,
    )
