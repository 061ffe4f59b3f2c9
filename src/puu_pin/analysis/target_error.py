"""The error at the target of a drilling plan, end to end: registration, the robot's budget, the load.

Three terms, at the plan's last feed sample (the tip at the target), in the scene's world frame
(the robot frame of the registration; with ``base="free"`` the plan places the base in it):

- registration: the target registration error of the fiducials for their localisation error
  ``fle`` (:func:`puu_pin.registration.tre_covariance`, Fitzpatrick & West 2001; its trace is
  Fitzpatrick, West & Maurer 1998), computed in the image frame and turned by the registration;
- robot: the first-order error budget of the actuators and the geometric tolerances
  (:func:`puu_pin.accuracy.error_budget`), turned from the placed base into the world;
- deflection: the tip's displacement under the drilling thrust along the drill
  (:func:`puu_pin.accuracy.thrust_wrench`, elastic legs; by default the process model's thrust,
  :meth:`puu_pin.dynamics.DrillingLoad.default`), a systematic offset, not a spread.

Combined: the two random terms are independent, so their covariances add; the RMS distance of
the tip from the target is sqrt(trace(cov) + |deflection|^2). The 95 % ellipsoid is the region
(x - deflection)^T cov^-1 (x - deflection) <= chi2_3(0.95) = 7.815 around the offset tip: exact
for Gaussian errors, which the budget's sum of many independent uniform sources and the
registration's Gaussian fiducial errors approach (an assumption, said in the docs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from puu_pin.accuracy import error_budget, thrust_wrench
from puu_pin.analysis.drilling_plan import DrillingError, DrillingPlan
from puu_pin.dynamics import DrillingLoad
from puu_pin.registration import Registration, tre_covariance

CHI2_3_95 = 7.814727903251178
"""The 95 % quantile of the chi-square distribution with 3 degrees of freedom."""


@dataclass(frozen=True)
class TargetError:
    """The error at a plan's target [m], world frame (the registration's robot frame).

    Attributes:
        target: (3,) the target in the world frame [m].
        registration: (3, 3) covariance of the registration's TRE [m^2] (zeros without a scan).
        robot: (3, 3) covariance of the robot's tip error budget at the target pose [m^2].
        deflection: (3,) tip displacement under the drilling thrust [m].
        fle: RMS fiducial localisation error used [m] (NaN without a registration).
        thrust: Drilling thrust of the deflection [N].
        registered: Whether a registration is part of it.
    """

    target: np.ndarray
    registration: np.ndarray
    robot: np.ndarray
    deflection: np.ndarray
    fle: float
    thrust: float
    registered: bool

    @property
    def covariance(self) -> np.ndarray:
        """(3, 3) covariance of the random terms together [m^2]."""
        return self.registration + self.robot

    @property
    def registration_rms(self) -> float:
        """RMS TRE at the target [m]."""
        return math.sqrt(max(float(np.trace(self.registration)), 0.0))

    @property
    def robot_rms(self) -> float:
        """RMS tip error of the robot's budget [m]."""
        return math.sqrt(max(float(np.trace(self.robot)), 0.0))

    @property
    def rms(self) -> float:
        """RMS distance of the tip from the target, all three terms [m]."""
        return math.sqrt(
            max(float(np.trace(self.covariance)), 0.0) + float(self.deflection @ self.deflection)
        )

    def ellipsoid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The 95 % ellipsoid: centre (3,) [m, from the target], semi-axes (3,) [m], axes (3, 3) columns."""
        values, vectors = np.linalg.eigh(self.covariance)
        order = np.argsort(values)[::-1]
        semi = np.sqrt(CHI2_3_95 * np.clip(values[order], 0.0, None))
        return self.deflection.copy(), semi, vectors[:, order]

    def summary(self) -> dict[str, Any]:
        """JSON-able summary, millimetres in the key names."""
        centre, semi, axes = self.ellipsoid()
        return {
            "frame": "robot (the registration's robot frame, the scene's world)",
            "target_mm": (self.target * 1e3).tolist(),
            "registration_tre_mm": self.registration_rms * 1e3 if self.registered else None,
            "fle_mm": self.fle * 1e3 if self.registered else None,
            "robot_budget_mm": self.robot_rms * 1e3,
            "deflection_mm": float(np.linalg.norm(self.deflection)) * 1e3,
            "deflection_vector_mm": (self.deflection * 1e3).tolist(),
            "thrust_N": self.thrust,
            "combined_rms_mm": self.rms * 1e3,
            "ellipsoid_95": {
                "centre_offset_mm": (centre * 1e3).tolist(),
                "semi_axes_mm": (semi * 1e3).tolist(),
                "axes": axes.T.tolist(),
                "chi2": CHI2_3_95,
            },
        }


def target_error(
    robot: Any,
    plan: DrillingPlan,
    registration: Registration | None = None,
    fiducials: np.ndarray | None = None,
    fle: float = math.nan,
    thrust: float | None = None,
    **budget: object,
) -> TargetError:
    """The error at a feasible plan's target: registration TRE, robot budget, deflection (module doc).

    Args:
        robot: The :class:`~puu_pin.Robot` of the plan.
        plan: A feasible :class:`~puu_pin.analysis.DrillingPlan` (its bone frame is the image frame
            when the bone is a scan's).
        registration: The image -> robot registration that placed the bone (None: no scan).
        fiducials: (N, 3) the image-frame fiducials of the registration [m].
        fle: Their RMS localisation error [m].
        thrust: Drilling thrust for the deflection [N]; None = the default load's
            (:meth:`puu_pin.dynamics.DrillingLoad.default`: the process model in human cortical
            bone at the default feed, 1000 rpm and the design's bit).
        **budget: Options of :func:`puu_pin.accuracy.error_budget` (tolerances; compliance options).

    Raises:
        DrillingError: An infeasible plan (it has no target pose), or a registration without
            fiducials.
        RegistrationError: Bad fiducials or fle.
    """
    if not plan.feasible or plan.base is None or plan.scene is None:
        raise DrillingError(f"the target error needs a feasible plan; this one is not: {plan.reason}")
    d = plan.d[-1:]
    if thrust is None:
        thrust = DrillingLoad.default(robot.design).thrust
    budget.setdefault("legs", "elastic")
    result = error_budget(robot, d, wrench=thrust_wrench(robot, d, thrust), **budget)
    R_base = plan.base.rotation
    robot_cov = R_base @ result.covariance[0, :3, :3] @ R_base.T
    deflection = R_base @ result.deflection[0, :3]
    bone = plan.scene.bone.bone  # type: ignore[union-attr]
    registration_cov = np.zeros((3, 3))
    if registration is not None:
        if fiducials is None:
            raise DrillingError("a registration's target error needs its image-frame fiducials")
        R = registration.rotation
        registration_cov = R @ tre_covariance(fiducials, plan.target, fle)[0] @ R.T
    # The target in the world: the plan's bone frame placed by the scene before the base moved.
    target = R_base @ (bone.rotation @ plan.target + bone.translation) + plan.base.translation
    return TargetError(
        target=target,
        registration=registration_cov,
        robot=robot_cov,
        deflection=deflection,
        fle=float(fle) if registration is not None else math.nan,
        thrust=float(thrust),
        registered=registration is not None,
    )


__all__ = ["CHI2_3_95", "TargetError", "target_error"]
