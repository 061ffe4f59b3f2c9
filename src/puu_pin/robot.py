"""The :class:`Robot` facade: one object holding a design's Pinocchio model and its methods.

A thin layer over the description, kinematics, dynamics and collision layers: every method
delegates to the function that owns the computation, and every model attribute is the
mechanism's own (:class:`~puu_pin.description.Mechanism`). For a design with deviations (an
as-built robot) every method delegates to :mod:`puu_pin.accuracy` instead (docs/accuracy.md).
"""

from __future__ import annotations

from operator import attrgetter
from typing import Any

import numpy as np
import pinocchio as pin

from puu_pin import accuracy, kinematics
from puu_pin.description import Mechanism, build_mechanism, urdf_to_mjcf
from puu_pin.design import Design
from puu_pin.exceptions import DesignError, UnreachablePoseError
from puu_pin.kinematics import Jacobians, Pose, Singularity

REACH_TOLERANCE = 1e-9
"""A leg that misses its rail by less than this [m] counts as reaching it (rounding of a horizontal leg)."""


def _batched(coords: dict[str, Any]) -> bool:
    """Whether keyword coordinates hold arrays (a batch) rather than one number each."""
    return any(np.ndim(v) > 0 for v in coords.values())


def _mechanism_attribute(name: str) -> property:
    """The read-only attribute ``name`` of the robot's mechanism."""
    return property(attrgetter(f"mechanism.{name}"))


