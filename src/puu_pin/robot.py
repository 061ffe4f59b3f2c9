"""The :class:`Robot` facade: one object holding a design's Pinocchio model and its methods.

A thin layer over the description, kinematics, dynamics and collision layers: every method
delegates to the function that owns the computation, and every model attribute is the
mechanism's own (:class:`~puu_pin.description.Mechanism`). The kinematics is the robot's
kinematic model (:func:`~puu_pin.kinematics.kinematic_model`), chosen once when the robot is
built: the closed forms, or the as-built closure for a design with deviations (docs/accuracy.md);
no method asks which.
"""

from __future__ import annotations

import functools
from operator import attrgetter
from typing import Any

import numpy as np
import pinocchio as pin

from puu_pin import accuracy, kinematics
from puu_pin.description import Mechanism, build_mechanism, urdf_to_mjcf
from puu_pin.design import Design
from puu_pin.exceptions import DesignError
from puu_pin.kinematics import Jacobians, KinematicModel, Pose, Singularity


def _batched(coords: dict[str, Any]) -> bool:
    """Whether keyword coordinates hold arrays (a batch) rather than one number each."""
    return any(np.ndim(v) > 0 for v in coords.values())


@functools.cache
def _sample_forces():
    """:func:`puu_pin.dynamics.sample_forces`, imported on first use and then kept.

    Lazy: the dynamics layer loads scipy.linalg (~0.15 s), kept out of ``import puu_pin``; an
    import statement on every call would cost 0.5 us of the 20 of one inverse-dynamics sample.
    """
    from puu_pin.dynamics import sample_forces

    return sample_forces


def _mechanism_attribute(name: str) -> property:
    """The read-only attribute ``name`` of the robot's mechanism."""
    return property(attrgetter(f"mechanism.{name}"))


