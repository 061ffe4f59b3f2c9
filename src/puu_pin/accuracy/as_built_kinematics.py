"""The Robot's kinematics for a design with deviations: FK, IK, the tool, closed configurations.

What stays closed form and what becomes Newton (docs/accuracy.md):

- The readings for a platform pose stay closed form (one quadratic per tilted rail,
  :func:`~puu_pin.accuracy.as_built.as_built_readings`), but with deviations the pose is no longer
  fixed by the independent coordinates alone: the parasitic components (2R1T: x, y, gamma; 3T:
  the three angles, which are zero only for the nominal robot) follow from the closure. So
  :func:`ik` and :func:`tool_ik` are Newton on the six closure equations of
  :func:`~puu_pin.accuracy.as_built.closure_equations` in the three unknown pose components and
  the three true displacements, seeded by the nominal closed form.
- :func:`fk` is Newton on the same equations in the six pose components
  (:func:`~puu_pin.accuracy.as_built.as_built_platform`).
- :func:`configuration` is Newton on the Pinocchio closure itself (log6 of both welds, the 12
  passive joints of the as-built model rendered from the xacro), seeded by the nominal closed-form
  angles; velocities and accelerations are then the exact linear solves of
  :mod:`puu_pin.kinematics.manifold`, which hold for any closed configuration.

Readings d are what the actuators show: the joint value of the model is d - zero.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from puu_pin import kinematics
from puu_pin.accuracy.as_built import TOLERANCE, AsBuiltLegs, as_built_platform, closure_equations
from puu_pin.description import Mechanism, closure_residual, constraint_jacobian
from puu_pin.design import Design
from puu_pin.exceptions import KinematicsError, UnreachablePoseError
from puu_pin.kinematics import REACH, REASONS, STROKE, U_JOINT, IKResult, Pose, angles_xyz, rotation_xyz
from puu_pin.kinematics.manifold import checked_rates

ITERATIONS = 30
FD_STEP = 1e-7
"""Central-difference step of the Newton Jacobians of :func:`ik` and :func:`tool_ik` [m, rad]."""

CLOSURE_TOLERANCE = 1e-13
"""Newton on the Pinocchio closure stops when every log6 component is below this..."""

CLOSURE_FLOOR = 1e-12
"""...or, once below this, when a step no longer halves the residual (the rounding floor)."""


# -- forward --------------------------------------------------------------------------------------
def fk(design: Design, d: np.ndarray, on_failure: str = "raise") -> Pose:
    """Platform pose of the as-built robot for readings d (3,) or (N, 3) [m], world frame.

    Raises:
        ValueError: Bad shape, NaN/inf, unknown ``on_failure``.
        UnreachablePoseError: A true displacement (reading - zero) outside the stroke.
        KinematicsError: Newton did not close a pose.
    """
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan'; got {on_failure!r}")
    scalar = np.ndim(d) == 1
    dd = kinematics.check_actuators(design, d)
    ok = _stroke_ok(design, dd, on_failure == "raise", scalar)
    P = np.full((dd.shape[0], 3), np.nan)
    R = np.full((dd.shape[0], 3, 3), np.nan)
    for k in np.flatnonzero(ok) if on_failure == "nan" else [None]:
        rows = slice(None) if k is None else slice(k, k + 1)
        try:
            P[rows], R[rows], _ = as_built_platform(design, design.deviations, dd[rows])
        except KinematicsError:
            if on_failure == "raise":
                raise
            ok[k] = False
    pose = _pose(P, R, ok)
    return pose[0] if scalar else pose


def _pose(P: np.ndarray, R: np.ndarray, ok: np.ndarray) -> Pose:
    alpha, beta, gamma = angles_xyz(R)
    return Pose(P[:, 0], P[:, 1], P[:, 2], alpha, beta, gamma, mask=ok.copy())


def _stroke_ok(design: Design, d: np.ndarray, raise_first: bool, scalar: bool) -> np.ndarray:
    """Rows whose true displacements lie within the stroke (raise for the first other one)."""
    over = np.abs(d - design.deviations.zero) - design.stroke
    ok = over.max(axis=1) <= 0
    if raise_first and not ok.all():
        k = int(np.flatnonzero(~ok)[0])
        leg = int(np.argmax(over[k]))
        raise UnreachablePoseError(leg + 1, REASONS[STROKE], -float(over[k, leg]), None if scalar else k)
    return ok


# -- closed configurations ----------------------------------------------------------------------
def configuration(
    mechanism: Mechanism, d: np.ndarray, verify: bool = True, on_failure: str = "raise"
) -> np.ndarray:
    """Closed configuration q (nq,) or (N, nq) of the as-built model for readings d [m].

    ``verify`` is kept for the Robot's signature: Newton stops only once the closure holds to
    :data:`CLOSURE_FLOOR` (1e-12) or better, so every returned configuration is verified.

    Raises:
        UnreachablePoseError: A true displacement outside the stroke.
        KinematicsError: The closure did not converge (the residual and the input are attached).
    """
    del verify  # every configuration is closed to CLOSURE_FLOOR by construction
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan'; got {on_failure!r}")
    design = mechanism.design
    scalar = np.ndim(d) == 1
    dd = kinematics.check_actuators(design, d)
    pose = fk(design, dd, on_failure)
    ok = np.asarray(pose.mask, dtype=bool)
    d_true = dd - design.deviations.zero
    q = np.full((dd.shape[0], mechanism.model.nq), np.nan)
    rows = np.flatnonzero(ok)
    P = np.stack([pose.x, pose.y, pose.z], axis=-1)[rows]
    seeds = _seeds(mechanism, P, pose.rotation()[rows], d_true[rows])
    for k, seed in zip(rows, seeds, strict=True):
        try:
            q[k] = close(mechanism, seed)
        except KinematicsError as error:
            if on_failure == "raise":
                raise KinematicsError(
                    f"as-built configuration for readings d = {dd[k].tolist()} m: {error}",
                    residual=error.residual,
                    input=dd[k].copy(),
                ) from None
    if on_failure == "raise" and not np.all(np.isfinite(q)):
        k = int(np.flatnonzero(~np.all(np.isfinite(q), axis=1))[0])
        raise KinematicsError(f"no as-built configuration for readings d = {dd[k].tolist()} m", input=dd[k])
    return q[0] if scalar else q


def close(mechanism: Mechanism, q0: np.ndarray) -> np.ndarray:
    """Newton on the Pinocchio closure (log6 of both welds), actuators fixed, from q0 (nq,).

    The step solves Jc_p dq_p = r with Pinocchio's constraint Jacobian (LOCAL frame of each
    platform anchor), whose passive block is the derivative of the weld error up to the log6
    Jacobian, the identity at a closed configuration.

    Raises:
        KinematicsError: Not closed to :data:`CLOSURE_FLOOR` after :data:`ITERATIONS` steps.
    """
    passive = np.setdiff1d(np.arange(mechanism.model.nv), mechanism.actuated_v)
    q = np.array(q0, dtype=float)
    previous = np.inf
    for _ in range(ITERATIONS):
        r = closure_residual(mechanism, q)
        size = float(np.abs(r).max())
        if size < CLOSURE_TOLERANCE or (size < CLOSURE_FLOOR and size > 0.5 * previous):
            return q
        previous = size
        Jc = constraint_jacobian(mechanism, q)
        q[passive] += np.linalg.solve(Jc[:, passive], r)
    size = float(np.abs(closure_residual(mechanism, q)).max())
    if not size < CLOSURE_FLOOR:
        raise KinematicsError(f"the closure did not converge: residual {size:.3g}", residual=size, input=q0)
    return q


def states(
    mechanism: Mechanism, d: np.ndarray, d_dot: np.ndarray, d_ddot: np.ndarray | None = None
) -> tuple[np.ndarray, ...]:
    """(q, q_dot[, q_ddot]) of the as-built model for readings d and their rates, (3,) or (N, 3).

    The readings' rates are the true displacements' rates (the zero offset is constant).

    Raises:
        ValueError: Shapes that differ from d's, NaN or inf.
        SingularPoseError: Where the actuators do not fix the motion.
    """
    shape = np.shape(d)
    rates = [checked_rates("d_dot", d_dot, shape)]
    rates += [] if d_ddot is None else [checked_rates("d_ddot", d_ddot, shape)]
    q = np.atleast_2d(configuration(mechanism, d))
    v = np.array(
        [kinematics.velocity(mechanism, qk, vk) for qk, vk in zip(q, np.atleast_2d(rates[0]), strict=True)]
    )
    out = [q, v]
    if d_ddot is not None:
        a = np.atleast_2d(rates[1])
        out.append(np.array([kinematics.acceleration(mechanism, *x) for x in zip(q, v, a, strict=True)]))
    return tuple(x[0] for x in out) if len(shape) == 1 else tuple(out)


# -- inverse --------------------------------------------------------------------------------------
def ik(mechanism: Mechanism, on_unreachable: str = "raise", check_limits: bool = True, **coords: Any):
    """Readings d (..., 3) [m] that put the as-built platform at the independent coordinates.

    2R1T ``alpha=, beta=, z=`` fix the platform's tilt and height, Newton finds x, y, gamma and
    the displacements; 3T ``x=, y=, z=`` fix O', Newton finds the (small) platform rotation.

    Raises:
        UnreachablePoseError: A leg that cannot reach its rail (at the nominal seed), a true
            displacement outside the stroke or a U-joint beyond its limit (``check_limits``).
        KinematicsError: Newton did not close the pose.
    """
    shape, fixed, u0, nominal = _seeded(mechanism, coords)
    return _inverse(mechanism, fixed, u0, nominal, shape, on_unreachable, check_limits)


def tool_ik(mechanism: Mechanism, tip_z: Any, on_unreachable: str = "raise", **direction: Any):
    """Readings for a drill direction and a tool-tip height tip_z [m] on the as-built robot.

    2R1T ``alpha=, beta=`` (or ``axis=``): the platform tilt is the drill direction, so this is
    :func:`ik` at z = tip_z + drill_offset cos(alpha) cos(beta) (exact: the drill hangs from O'
    along the platform's -z). 3T ``x=, y=``: the tip, not O', is at (x, y, tip_z); the small
    as-built rotation moves the tip off O''s vertical, so Newton solves for it.
    """
    design = mechanism.design
    if design.mobility == "2R1T":
        alpha, beta, z = kinematics.tilted_tool_height(design, tip_z, direction)
        return ik(mechanism, on_unreachable=on_unreachable, alpha=alpha, beta=beta, z=z)
    if set(direction) != {"x", "y"}:
        raise ValueError(f"3T tool_ik takes x=, y=; got {sorted(direction)}")
    x, y, tip = np.broadcast_arrays(*(np.asarray(v, float) for v in (direction["x"], direction["y"], tip_z)))
    shape = x.shape
    T = np.stack([x.reshape(-1), y.reshape(-1), tip.reshape(-1)], axis=-1)
    if not np.all(np.isfinite(T)):
        raise ValueError("tool_ik coordinates must be finite")
    c = T + np.array([0.0, 0.0, design.drill_offset])
    nominal = kinematics.solve(design.nominal, check_limits=False, x=c[:, 0], y=c[:, 1], z=c[:, 2])
    fixed = {"tip": T}
    return _inverse(mechanism, fixed, np.zeros((T.shape[0], 3)), nominal, shape, on_unreachable, True)


def _platform(design: Design, fixed: dict[str, np.ndarray], u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Platform (P, R) from the fixed coordinates and the three unknown pose components u."""
    if "alpha" in fixed:  # 2R1T: u = (x, y, gamma)
        R = rotation_xyz(fixed["alpha"], fixed["beta"], u[:, 2])
        return np.stack([u[:, 0], u[:, 1], fixed["z"]], axis=-1), R
    R = rotation_xyz(u[:, 0], u[:, 1], u[:, 2])  # 3T: u = (alpha, beta, gamma)
    if "tip" in fixed:  # tip = P - drill_offset R e_z
        return fixed["tip"] + design.drill_offset * R[:, :, 2], R
    return np.stack([fixed["x"], fixed["y"], fixed["z"]], axis=-1), R


def solve(mechanism: Mechanism, check_limits: bool = True, **coords: Any) -> IKResult:
    """:func:`ik` of a batch (N,) of poses with the reason of every failure, as ``kinematics.solve``.

    ``d`` holds readings (NaN where the pose fails); a pose whose closure Newton does not close
    counts as out of reach (reason ``REACH``, leg -1).
    """
    _, fixed, u0, nominal = _seeded(mechanism, coords)
    d, good, reason, leg, margin, _ = _solve(mechanism, fixed, u0, nominal, check_limits)
    reason = np.where(good | (reason != 0), reason, REACH)  # not closed: no assembly
    return IKResult(d=d, reason=reason, leg=np.where(good, -1, leg), margin=margin)


def _seeded(mechanism: Mechanism, coords: dict[str, Any]):
    """The batch shape, the fixed pose coordinates, the nominal seed u0 and the nominal IK.

    The nominal closed form seeds Newton: 2R1T fixes (alpha, beta, z) and starts x, y, gamma at
    the nominal parasitic motion; 3T fixes (x, y, z) and starts the small rotation at 0.
    """
    design = mechanism.design
    arrays = np.broadcast_arrays(*kinematics.coordinate_arrays(design, coords))
    c = np.stack([a.reshape(-1) for a in arrays], axis=-1)
    nominal = kinematics.solve(
        design.nominal, check_limits=False, **dict(zip(design.coordinates, c.T, strict=True))
    )
    if design.mobility == "2R1T":
        pose = kinematics.full_pose(design.nominal, c)
        fixed = {"alpha": c[:, 0], "beta": c[:, 1], "z": c[:, 2]}
        u0 = np.stack([pose.x, pose.y, pose.gamma], axis=-1)
    else:
        fixed = {"x": c[:, 0], "y": c[:, 1], "z": c[:, 2]}
        u0 = np.zeros((c.shape[0], 3))
    return arrays[0].shape, fixed, u0, nominal


def _inverse(mechanism, fixed, u0, nominal, shape, on_unreachable: str, check_limits: bool):
    if on_unreachable not in ("raise", "nan"):
        raise ValueError(f"on_unreachable must be 'raise' or 'nan'; got {on_unreachable!r}")
    d, good, reason, leg, margin, res = _solve(mechanism, fixed, u0, nominal, check_limits)
    if on_unreachable == "nan":
        return d.reshape(*shape, 3), good.reshape(shape)
    bad = np.flatnonzero(~good)
    if bad.size:
        k = int(bad[0])
        index = None if shape == () else k
        if reason[k] != 0:
            raise UnreachablePoseError(
                int(leg[k]) + 1 if leg[k] >= 0 else None, REASONS[int(reason[k])], float(margin[k]), index
            )
        raise KinematicsError(
            f"as-built inverse kinematics did not close at index {k}: residual {res[k]:.3g} m",
            residual=float(res[k]),
        )
    return d.reshape(*shape, 3)


def _solve(mechanism, fixed, u0, nominal, check_limits: bool):
    """Newton on the closure from the nominal seed, then the limits: (d, good, reason, leg, margin, res)."""
    design = mechanism.design
    legs = AsBuiltLegs.of(design, design.deviations)
    reachable = nominal.reason != REACH
    x0 = np.concatenate([u0, np.nan_to_num(nominal.d)], axis=1)

    def residual(x: np.ndarray, rows: np.ndarray) -> np.ndarray:
        P, R = _platform(design, {k: v[rows] for k, v in fixed.items()}, x[:, :3])
        return closure_equations(legs, design.mobility, P, R, x[:, 3:])[0]

    x, res = _newton(residual, x0, reachable)
    closed = reachable & (res < 1e3 * TOLERANCE)
    d_true = x[:, 3:]
    reason = np.where(reachable, 0, REACH)
    leg = np.where(reachable, -1, nominal.leg)
    margin = np.where(reachable, np.nan, nominal.margin)
    if check_limits:
        reason, leg, margin = _limits(mechanism, d_true, x, fixed, closed, reason, leg, margin)
    good = closed & (reason == 0)
    d = np.where(good[:, None], d_true + legs.zero, np.nan)
    return d, good, reason, leg, margin, res


def _newton(residual: Callable, x0: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Batched Newton on six equations in six unknowns, central-difference Jacobian."""
    x = x0.copy()
    res = np.full(x.shape[0], np.inf)
    rows = np.flatnonzero(active)
    for _ in range(ITERATIONS):
        if rows.size == 0:
            break
        f = residual(x[rows], rows)
        res[rows] = np.abs(f).max(axis=1)
        rows = rows[res[rows] >= TOLERANCE]
        if rows.size == 0:
            break
        f = residual(x[rows], rows)
        J = np.empty((rows.size, 6, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = FD_STEP
            J[:, :, j] = (residual(x[rows] + e, rows) - residual(x[rows] - e, rows)) / (2 * FD_STEP)
        x[rows] -= np.linalg.solve(J, f[..., None])[..., 0]
    return x, res


def _limits(mechanism, d_true, x, fixed, closed, reason, leg, margin):
    """Stroke (on the true displacements) and U-joint limits (on the closed configuration)."""
    design = mechanism.design
    model = mechanism.model
    over = np.abs(d_true) - design.stroke
    stroke = closed & (reason == 0) & (over.max(axis=1) > 0)
    reason[stroke], leg[stroke] = STROKE, np.argmax(over[stroke], axis=1)
    margin[stroke] = -over[stroke].max(axis=1)
    rows = np.flatnonzero(closed & (reason == 0))
    P, R = _platform(design, {k: v[rows] for k, v in fixed.items()}, x[rows, :3])
    seeds = _seeds(mechanism, P, R, d_true[rows])
    for k, seed in zip(rows, seeds, strict=True):
        q = close(mechanism, seed)
        for li in range(3):
            idx = mechanism.leg_q[li, 1:]
            room = np.minimum(model.upperPositionLimit[idx] - q[idx], q[idx] - model.lowerPositionLimit[idx])
            if room.min() < 0:
                reason[k], leg[k], margin[k] = U_JOINT, li, float(room.min())
                break
    return reason, leg, margin


def _seeds(mechanism: Mechanism, P: np.ndarray, R: np.ndarray, d_true: np.ndarray) -> np.ndarray:
    """Nominal closed-form configurations (N, nq) at the as-built platform poses, for Newton.

    The nominal angles of the pose's independent coordinates, no limits checked, with the true
    displacements on the actuators: within the deviations of the as-built closure.

    Raises:
        KinematicsError: A pose whose nominal legs cannot reach their rails (no seed).
    """
    pose = _pose(P, R, np.ones(P.shape[0], dtype=bool))
    try:
        return kinematics.configuration_from_pose(mechanism, pose, d_true)
    except (UnreachablePoseError, ValueError) as error:
        raise KinematicsError(f"no seed for the as-built closure: {error}") from None
