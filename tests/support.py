"""Shared helpers of the tests: random valid designs and closed configurations by plain Newton."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from puu_pin import Design
from puu_pin.description.mechanism import Mechanism, closure_residual, constraint_jacobian

MOBILITIES = ("2R1T", "3T")


def random_design(rng: np.random.Generator, mobility: str | None = None) -> Design:
    """A valid design drawn around the paper's, every consistency rule of Design respected."""
    r = rng.uniform(0.03, 0.09)
    length = rng.uniform(0.05, 0.14)
    return Design(
        mobility=mobility or str(rng.choice(MOBILITIES)),
        platform_radius=r,
        leg_length=length,
        theta0=math.radians(rng.uniform(40.0, 80.0)),
        stroke=rng.uniform(0.02, 0.08),
        leg_radius=rng.uniform(0.002, 0.006),
        joint_radius=rng.uniform(0.003, 0.007),
        drill_offset=rng.uniform(0.06, 0.15),
        bit_length=rng.uniform(0.01, 0.05),
        drill_mass=rng.uniform(0.1, 1.0),
        link_density=rng.uniform(1000.0, 8000.0),
    )


def wide_design(r: float, length: float, theta0_deg: float, mobility: str = "2R1T") -> Design:
    """A design of the given main dimensions with a long stroke and wide U-joint limits, so that
    property tests of the kinematics reach far from home; the small parts scale with r."""
    return Design(
        mobility=mobility,
        platform_radius=r,
        leg_length=length,
        theta0=math.radians(theta0_deg),
        stroke=0.1,
        proximal_u_limit=1.5,
        distal_u_limit=1.5,
        joint_radius=min(0.006, r / 3),
        drill_body_radius=min(0.012, r / 2),
        bit_radius=min(0.00175, r / 5),
    )


def newton_close(
    mechanism: Mechanism,
    q0: np.ndarray,
    free_v: np.ndarray | None = None,
    tol: float = 1e-13,
    iters: int = 60,
) -> np.ndarray:
    """Close the loops from q0 by a plain Newton iteration q <- q + pinv(Jc) r on the free velocities.

    The residual r is log6 of each weld (see puu_pin.description.mechanism.closure_residual); near closure its
    Jacobian is -Jc, hence the sign. Raises AssertionError when it does not converge.
    """
    model = mechanism.model
    free = np.arange(model.nv) if free_v is None else np.asarray(free_v)
    q = q0.copy()
    for _ in range(iters):
        residual = closure_residual(mechanism, q)
        if np.max(np.abs(residual)) < tol:
            return q
        jacobian = constraint_jacobian(mechanism, q)[:, free]
        dv = np.zeros(model.nv)
        dv[free] = np.linalg.pinv(jacobian) @ residual
        q = pin.integrate(model, q, dv)
    raise AssertionError(f"Newton on the closure did not converge: {np.max(np.abs(residual)):.3e}")


def random_closed_configuration(
    mechanism: Mechanism, rng: np.random.Generator, spread: float = 0.3
) -> np.ndarray:
    """A closed configuration: random actuator displacements (held fixed), passive joints solved."""
    model = mechanism.model
    stroke = mechanism.design.stroke
    q = pin.neutral(model)
    q[mechanism.actuated_q] = rng.uniform(-spread, spread, 3) * stroke
    passive = np.setdiff1d(np.arange(model.nv), mechanism.actuated_v)
    q[passive] += rng.normal(0.0, 0.01, passive.size)
    return newton_close(mechanism, q, passive)