class Robot:
    """A 3-PUU manipulator: its design, Pinocchio tree model and loop closures.

    Attributes:
        design: The validated :class:`~puu_pin.Design`.
        mechanism: The underlying :class:`~puu_pin.description.Mechanism`; the attributes below
            are its own.
        kinematics: The robot's :class:`~puu_pin.kinematics.KinematicModel`, chosen once: the
            closed forms, or the as-built closure when the design has deviations.
        model: Pinocchio tree model (nq = nv = 15).
        data: A Pinocchio data of ``model``.
        visual_model: Visual geometry model.
        collision_model: Collision geometry model (primitives; no pairs).
        constraint_models: The two 6D closures (``StdVec_RigidConstraintModel``).
        constraint_datas: Their datas.
        actuated_joints: Joint ids of ``actuator_1..3``.
        actuated_q: Indices of the actuators in q.
        actuated_v: Indices of the actuators in v.
        coordinates: Names of the independent coordinates, ``("alpha", "beta", "z")`` for 2R1T,
            ``("x", "y", "z")`` for 3T.
    """

    design = _mechanism_attribute("design")
    model = _mechanism_attribute("model")
    data = _mechanism_attribute("data")
    visual_model = _mechanism_attribute("visual_model")
    collision_model = _mechanism_attribute("collision_model")
    constraint_models = _mechanism_attribute("constraint_models")
    constraint_datas = _mechanism_attribute("constraint_datas")
    actuated_joints = _mechanism_attribute("actuated_joints")
    actuated_q = _mechanism_attribute("actuated_q")
    actuated_v = _mechanism_attribute("actuated_v")
    coordinates = _mechanism_attribute("design.coordinates")

    def __init__(self, design: Design) -> None:
        self.mechanism: Mechanism = build_mechanism(design)
        # Chosen once: the closed forms, or the as-built closure for a design with deviations.
        self.kinematics: KinematicModel = kinematics.kinematic_model(design, self.mechanism)

    def __repr__(self) -> str:
        closures = len(self.constraint_models)
        return f"Robot(mobility={self.design.mobility!r}, nq={self.model.nq}, closures={closures})"

    # -- description ----------------------------------------------------------------------
    def urdf(self) -> str:
        """The tree URDF text of this design."""
        return self.mechanism.urdf

    def mjcf(self) -> str:
        """The MJCF text of this design (tree, weld closures, slider actuators)."""
        return urdf_to_mjcf(self.mechanism.urdf, self.design)

    def neutral(self) -> np.ndarray:
        """The home configuration: q = 0 (closed by construction), as-built the readings d = 0."""
        return self.kinematics.neutral()

    # -- kinematics -----------------------------------------------------------------------
    def ik(self, on_unreachable: str = "raise", check_limits: bool = True, **coords: Any):
        """Actuator displacements d (..., 3) [m] for the independent coordinates.

        Args:
            on_unreachable: ``"raise"`` or ``"nan"`` (then returns ``(d, mask)``).
            check_limits: Check the stroke and U-joint limits (reach is always checked).
            **coords: ``alpha=, beta=, z=`` (2R1T, rad and m) or ``x=, y=, z=`` (3T, m).

        Raises:
            UnreachablePoseError: Naming the leg, the reason and the margin.
            ValueError: Unknown/missing coordinates, NaN or infinite input.
        """
        return self.kinematics.ik(on_unreachable, check_limits, **coords)

    def platform_pose(self, **coords: Any) -> tuple[Pose, pin.SE3 | list[pin.SE3]]:
        """Full pose (x, y, z, alpha, beta, gamma) and SE3 of ``platform`` for the coordinates."""
        pose = self.kinematics.pose_at(kinematics.coordinates_array(self.design, coords))
        return pose, pose.se3()

    def fk(self, d: np.ndarray, seed: Pose | np.ndarray | None = None, on_failure: str = "raise") -> Pose:
        """Platform pose for actuator displacements d (3,) or (N, 3) [m].

        See :func:`puu_pin.kinematics.forward.fk`; as-built (readings d), see
        :func:`puu_pin.kinematics.as_built_fk`.
        """
        return self.kinematics.fk(d, seed, on_failure)

    def configuration(
        self,
        d: np.ndarray,
        seed: Pose | np.ndarray | None = None,
        verify: bool = True,
        on_failure: str = "raise",
    ) -> np.ndarray:
        """Closed Pinocchio configuration q (nq,) or (N, nq) for actuator displacements d [m]."""
        return self.kinematics.configuration(d, seed, verify, on_failure)

    def configuration_velocity(self, d: np.ndarray, d_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q_dot) on the constraint manifold for d [m] and d_dot [m/s], (3,) or (N, 3)."""
        return self.kinematics.states(d, d_dot)

    def configuration_acceleration(
        self, d: np.ndarray, d_dot: np.ndarray, d_ddot: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q_dot, q_ddot) on the constraint manifold for d, d_dot, d_ddot, (3,) or (N, 3), SI."""
        return self.kinematics.states(d, d_dot, d_ddot)

    def jacobians(
        self, pose: Pose | np.ndarray | None = None, on_unreachable: str = "raise", **coords: Any
    ) -> Jacobians:
        """A, B, J = A^-1 B and the 6 x 3 platform twist map (:mod:`puu_pin.kinematics.jacobians`).

        As-built: :func:`puu_pin.kinematics.as_built_velocity_maps` (from the closure equations).

        Args:
            pose: A :class:`Pose`, or independent coordinates (..., 3); or give them as keywords.
            on_unreachable: ``"raise"`` (default): :class:`UnreachablePoseError` for the first
                pose whose legs cannot reach their rails (as :meth:`ik`); ``"nan"``: NaN there.
            **coords: The independent coordinates as keywords, instead of ``pose``.

        Raises:
            UnreachablePoseError: Naming the leg, the pose and its index in a batch.
        """
        c = self._coords_array(pose, coords)
        scalar = pose is None and not _batched(coords)
        return self.kinematics.velocity_maps(c, on_unreachable, scalar=scalar)

    def singularity(
        self,
        pose: Pose | np.ndarray | None = None,
        threshold: float = 1e-6,
        on_unreachable: str = "raise",
        **coords: Any,
    ) -> Singularity:
        """Singularity measures and classification; see :mod:`puu_pin.kinematics.singularities`.

        det A, det B (normalised), cond(J) (angle columns / r), the wrench singular values and
        the Type I / II / III / constraint class. ``on_unreachable`` as in :meth:`jacobians`
        (``"nan"``: NaN measures at the poses that do not assemble).

        Raises:
            UnreachablePoseError: Naming the leg, the pose and its index in a batch.
        """
        c = self._coords_array(pose, coords)
        scalar = pose is None and not _batched(coords)
        return self.kinematics.singularity(c, threshold, on_unreachable, scalar=scalar)

    def drill_tip(self, d: np.ndarray, **fk_options: Any) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and rotation of the ``drill_tip`` frame (world) for actuator displacements d."""
        return kinematics.tool_pose(self.design, self.kinematics.fk(d, **fk_options))

    def tool_ik(self, tip_z: Any, on_unreachable: str = "raise", **direction: Any):
        """Actuator displacements for a drill direction and a tool-tip height tip_z [m].

        The direction is ``alpha=, beta=`` or ``axis=`` (2R1T), ``x=, y=`` (3T).
        """
        return self.kinematics.tool_ik(tip_z, on_unreachable, **direction)

    def _coords_array(self, pose: Pose | np.ndarray | None, coords: dict[str, Any]) -> np.ndarray:
        if pose is None:
            c = kinematics.coordinates_array(self.design, coords)
        elif isinstance(pose, Pose):
            c = pose.coordinates(self.coordinates)
        else:
            c = np.asarray(pose, dtype=float)
        c = np.atleast_2d(c).reshape(-1, 3)
        if not np.all(np.isfinite(c)):
            raise ValueError("pose coordinates must be finite")
        return c

    # -- dynamics -------------------------------------------------------------------------
    def inverse_dynamics(
        self,
        d: np.ndarray,
        d_dot: np.ndarray,
        d_ddot: np.ndarray,
        tool_wrench: np.ndarray | None = None,
        details: bool = False,
        reactions: bool = False,
    ):
        """Actuator forces f (..., 3) [N] for d [m], d_dot [m/s], d_ddot [m/s^2], (3,) or (N, 3).

        ``tool_wrench`` (6,) or (N, 6) is (force [N]; torque [N m]) on the tool at ``drill_tip``,
        world frame. With ``details`` (or ``reactions``) returns the full
        :class:`~puu_pin.dynamics.InverseDynamicsResult` (closure wrenches, joint reactions).
        See :func:`puu_pin.dynamics.joint_space.inverse_dynamics`.
        """
        if not (details or reactions):  # one (3,) sample: the compiled path, else None
            force = _sample_forces()(self.mechanism, d, d_dot, d_ddot, tool_wrench)
            if force is not None:
                return force
        # lazy: the dynamics layer loads scipy.linalg (~0.15 s), kept out of ``import puu_pin``
        from puu_pin.dynamics import inverse_dynamics

        result = inverse_dynamics(self.mechanism, d, d_dot, d_ddot, tool_wrench, reactions=reactions)
        if details or reactions:
            return result
        return result.force[0] if np.ndim(d) == 1 else result.force

    def inverse_dynamics_pose(
        self,
        coords: Any,
        coords_dot: np.ndarray | None = None,
        coords_ddot: np.ndarray | None = None,
        tool_wrench: np.ndarray | None = None,
        details: bool = False,
        reactions: bool = False,
        check_limits: bool = True,
    ):
        """Actuator forces f (..., 3) [N] along task coordinates, or along a Trajectory.

        ``coords`` (3,) or (N, 3) is (alpha, beta, z) or (x, y, z) with its rates and
        accelerations, or a :class:`~puu_pin.dynamics.trajectory.Trajectory` (then leave them None).
        See :func:`puu_pin.dynamics.task_space.inverse_dynamics_pose`.
        """
        # lazy: the dynamics layer loads scipy.linalg (~0.15 s), kept out of ``import puu_pin``
        from puu_pin.dynamics import Trajectory, inverse_dynamics_pose

        result = inverse_dynamics_pose(
            self.mechanism,
            coords,
            coords_dot,
            coords_ddot,
            tool_wrench,
            check_limits=check_limits,
            reactions=reactions,
        )
        if details or reactions:
            return result
        return (
            result.force[0] if not isinstance(coords, Trajectory) and np.ndim(coords) == 1 else result.force
        )

    # -- accuracy -------------------------------------------------------------------------
    def tip_compliance(self, d: np.ndarray, **options: Any) -> np.ndarray:
        """6x6 compliance of ``drill_tip`` (world, (linear, angular)) at d; see :mod:`puu_pin.accuracy`."""
        return accuracy.tip_compliance(self, d, **options)

    def tip_deflection(self, d: np.ndarray, wrench: np.ndarray, **options: Any) -> np.ndarray:
        """Small tip displacement and rotation (m, rad; world) under a tip wrench.

        See :func:`puu_pin.accuracy.tip_deflection`.
        """
        return accuracy.tip_deflection(self, d, wrench, **options)

    # -- collision ------------------------------------------------------------------------
    def collisions(self, d: np.ndarray, scene: Any = None, drill: Any = None):
        """Colliding pairs at actuator displacements d (3,) or (N, 3) [m]; ``result[k]`` lists names.

        Default scene: the procedural bone at its default pose.
        See :func:`puu_pin.collision.queries.collisions`.
        """
        # lazy: the collision layer loads trimesh and builds the bone grid, kept out of ``import puu_pin``
        from puu_pin.collision import collisions

        return collisions(self.design, d, scene=scene, drill=drill)

    def distances(self, d: np.ndarray, scene: Any = None, on_unreachable: str = "raise"):
        """Signed minimum distance [m] of every scene pair at d (3,) or (N, 3) [m].

        A displacement outside the stroke raises like :meth:`fk` (``on_unreachable="nan"``: NaN
        distances there). See :func:`puu_pin.collision.queries.distances`.
        """
        # lazy: the collision layer loads trimesh and builds the bone grid, kept out of ``import puu_pin``
        from puu_pin.collision import distances

        return distances(self.design, d, scene=scene, on_unreachable=on_unreachable)


def load(design: Design | None = None, **params: Any) -> Robot:
    """Build a :class:`Robot` from a design or from keyword parameters.

    Args:
        design: A ready :class:`Design`; keyword parameters given as well change it.
        **params: Design parameters (SI; short names r, L, R accepted), and ``deviations``: the
            as-built deviations, a dict such as ``{"leg_1.base": [dx, dy, dz]}`` (SI) or a
            :class:`~puu_pin.design.Deviations` (see docs/accuracy.md).

    Raises:
        DesignError: For an unknown parameter or an invalid value, or a ``design`` that is not a
            :class:`Design` (a dict: pass ``load(**params)`` or ``Design.from_params(**params)``).
        AccuracyError: For a bad deviation (naming its key), or deviations too large to close the
            home pose.
    """
    if design is not None:
        if not isinstance(design, Design):
            hint = "load(**params) or Design.from_params(**params)" if isinstance(design, dict) else ""
            valid = f"a Design, or keyword parameters{'; use ' + hint if hint else ''}"
            raise DesignError("design", design, f"{valid} (got {type(design).__name__})")
        if params:
            design = design.replace(**params)
        return Robot(design)
    return Robot(Design.from_params(**params))
