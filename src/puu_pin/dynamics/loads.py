"""Tool wrench of bone drilling: thrust along the drill axis and drilling torque about it.

Model. While the drill advances into the bone (tip past the entry point along the axis and
moving forward), the bone pushes back on the bit with a thrust force T along -k and resists
its rotation with a torque Mz about -spin k, k the drill axis (unit, from the platform to the
tip). The cutting lips engage over the height of the drill point, so both ramp linearly from 0
at the entry to full value at ``engage_depth`` = bit radius / tan(point angle / 2). Outside the
bone, and while the drill backs out, the wrench is zero. Wrench convention of puu_pin: on the
robot at ``drill_tip``, world frame, (force [N]; torque [N m]).

Sources of the former constant magnitudes (bone-drilling literature):

- J. Lee, B. A. Gozen, O. B. Ozdoganlar, "Modeling and experimentation of bone drilling
  forces", Journal of Biomechanics 45(6), 1076-1083, 2012: mechanistic thrust/torque model
  and measurements on bovine cortical bone; thrust of the order of tens of newtons.
- J. Sui, N. Sugita, "Experimental study of thrust force and torque for drilling cortical
  bone", Annals of Biomedical Engineering, 2019 (doi 10.1007/s10439-018-02196-8): thrust and
  torque increase with feed rate, drill diameter and web thickness; highest in bovine cortical
  bone.
- T. MacAvelia, "Force and torque modeling for the drilling of bone for use in orthopaedic
  haptic simulation systems", MASc thesis, Ryerson University, 2012.
- R. K. Pandey, S. S. Panda, "Drilling of bone: a comprehensive review", Journal of Clinical
  Orthopaedics and Trauma 4(1), 15-30, 2013.

The default load (:meth:`DrillingLoad.default`, the one place that says what it is) takes its
magnitudes from the process model (:func:`puu_pin.process.forces`, fitted to the measurements of
T. MacAvelia et al., "Biomechanical measurements of surgical drilling force and torque in human
versus artificial femurs", J. Biomech. Eng. 134(12), 2012): human cortical bone
(:data:`~puu_pin.process.DEFAULT_BONE`), at the feed rate of the feed in use, the default spindle
speed (:data:`~puu_pin.process.DEFAULT_SPEED_RPM`, 1000 rpm) and the design's bit diameter
(2 * bit_radius). :func:`along` and :func:`~puu_pin.dynamics.feed_dynamics` use it when given no
load; :meth:`DrillingLoad.from_process` takes other process inputs.

The former default, the constant 30 N / 0.03 N m (:meth:`DrillingLoad.constant`), stays available.
It was an ASSUMPTION: order-of-magnitude values for a 3.5 mm twist drill in cortical bone at a
feed of 1-3 mm/s, from the studies above, not read from one table of one paper; the process model
gives human cortical bone about 8 times the thrust and 10 times the torque (238 N and 0.29 N m at
3 mm/s, 1000 rpm, 3.5 mm). The 118 deg point angle is the common twist-drill value (Saha, Pal,
Albright 1982 also use it for an improved surgical drill).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puu_pin.design import Design
from puu_pin.dynamics.trajectory import Feed, Trajectory
from puu_pin.exceptions import InvalidValueError
from puu_pin.kinematics import KinematicModel, full_pose, velocity_maps
from puu_pin.process import DEFAULT_BONE, DEFAULT_SPEED_RPM, forces, table_of

CONSTANT_THRUST = 30.0
"""The former default thrust [N], an ASSUMPTION (order of magnitude, see the module docstring);
:meth:`DrillingLoad.constant`."""

CONSTANT_TORQUE = 0.03
"""The former default drilling torque [N m], an ASSUMPTION; :meth:`DrillingLoad.constant`."""

MAX_THRUST = 500.0
"""Largest accepted thrust [N]: measured bone drilling stays near or below 200 N (human femur, MacAvelia
et al. 2012, in puu_pin.process); 500 N is a typo's bound, not a model."""
MAX_TORQUE = 5.0
"""Largest accepted drilling torque [N m] (bone drilling stays below ~1 N m)."""