class Robot:
    """A 3-PUU manipulator: its design, Pinocchio tree model and loop closures.

    Attributes:
        design: The validated :class:`~puu_pin.Design`.
        mechanism: The underlying :class:`~puu_pin.description.Mechanism`; the attributes below
            are its own.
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
        if design.as_built:
            accuracy.check_home_closes(design, design.deviations)
        self.mechanism: Mechanism = build_mechanism(design)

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
        if self.design.as_built:
            return accuracy.as_built_configuration(self.mechanism, np.zeros(3))
        return pin.neutral(self.model)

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
        if self.design.as_built:
            return accuracy.as_built_ik(self.mechanism, on_unreachable, check_limits, **coords)
        return kinematics.ik(self.design, on_unreachable=on_unreachable, check_limits=check_limits, **coords)

    def platform_pose(self, **coords: Any) -> tuple[Pose, pin.SE3 | list[pin.SE3]]:
        """Full pose (x, y, z, alpha, beta, gamma) and SE3 of ``platform`` for the coordinates."""
        if self.design.as_built:  # the pose the as-built closure gives these coordinates
            pose = accuracy.as_built_fk(self.design, self.ik(check_limits=False, **coords))
            return pose, pose.se3()
        pose = kinematics.full_pose(
            self.design, np.stack(kinematics.coordinate_arrays(self.design, coords), -1)
        )
        return pose, pose.se3()

    def fk(self, d: np.ndarray, seed: Pose | np.ndarray | None = None, on_failure: str = "raise") -> Pose:
        """Platform pose for actuator displacements d (3,) or (N, 3) [m].

        See :func:`puu_pin.kinematics.forward.fk`; as-built (readings d, no seed needed), see
        :func:`puu_pin.accuracy.as_built_fk`.
        """
        if self.design.as_built:
            return accuracy.as_built_fk(self.design, d, on_failure)
        return kinematics.fk(self.design, d, seed=seed, on_failure=on_failure)

    def configuration(
        self,
        d: np.ndarray,
        seed: Pose | np.ndarray | None = None,
        verify: bool = True,
        on_failure: str = "raise",
    ) -> np.ndarray:
        """Closed Pinocchio configuration q (nq,) or (N, nq) for actuator displacements d [m]."""
        if self.design.as_built:
            return accuracy.as_built_configuration(self.mechanism, d, verify, on_failure)
        return kinematics.configuration(self.mechanism, d, seed=seed, verify=verify, on_failure=on_failure)

    def configuration_velocity(self, d: np.ndarray, d_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q_dot) on the constraint manifold for d [m] and d_dot [m/s], (3,) or (N, 3)."""
        if self.design.as_built:
            return accuracy.as_built_states(self.mechanism, d, d_dot)
        return kinematics.manifold_states(self.mechanism, d, d_dot)

    def configuration_acceleration(
        self, d: np.ndarray, d_dot: np.ndarray, d_ddot: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q_dot, q_ddot) on the constraint manifold for d, d_dot, d_ddot, (3,) or (N, 3), SI."""
        if self.design.as_built:
            return accuracy.as_built_states(self.mechanism, d, d_dot, d_ddot)
        return kinematics.manifold_states(self.mechanism, d, d_dot, d_ddot)

    def jacobians(
        self, pose: Pose | np.ndarray | None = None, on_unreachable: str = "raise", **coords: Any
    ) -> Jacobians:
        """A, B, J = A^-1 B and the 6 x 3 platform twist map (:mod:`puu_pin.kinematics.jacobians`).

        As-built: :func:`puu_pin.accuracy.as_built_velocity_maps` (from the closure equations).

        Args:
            pose: A :class:`Pose`, or independent coordinates (..., 3); or give them as keywords.
            on_unreachable: ``"raise"`` (default): :class:`UnreachablePoseError` for the first
                pose whose legs cannot reach their rails (as :meth:`ik`); ``"nan"``: NaN there.
            **coords: The independent coordinates as keywords, instead of ``pose``.

        Raises:
            UnreachablePoseError: Naming the leg, the pose and its index in a batch.
        """
        c = self._coords_array(pose, coords)
        if self.design.as_built:
            return accuracy.as_built_velocity_maps(self.mechanism, c, on_unreachable)
        self._check_reachable(c, on_unreachable, scalar=pose is None and not _batched(coords))
        with np.errstate(divide="ignore", invalid="ignore"):
            return kinematics.velocity_maps(self.design, c)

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
        if self.design.as_built:  # the as-built velocity maps and wrench geometry
            return accuracy.as_built_singularity(self.mechanism, c, threshold, on_unreachable)
        self._check_reachable(c, on_unreachable, scalar=pose is None and not _batched(coords))
        return kinematics.singularity(self.design, c, threshold)

    def _check_reachable(self, c: np.ndarray, on_unreachable: str, scalar: bool) -> None:
        """Raise for the first pose of ``c`` (N, 3) whose legs cannot reach their rails.

        Only the geometric reach counts (as ``ik(check_limits=False)``): the velocity maps are
        defined beyond the stroke, not where a leg is shorter than its distance to the rail.
        """
        if on_unreachable not in ("raise", "nan"):
            raise ValueError(f"on_unreachable must be 'raise' or 'nan'; got {on_unreachable!r}")
        if on_unreachable == "nan":
            return
        names = self.coordinates
        _, ok = kinematics.ik(
            self.design, on_unreachable="nan", check_limits=False, **dict(zip(names, c.T, strict=True))
        )
        bad = np.flatnonzero(~np.asarray(ok, dtype=bool))
        if bad.size == 0:
            return
        for k in bad:
            try:
                kinematics.ik(self.design, check_limits=False, **dict(zip(names, c[k], strict=True)))
            except UnreachablePoseError as error:
                if error.margin >= -REACH_TOLERANCE:
                    continue  # a leg exactly horizontal (a Type I pose) misses by rounding only
                pose = ", ".join(f"{n}={v:.6g}" for n, v in zip(names, c[k], strict=True))
                index = None if scalar else int(k)
                raise UnreachablePoseError(error.leg, error.reason, error.margin, index, pose) from None

    def drill_tip(self, d: np.ndarray, **fk_options: Any) -> tuple[np.ndarray, np.ndarray]:
        """Position [m] and rotation of the ``drill_tip`` frame (world) for actuator displacements d."""
        if self.design.as_built:
            fk_options.pop("seed", None)  # the as-built FK is seeded by the nominal closed form
            return kinematics.tool_pose(self.design, accuracy.as_built_fk(self.design, d, **fk_options))
        return kinematics.tool_pose_from_actuators(self.design, d, **fk_options)

    def tool_ik(self, tip_z: Any, on_unreachable: str = "raise", **direction: Any):
        """Actuator displacements for a drill direction and a tool-tip height tip_z [m].

        The direction is ``alpha=, beta=`` or ``axis=`` (2R1T), ``x=, y=`` (3T).
        """
        if self.design.as_built:
            return accuracy.as_built_tool_ik(self.mechanism, tip_z, on_unreachable, **direction)
        return kinematics.tool_ik(self.design, tip_z, on_unreachable=on_unreachable, **direction)

    def _coords_array(self, pose: Pose | np.ndarray | None, coords: dict[str, Any]) -> np.ndarray:
        if pose is None:
            c = np.stack(kinematics.coordinate_arrays(self.design, coords), axis=-1)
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
        # lazy: the dynamics layer loads scipy.linalg (~0.15 s), kept out of ``import puu_pin``
        from puu_pin.dynamics import inverse_dynamics, sample_forces

        if self.design.as_built:
            args = (self.mechanism, d, d_dot, d_ddot, tool_wrench, reactions)
            result = accuracy.as_built_inverse_dynamics(*args)
        else:
            if not (details or reactions):  # one (3,) sample: the compiled path, else None
                force = sample_forces(self.mechanism, d, d_dot, d_ddot, tool_wrench)
                if force is not None:
                    return force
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

        solve = accuracy.as_built_inverse_dynamics_pose if self.design.as_built else inverse_dynamics_pose
        result = solve(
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
        if self.design.as_built:  # the queries on the as-built placements
            return accuracy.as_built_collisions(self.design, d, scene=scene, drill=drill)
        # lazy: the collision layer loads trimesh and builds the bone grid, kept out of ``import puu_pin``
        from puu_pin.collision import collisions

        return collisions(self.design, d, scene=scene, drill=drill)

    def distances(self, d: np.ndarray, scene: Any = None, on_unreachable: str = "raise"):
        """Signed minimum distance [m] of every scene pair at d (3,) or (N, 3) [m].

        A displacement outside the stroke raises like :meth:`fk` (``on_unreachable="nan"``: NaN
        distances there). See :func:`puu_pin.collision.queries.distances`.
        """
        if self.design.as_built:  # the queries on the as-built placements
            return accuracy.as_built_distances(self.design, d, scene=scene, on_unreachable=on_unreachable)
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
