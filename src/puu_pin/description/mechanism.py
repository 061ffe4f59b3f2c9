"""Pinocchio objects of a design: the tree model, its geometry and the loop-closure constraints.

Nothing here knows the closed-form kinematics; this module only builds what any Pinocchio tool
needs and measures closure residuals.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from puu_pin.description.names import ACTUATED_JOINTS, CLOSURES, LEG_JOINTS, LEGS
from puu_pin.description.urdf import render_urdf
from puu_pin.design import Design

GRAVITY = np.array([0.0, 0.0, -9.81])
"""Gravity in the world frame [m/s^2]."""

_BASE_GEOMETRY_NAMES = {f"base_{2 * k}": f"rail_{k + 1}" for k in range(3)} | {
    f"base_{2 * k + 1}": f"base_beam_{k + 1}" for k in range(3)
}


def _rename_geometry(geometry_model: pin.GeometryModel) -> None:
    # Pinocchio names URDF geometries "<link>_<index>"; give each one its part's name.
    for geometry in geometry_model.geometryObjects:
        name = geometry.name
        if name in _BASE_GEOMETRY_NAMES:
            geometry.name = _BASE_GEOMETRY_NAMES[name]
        elif name.endswith("_0"):
            geometry.name = name[:-2]


@dataclass
class Mechanism:
    """The Pinocchio model of a design with its closures.

    Built by :func:`build_mechanism`; the datas and the joint indices follow from the model.

    Attributes:
        design: The design this was built from.
        urdf: The rendered tree URDF text.
        model: Tree model, nq = nv = 15, gravity -9.81 m/s^2 along world z.
        visual_model: Visual geometry (primitives), built from the URDF on first use.
        collision_model: Collision geometry (primitives, no pairs registered), likewise.
        constraint_models: The two 6D loop closures, ``StdVec_RigidConstraintModel`` of
            ``CONTACT_6D`` in the LOCAL frame of the platform anchor (frame 1).
        data: A data of ``model``.
        constraint_datas: Matching datas.
        actuated_joints: Joint ids of ``actuator_1..3``.
        actuated_q: Indices in q of the actuators.
        actuated_v: Indices in v of the actuators.
        leg_q: (3, 5) indices in q of each leg's joints: actuator, proximal a/b, distal a/b.
    """

    design: Design
    urdf: str
    model: pin.Model
    constraint_models: pin.StdVec_RigidConstraintModel
    data: pin.Data = field(init=False)
    constraint_datas: pin.StdVec_RigidConstraintData = field(init=False)
    actuated_joints: tuple[int, int, int] = field(init=False)
    actuated_q: np.ndarray = field(init=False)
    actuated_v: np.ndarray = field(init=False)
    leg_q: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        model = self.model
        self.data, self.constraint_datas = self.new_datas()
        self.actuated_joints = tuple(model.getJointId(name) for name in ACTUATED_JOINTS)  # type: ignore[assignment]
        self.actuated_q = np.array([model.joints[j].idx_q for j in self.actuated_joints])
        self.actuated_v = np.array([model.joints[j].idx_v for j in self.actuated_joints])
        self.leg_q = np.array([[model.joints[model.getJointId(n)].idx_q for n in leg] for leg in LEG_JOINTS])
        assert self.leg_q.shape == (len(LEGS), 5)

    @functools.cached_property
    def visual_model(self) -> pin.GeometryModel:
        """Visual geometry model (primitives), built on first use (most computations need none)."""
        return _geometry(self.model, self.urdf, pin.GeometryType.VISUAL)

    @functools.cached_property
    def collision_model(self) -> pin.GeometryModel:
        """Collision geometry model (primitives, no pairs registered), built on first use."""
        return _geometry(self.model, self.urdf, pin.GeometryType.COLLISION)

    def new_datas(self) -> tuple[pin.Data, pin.StdVec_RigidConstraintData]:
        """A fresh data of the model and fresh constraint datas, for a solver that keeps its own."""
        constraint_datas = pin.StdVec_RigidConstraintData()
        for constraint in self.constraint_models:
            constraint_datas.append(constraint.createData())
        return self.model.createData(), constraint_datas

    def frame_id(self, name: str) -> int:
        """Id of a frame, with a clear error for an unknown name."""
        if not self.model.existFrame(name):
            names = ", ".join(f.name for f in self.model.frames)
            raise KeyError(f"no frame {name!r} in the model; frames are: {names}")
        return self.model.getFrameId(name)


def build_mechanism(design: Design) -> Mechanism:
    """Build the Pinocchio tree model and loop closures of a design (the geometry on first use)."""
    urdf = render_urdf(design)
    model = pin.buildModelFromXML(urdf)
    model.gravity.linear = GRAVITY
    return Mechanism(design, urdf, model, closure_constraints(model))


def _geometry(model: pin.Model, urdf: str, kind: pin.GeometryType) -> pin.GeometryModel:
    geometry = pin.buildGeomFromUrdfString(model, urdf, kind)
    _rename_geometry(geometry)
    return geometry


def closure_constraints(model: pin.Model) -> pin.StdVec_RigidConstraintModel:
    """The two 6D loop closures of :data:`CLOSURES` on ``model``, from its frames as they are.

    Each weld is a ``CONTACT_6D`` ``RigidConstraintModel`` in the LOCAL frame of its platform
    anchor (frame 1), named ``"frame1=frame2"``.
    """
    out = pin.StdVec_RigidConstraintModel()
    for closure in CLOSURES:
        frame1 = model.frames[model.getFrameId(closure.frame1)]
        frame2 = model.frames[model.getFrameId(closure.frame2)]
        constraint = pin.RigidConstraintModel(
            pin.ContactType.CONTACT_6D,
            model,
            frame1.parentJoint,
            frame1.placement,
            frame2.parentJoint,
            frame2.placement,
            pin.ReferenceFrame.LOCAL,
        )
        constraint.name = f"{closure.frame1}={closure.frame2}"
        out.append(constraint)
    return out


def closure_residual(mechanism: Mechanism, q: np.ndarray) -> np.ndarray:
    """Closure error of a configuration: log6 of every weld, stacked, shape (12,).

    Uses ``pin.log6(c1Mc2)`` (the constraint data's placement error stays zero after ``calc``,
    see docs/pinocchio4.md). Linear parts in m, angular parts in rad.
    """
    model, data = mechanism.model, mechanism.data
    pin.forwardKinematics(model, data, q)
    out = []
    for cm, cd in zip(mechanism.constraint_models, mechanism.constraint_datas, strict=True):
        cm.calc(model, data, cd)
        out.append(pin.log6(cd.c1Mc2).vector)
    return np.concatenate(out)


def constraint_jacobian(mechanism: Mechanism, q: np.ndarray) -> np.ndarray:
    """Constraint Jacobian Jc (12, nv) at q, LOCAL frame of each platform anchor."""
    model, data = mechanism.model, mechanism.data
    pin.computeJointJacobians(model, data, q)
    for cm, cd in zip(mechanism.constraint_models, mechanism.constraint_datas, strict=True):
        cm.calc(model, data, cd)
    return pin.getConstraintsJacobian(model, data, mechanism.constraint_models, mechanism.constraint_datas)