DEFAULT_POINT_ANGLE = math.radians(118.0)
"""Point angle of a standard twist drill [rad]."""


@dataclass(frozen=True)
class CuttingConditions:
    """The inputs of the process model a load's magnitudes come from (:func:`puu_pin.process.forces`).

    Attributes:
        bone: Material name, or a CT number [HU].
        feed: Feed rate [m/s].
        speed_rpm: Spindle speed [rpm].
        diameter: Drill diameter [m].
    """

    bone: str | float
    feed: float
    speed_rpm: float
    diameter: float

    def as_dict(self) -> dict[str, object]:
        """The conditions, SI units in the keys."""
        return {
            "bone": self.bone,
            "feed_m_s": self.feed,
            "speed_rpm": self.speed_rpm,
            "diameter_m": self.diameter,
        }

    def text(self) -> str:
        """One phrase in the CLI's units: bone, feed [mm/s], speed [rpm], diameter [mm], the table."""
        bone = self.bone if isinstance(self.bone, str) else f"{self.bone:g} HU"
        return (
            f"{bone} at {self.feed * 1e3:.4g} mm/s, {self.speed_rpm:.4g} rpm, "
            f"{self.diameter * 1e3:.4g} mm drill (fitted to {table_of(self.bone)})"
        )


PROCESS_SOURCE = "process model, puu_pin.process.forces"
"""How a load from the process model names its source in tables and JSON."""
CONSTANT_SOURCE = "former constant ASSUMPTION (order of magnitude; puu_pin.dynamics.loads)"
"""How :meth:`DrillingLoad.constant` names its source."""
GIVEN_SOURCE = "constant given as numbers"
"""How a load given as other numbers names its source."""


@dataclass(frozen=True)
class DrillingLoad:
    """Parameters of the drilling wrench (SI).

    Build it with :meth:`default` (the process model at the feed in use: what :func:`along` and
    :func:`~puu_pin.dynamics.feed_dynamics` take without a load), :meth:`from_process` (other
    process inputs), :meth:`constant` (the former 30 N / 0.03 N m assumption) or with the numbers.

    Attributes:
        thrust: Full thrust force [N].
        torque: Full drilling torque [N m].
        point_angle: Drill point angle [rad]; sets the engagement depth with the bit radius.
        engage_depth: Depth over which thrust and torque ramp up [m]; None = bit radius /
            tan(point_angle / 2).
        spin: +1 when the bit turns right-handed about k (a standard drill seen from behind
            turns clockwise), -1 otherwise.
        conditions: The process model's inputs when thrust and torque come from it, else None.
    """

    thrust: float
    torque: float
    point_angle: float = DEFAULT_POINT_ANGLE
    engage_depth: float | None = None
    spin: int = 1
    conditions: CuttingConditions | None = None

    def __post_init__(self) -> None:
        for name, most, unit in (("thrust", MAX_THRUST, "N"), ("torque", MAX_TORQUE, "N m")):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 <= value <= most):
                raise ValueError(
                    f"DrillingLoad.{name} must be between 0 and {most:g} {unit} (a plausible most for "
                    f"drilling bone by hand-held or robot drills); got {value!r}"
                )
        if not 0 < self.point_angle < math.pi:
            raise ValueError(f"DrillingLoad.point_angle must be in (0, pi) rad; got {self.point_angle!r}")
        if self.engage_depth is not None and not (math.isfinite(self.engage_depth) and self.engage_depth > 0):
            raise ValueError(f"DrillingLoad.engage_depth must be positive; got {self.engage_depth!r}")
        if self.spin not in (1, -1):
            raise ValueError(f"DrillingLoad.spin must be +1 or -1; got {self.spin!r}")

    @classmethod
    def from_process(
        cls, feed: float, speed_rpm: float, diameter: float, bone=DEFAULT_BONE, **options
    ) -> DrillingLoad:
        """The load with the process model's thrust and torque (:func:`puu_pin.process.forces`).

        Args:
            feed: Feed rate [m/s].
            speed_rpm: Spindle speed [rpm].
            diameter: Drill diameter [m].
            bone: Material name or CT number [HU].
            **options: The other fields (point_angle, engage_depth, spin).

        Raises:
            InvalidValueError: Inputs outside the process model's ranges, an unknown bone, forces
                above :data:`MAX_THRUST` or :data:`MAX_TORQUE`.
        """
        thrust, torque = forces(feed, speed_rpm, diameter, bone)
        bone = bone if isinstance(bone, str) else float(bone)
        conditions = CuttingConditions(bone, float(feed), float(speed_rpm), float(diameter))
        if not (thrust <= MAX_THRUST and torque <= MAX_TORQUE):
            # typed (a sweep records it as a failed design): a wide bit or a fast feed, not a bug
            raise InvalidValueError(
                "drilling load",
                f"{float(thrust):.4g} N, {float(torque):.4g} N m ({conditions.text()})",
                f"at most {MAX_THRUST:g} N and {MAX_TORQUE:g} N m, the most the load model accepts: "
                "a slower feed or a smaller drill",
            )
        return cls(thrust=float(thrust), torque=float(torque), conditions=conditions, **options)

    @classmethod
    def default(
        cls,
        design: Design,
        feed_rate: float | None = None,
        *,
        bone=DEFAULT_BONE,
        speed_rpm: float = DEFAULT_SPEED_RPM,
        **options,
    ) -> DrillingLoad:
        """The default load: the process model's forces for the bone, feed, speed and the design's bit.

        Args:
            design: The design; its drill diameter is 2 * ``bit_radius``.
            feed_rate: Feed rate of the feed in use [m/s]; None = the default :class:`Feed`'s.
            bone: Material name or CT number [HU] (default :data:`~puu_pin.process.DEFAULT_BONE`).
            speed_rpm: Spindle speed [rpm] (default :data:`~puu_pin.process.DEFAULT_SPEED_RPM`).
            **options: The other fields (point_angle, engage_depth, spin).

        Raises:
            InvalidValueError: A feed, speed, bone or bit outside the process model's ranges, or
                forces above the load's bounds (see :meth:`from_process`).
        """
        feed = Feed().feed_rate if feed_rate is None else feed_rate
        return cls.from_process(feed, speed_rpm, 2.0 * design.bit_radius, bone, **options)

    @classmethod
    def constant(cls, **options) -> DrillingLoad:
        """The former default, 30 N thrust and 0.03 N m torque for every feed, speed and bone.

        An ASSUMPTION (order of magnitude; see the module docstring), kept for comparison with
        results computed before the process model.
        """
        return cls(thrust=CONSTANT_THRUST, torque=CONSTANT_TORQUE, **options)

    @property
    def source(self) -> str:
        """Where thrust and torque come from: the process model and its inputs, or given numbers."""
        if self.conditions is not None:
            return f"{PROCESS_SOURCE}: {self.conditions.text()}"
        if (self.thrust, self.torque) == (CONSTANT_THRUST, CONSTANT_TORQUE):
            return CONSTANT_SOURCE
        return GIVEN_SOURCE

    def as_dict(self) -> dict[str, object]:
        """Thrust, torque and their source as shown and saved (SI, units in the keys)."""
        out: dict[str, object] = {"thrust_N": self.thrust, "torque_Nm": self.torque}
        if self.conditions is None:
            out["source"] = "constant"
        else:
            out["source"] = "process model"
            out.update(self.conditions.as_dict())
            out["table"] = table_of(self.conditions.bone)
        return out

    def engagement(self, design: Design) -> float:
        """Depth of full engagement [m]."""
        if self.engage_depth is not None:
            return float(self.engage_depth)
        return design.bit_radius / math.tan(0.5 * self.point_angle)

    def wrench(self, design: Design, depth, advancing, axis) -> np.ndarray:
        """Wrench (N, 6) at ``drill_tip``, world frame.

        Args:
            design: The design (bit radius for the engagement depth).
            depth: (N,) tip depths past the entry point [m].
            advancing: (N,) True where the drill moves forward along its axis.
            axis: (3,) or (N, 3) unit drill axes k, world.
        """
        depth = np.atleast_1d(np.asarray(depth, dtype=float))
        scale = np.clip(depth / self.engagement(design), 0.0, 1.0) * np.asarray(advancing, dtype=float)
        k = np.broadcast_to(np.asarray(axis, dtype=float), (depth.size, 3))
        out = np.empty((depth.size, 6))
        out[:, :3] = -(self.thrust * scale)[:, None] * k
        out[:, 3:] = -(self.spin * self.torque * scale)[:, None] * k
        return out


@dataclass
class ToolLoad:
    """The drilling wrench along a trajectory.

    Attributes:
        wrench: (N, 6) wrench on the robot at ``drill_tip``, world (force [N]; torque [N m]).
        depth: (N,) tip depth past the entry point along the entry axis [m] (negative outside).
        tip: (N, 3) tip positions [m]; axis (N, 3) drill axes; tip_speed (N,) speed along the
            axis [m/s] (positive advancing).
    """

    wrench: np.ndarray
    depth: np.ndarray
    tip: np.ndarray
    axis: np.ndarray
    tip_speed: np.ndarray


def along(
    design: Design,
    trajectory: Trajectory,
    load: DrillingLoad | None = None,
    *,
    model: KinematicModel | None = None,
) -> ToolLoad:
    """The drilling wrench along a trajectory from :func:`puu_pin.dynamics.trajectory.drilling_feed`.

    The entry point and axis come from ``trajectory.meta`` (``entry_tip_m``, ``axis``); the tip
    pose and velocity from the closed-form kinematics, or from ``model`` (the robot's kinematic
    model: as built, its closure) when given. The hole's entry stays where the feed puts it: the
    bone does not move with the robot's errors, so an as-built tip that sits lower starts cutting
    earlier.

    Without ``load`` the default load (:meth:`DrillingLoad.default`) at the trajectory's feed rate.

    Raises:
        ValueError: A trajectory without an entry point in its meta.
    """
    if "entry_tip_m" not in trajectory.meta or "axis" not in trajectory.meta:
        raise ValueError("the trajectory has no entry point: build it with trajectory.drilling_feed")
    load = load or DrillingLoad.default(design, trajectory.meta.get("feed_rate_m_s"))
    entry = np.asarray(trajectory.meta["entry_tip_m"], dtype=float)
    entry_axis = np.asarray(trajectory.meta["axis"], dtype=float)
    pose = full_pose(design, trajectory.coords) if model is None else model.pose_at(trajectory.coords)
    rot = pose.rotation()
    p = np.stack([pose.x, pose.y, pose.z], axis=-1)
    axis = -rot[..., :, 2]
    tip = p + design.drill_offset * axis
    maps = (
        velocity_maps(design, trajectory.coords)
        if model is None
        else model.velocity_maps(trajectory.coords, "nan")
    )
    twist = np.einsum("nij,nj->ni", maps.twist, trajectory.coords_dot)
    tip_velocity = twist[:, :3] + np.cross(twist[:, 3:], tip - p)
    speed = np.einsum("ni,ni->n", tip_velocity, axis)
    depth = (tip - entry) @ entry_axis
    wrench = load.wrench(design, depth, (depth > 0) & (speed > 0), axis)
    return ToolLoad(wrench=wrench, depth=depth, tip=tip, axis=axis, tip_speed=speed)
