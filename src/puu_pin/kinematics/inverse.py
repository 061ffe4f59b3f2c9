"""Closed-form inverse kinematics of the 3-PUU, with the parasitic motion of the 2R1T layout.

Pure numpy on design numbers; no Pinocchio here.

2R1T (each leg a P-R-S chain): the proximal revolute about t_i keeps platform joint a_i in the
plane of rail i, t_i . a_i = 0, which fixes gamma, x and y as functions of alpha and beta
(:mod:`puu_pin.kinematics.leg_planes`).

Each leg's length then fixes its slider: with g_i = R - u_i . a_i the horizontal gap from the
rail, d_i = a_iz - sqrt(L^2 - g_i^2), the root of the home assembly (platform above the slider).

3T: the platform does not rotate; a_i = p + r u_i and d_i = z - sqrt(L^2 - |horizontal gap|^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from puu_pin.design import Design
from puu_pin.exceptions import UnreachablePoseError
from puu_pin.kinematics import scalar
from puu_pin.kinematics.coordinates import coordinate_arrays, scalar_coordinates
from puu_pin.kinematics.leg_planes import constrained_rotation, parasitic_translation, third_row
from puu_pin.kinematics.legs import BRANCH, COS, OK, REACH, REASONS, SIN, STROKE, U_JOINT
from puu_pin.kinematics.nominal_only import require_nominal

CHUNK = 4096
"""Poses per block: the temporaries of a block stay in the L2 cache."""


@dataclass
class IKResult:
    """Actuator displacements of a batch of poses, with the reason of every failure.

    Attributes:
        d: (N, 3) actuator displacements [m]; NaN rows where the pose fails.
        reason: (N,) failure code (0 ok, see :data:`REASONS`), the first that applies.
        leg: (N,) 0-based leg of the failure (-1 when ok or not a leg's).
        margin: (N,) margin of that reason, negative [m for reach/stroke, rad for U-joints,
            cos(alpha) + cos(beta) for the branch]; NaN for reachable poses.
        joint_angles: (N, 3, 4) passive joint angles [rad] (proximal a, b, distal a, b) or None.
    """

    d: np.ndarray
    reason: np.ndarray
    leg: np.ndarray
    margin: np.ndarray
    joint_angles: np.ndarray | None = None

    @property
    def ok(self) -> np.ndarray:
        return self.reason == OK

    def raise_first(self, scalar: bool) -> None:
        """Raise :class:`UnreachablePoseError` for the first failing pose, if any."""
        bad = np.flatnonzero(self.reason != OK)
        if bad.size:
            k = int(bad[0])
            leg = int(self.leg[k])
            raise UnreachablePoseError(
                leg + 1 if leg >= 0 else None,
                REASONS[int(self.reason[k])],
                float(self.margin[k]),
                index=None if scalar else k,
            )


# ---------------------------------------------------------------------------------------------
# 2R1T
# ---------------------------------------------------------------------------------------------
def parasitic_motion(alpha, beta, r: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Parasitic x [m], y [m] and gamma [rad] of the 2R1T layout for given alpha, beta [rad]."""
    *_, num, den, _h, _cg, _sg, r11, r12, r22 = constrained_rotation(alpha, beta)
    return (*parasitic_translation(r, r11, r12, r22), np.arctan2(num, den))


def _rotation_entries(alpha, beta):
    """R entries on the 2R1T constraint and, per leg (3, N), p00 = u.(R u) and p20 = (R u)_z.

    Returns (branch, rot) with branch = cos(alpha) + cos(beta) (> 0 on the home branch) and
    ``rot`` = (r11, r12 (= R21), r22, r31, r32, r13, r23, r33, p00, p20).
    """
    ca, sa, cb, sb, _num, den, _h, cg, sg, r11, r12, r22 = constrained_rotation(alpha, beta)
    r31, r32 = third_row(ca, sa, cb, sb, cg, sg)
    p00 = COS**2 * r11 + (2 * COS * SIN) * r12 + SIN**2 * r22
    p20 = COS * r31 + SIN * r32
    return den, (r11, r12, r22, r31, r32, sb, -sa * cb, ca * cb, p00, p20)


def _platform_2r1t(r, alpha, beta, z):
    """Per leg (3, N): radial coordinate rho and height az of the joints, then branch and rot.

    ``branch`` and ``rot`` are those of :func:`_rotation_entries`.
    """
    den, rot = _rotation_entries(alpha, beta)
    r11, r12, r22, p00, p20 = rot[0], rot[1], rot[2], rot[8], rot[9]
    x, y = parasitic_translation(r, r11, r12, r22)
    rho = COS * x + SIN * y + r * p00
    az = z + r * p20
    return rho, az, den, rot


def _distal_entries(design: Design, rot, g, hv):
    """Entries m00, m10, m20, m21, m22 (each (3, N)) of the legs' M, multiplied by L.

    M = Rz(t2) Ry(t3) Rx(t4) = Ry(-(psi + t1)) P Ry(psi), with P = Rz(-phi_i) R Rz(phi_i) and
    psi = theta0 - pi/2: the passive angles proximal b (t2) and distal a, b (t3, t4). Kept
    multiplied by L (cos(psi + t1) L = hv, sin(psi + t1) L = -g) so that no division is needed.
    """
    L, theta0 = design.leg_length, design.theta0
    r11, r12, r22, r31, r32, r13, r23, r33, p00, p20 = rot
    c_psi, s_psi = math.sin(theta0), -math.cos(theta0)
    p02 = COS * r13 + SIN * r23
    p10 = (COS * SIN) * (r22 - r11) + (COS**2 - SIN**2) * r12  # = p01
    p12 = COS * r23 - SIN * r13
    p21 = COS * r32 - SIN * r31
    col0_x = c_psi * p00 - s_psi * p02
    col0_z = c_psi * p20 - s_psi * r33
    m22 = hv * (s_psi * p20 + c_psi * r33) - g * (s_psi * p00 + c_psi * p02)
    return (
        hv * col0_x + g * col0_z,
        L * (c_psi * p10 - s_psi * p12),
        hv * col0_z - g * col0_x,
        hv * p21 - g * p10,
        m22,
    )


def _passive_angles_2r1t(design: Design, alpha, beta, g, hv):
    """Passive joint angles (3, 4, N) of the 2R1T legs from the platform pose and leg geometry."""
    m00, m10, m20, m21, m22 = _distal_entries(design, _rotation_entries(alpha, beta)[1], g, hv)
    theta1 = np.arctan2(hv, g) - design.theta0
    theta2 = np.arctan2(m10, m00)
    theta3 = -np.arcsin(np.clip(m20 / design.leg_length, -1.0, 1.0))
    theta4 = np.arctan2(m21, m22)
    return np.stack([theta1, theta2, theta3, theta4], axis=1)


# ---------------------------------------------------------------------------------------------
# 3T
# ---------------------------------------------------------------------------------------------
def _platform_3t(r, x, y, z):
    """Radial and tangential coordinates of the 3T platform joints, shape (3, N)."""
    rho = COS * x + SIN * y + r
    tau = -SIN * x + COS * y
    az = np.broadcast_to(z, rho.shape)
    return rho, tau, az


def _passive_angles_3t(design: Design, g, tau, hv):
    L = design.leg_length
    theta1 = np.arctan2(-g, hv) - (design.theta0 - 0.5 * math.pi)
    theta2 = -np.arcsin(np.clip(tau / L, -1.0, 1.0))
    return np.stack([theta1, theta2, -theta2, -theta1], axis=1)


# ---------------------------------------------------------------------------------------------
# Shared solve
# ---------------------------------------------------------------------------------------------
def _as_flat(design: Design, coords: dict[str, object]) -> tuple[list[np.ndarray], tuple[int, ...]]:
    """The keyword coordinates checked (:func:`coordinate_arrays`), flattened, and their shape."""
    arrays = coordinate_arrays(design, coords)
    return [np.ascontiguousarray(a, dtype=float).ravel() for a in arrays], arrays[0].shape


def _leg_geometry(design: Design, c0, c1, c2):
    """Per leg (3, N): horizontal gap g, tangential offset tau (3T), squared gap, rise hv, d."""
    r, R, L = design.r, design.R, design.leg_length
    if design.mobility == "2R1T":
        rho, az, branch, rot = _platform_2r1t(r, c0, c1, c2)
        tau = None
        g = R - rho
        gap2 = g * g
    else:
        rho, tau, az = _platform_3t(r, c0, c1, c2)
        branch = rot = None
        g = R - rho
        gap2 = g * g + tau * tau
    with np.errstate(invalid="ignore"):
        hv = np.sqrt(L * L - gap2)
    return g, tau, gap2, hv, az - hv, branch, rot


def _within(cos_part, sin_part, limit: float):
    """|atan2(sin_part, cos_part)| <= limit, for limit in (0, pi), without inverse trigonometry.

    |theta| <= l  <=>  sin(l - |theta|) >= 0  <=>  sin(l) cos_part - cos(l) |sin_part| >= 0
    (both parts scaled by the same positive factor).
    """
    return math.sin(limit) * cos_part - math.cos(limit) * np.abs(sin_part) >= 0.0


def _u_joints_ok_2r1t(design: Design, rot, g, hv):
    """(3, N) True where all four passive angles of the leg are within their limits."""
    L, theta0 = design.leg_length, design.theta0
    m00, m10, m20, m21, m22 = _distal_entries(design, rot, g, hv)
    prox, dist = design.proximal_u_limit, design.distal_u_limit
    c0, s0 = math.cos(theta0), math.sin(theta0)
    ok = _within(g * c0 + hv * s0, hv * c0 - g * s0, prox)  # proximal a: leg angle - theta0
    ok &= _within(m00, m10, prox)  # proximal b
    ok &= np.abs(m20) <= L * math.sin(min(dist, 0.5 * math.pi))  # distal a
    ok &= _within(m22, m21, dist)  # distal b
    return ok


def _u_joints_ok_3t(design: Design, g, tau, hv):
    angles = _passive_angles_3t(design, g, tau, hv)
    limits = np.array([design.proximal_u_limit] * 2 + [design.distal_u_limit] * 2)[None, :, None]
    return np.all(np.abs(angles) <= limits, axis=1)


def _passive_angles(design: Design, c0, c1, g, tau, hv):
    if design.mobility == "2R1T":
        return _passive_angles_2r1t(design, c0, c1, g, hv)
    return _passive_angles_3t(design, g, tau, hv)


def _solve_block(design: Design, c0, c1, c2, check_limits: bool, with_angles: bool):
    L = design.leg_length
    n = c0.shape[0]
    g, tau, gap2, hv, d, branch, rot = _leg_geometry(design, c0, c1, c2)
    reason = np.zeros(n, dtype=np.int8)
    failed = ~(gap2 < L * L)  # catches NaN too
    if branch is not None:
        failed |= branch <= 0.0
    if check_limits:
        failed |= np.abs(d) > design.stroke
        with np.errstate(invalid="ignore"):
            u_ok = (
                _u_joints_ok_2r1t(design, rot, g, hv)
                if design.mobility == "2R1T"
                else _u_joints_ok_3t(design, g, tau, hv)
            )
        failed |= ~u_ok
    any_failed = failed.any(axis=0)
    leg = np.full(n, -1, dtype=np.int8)
    margin = np.full(n, np.nan)
    ang = None
    if with_angles:
        with np.errstate(invalid="ignore"):
            all_angles = _passive_angles(design, c0, c1, g, tau, hv)
        ang = np.transpose(all_angles, (2, 0, 1))
    if any_failed.any():
        idx = np.flatnonzero(any_failed)

        def angles_of(sel: np.ndarray) -> np.ndarray:
            """(3, 4, len(sel)) passive angles of the failing poses ``idx[sel]``."""
            if with_angles:
                return all_angles[:, :, idx[sel]]
            j = idx[sel]
            with np.errstate(invalid="ignore"):
                t = None if tau is None else tau[:, j]
                return _passive_angles(design, c0[j], c1[j], g[:, j], t, hv[:, j])

        _classify_failures(design, idx, branch, gap2, d, angles_of, check_limits, reason, leg, margin)
    out = d.T.copy()
    out[any_failed] = np.nan
    return out, reason, leg, margin, ang


def _classify_failures(design, idx, branch, gap2, d, angles_of, check_limits, reason, leg, margin):
    """Fill reason, leg and margin of the failing poses idx, in the order branch, reach, stroke, U.

    ``angles_of(sel)`` gives the passive angles of the poses ``idx[sel]``: asked only for those
    that fail no earlier check (they are the U-joint's; most failures of a wide grid are reach).
    """
    pending = np.ones(idx.size, dtype=bool)
    if branch is not None:
        bad = branch[idx] <= 0.0
        reason[idx[bad]] = BRANCH
        margin[idx[bad]] = branch[idx[bad]]
        pending &= ~bad
    checks = [(REACH, np.arange(idx.size), lambda sel: design.leg_length - np.sqrt(gap2[:, idx[sel]]))]
    if check_limits:
        limits = np.array([design.proximal_u_limit] * 2 + [design.distal_u_limit] * 2)[None, :, None]
        checks.append((STROKE, None, lambda sel: design.stroke - np.abs(d[:, idx[sel]])))
        checks.append((U_JOINT, None, lambda sel: np.min(limits - np.abs(angles_of(sel)), axis=1)))
    for code, sel, margins_of in checks:
        sel = np.flatnonzero(pending) if sel is None else sel
        if sel.size == 0:
            continue  # nothing left to classify (and no fallback below: none pending)
        margins = margins_of(sel)
        margins = np.where(np.isnan(margins), -np.inf, margins)
        worst_leg = np.argmin(margins, axis=0)
        worst = margins[worst_leg, np.arange(sel.size)]
        hit = pending[sel] & ((worst <= 0.0) if code == REACH else (worst < 0.0))
        reason[idx[sel[hit]]] = code
        leg[idx[sel[hit]]] = worst_leg[hit]
        margin[idx[sel[hit]]] = worst[hit]
        pending[sel[hit]] = False
    if check_limits and pending.any():
        # Failed, yet no margin is negative: the trig-free U-joint test (|m20| <= L sin(limit),
        # the cross at 90 deg) failed by one rounding where the clipped angle gives a margin of 0.
        # Still a U-joint failure (d is NaN), with the margin 0 the angles give. ``sel`` is the
        # U-joint check's (every pose still pending was in it).
        rest = pending[sel]
        reason[idx[sel[rest]]] = U_JOINT
        leg[idx[sel[rest]]] = worst_leg[rest]
        margin[idx[sel[rest]]] = np.minimum(worst[rest], 0.0)


def solve(design: Design, check_limits: bool = True, with_angles: bool = False, **coords) -> IKResult:
    """Solve the IK of a batch of poses given by the independent coordinates.

    Args:
        design: The design.
        check_limits: Check the stroke and the U-joint limits (reach is always checked).
        with_angles: Also return the passive joint angles.
        **coords: ``alpha, beta, z`` (2R1T) or ``x, y, z`` (3T), broadcastable arrays (SI).

    Returns:
        An :class:`IKResult` over the flattened broadcast shape.

    Raises:
        ValueError: Unknown or missing coordinates, NaN or infinite values.
        AsBuiltUnsupportedError: A design with deviations (use its kinematic model's ``solve``).
    """
    require_nominal(design, "solve", "solve")
    (c0, c1, c2), _shape = _as_flat(design, coords)
    return _solve_flat(design, c0, c1, c2, check_limits, with_angles)


def _solve_flat(design: Design, c0, c1, c2, check_limits: bool, with_angles: bool) -> IKResult:
    """The compiled mask and displacements, with the failures classified by the numpy route.

    ``c0, c1, c2`` are flat contiguous float arrays. With ``with_angles`` the numpy route
    (:func:`solve_flat_reference`) does it all.
    """
    if with_angles:
        return solve_flat_reference(design, c0, c1, c2, check_limits, True)
    # lazy: numba (about 0.3 s to import) stays out of ``import puu_pin``
    from puu_pin.kinematics import compiled_inverse

    n = c0.size
    d, ok = compiled_inverse.solve_mask(design, c0, c1, c2, check_limits)
    reason = np.zeros(n, dtype=np.int8)
    leg = np.full(n, -1, dtype=np.int8)
    margin = np.full(n, np.nan)
    bad = np.flatnonzero(~ok)
    if bad.size:
        # Reasons, legs and margins are only needed where a pose fails: the reference there.
        sub = solve_flat_reference(design, c0[bad], c1[bad], c2[bad], check_limits, False)
        d[bad], reason[bad], leg[bad], margin[bad] = sub.d, sub.reason, sub.leg, sub.margin
    return IKResult(d=d, reason=reason, leg=leg, margin=margin)


def solve_flat_reference(design: Design, c0, c1, c2, check_limits: bool, with_angles: bool) -> IKResult:
    """The numpy route of :func:`solve` on flat float arrays: the reference of the compiled one."""
    n = c0.size
    d = np.empty((n, 3))
    reason = np.empty(n, dtype=np.int8)
    leg = np.empty(n, dtype=np.int8)
    margin = np.empty(n)
    angles = np.empty((n, 3, 4)) if with_angles else None
    for start in range(0, n, CHUNK):
        sl = slice(start, min(start + CHUNK, n))
        out = _solve_block(design, c0[sl], c1[sl], c2[sl], check_limits, with_angles)
        d[sl], reason[sl], leg[sl], margin[sl] = out[:4]
        if with_angles:
            angles[sl] = out[4]
    return IKResult(d=d, reason=reason, leg=leg, margin=margin, joint_angles=angles)


def ik(design: Design, on_unreachable: str = "raise", check_limits: bool = True, **coords):
    """Actuator displacements d (..., 3) [m] for independent coordinates given as keywords.

    Args:
        design: The design.
        on_unreachable: ``"raise"`` (default) raises :class:`UnreachablePoseError` naming the leg,
            the reason and the margin of the first failing pose; ``"nan"`` returns
            ``(d, mask)`` with NaN rows where ``mask`` is False.
        check_limits: Check stroke and U-joint limits (reach is always checked).
        **coords: ``alpha=, beta=, z=`` (2R1T) or ``x=, y=, z=`` (3T), broadcastable.

    Raises:
        ValueError: For an unknown ``on_unreachable``, bad coordinates, or NaN/inf input.
        UnreachablePoseError: In ``"raise"`` mode, for the first unreachable pose.
        AsBuiltUnsupportedError: A design with deviations (use its kinematic model's ``ik``).
    """
    require_nominal(design, "ik", "ik")
    if on_unreachable not in ("raise", "nan"):
        raise ValueError(f"on_unreachable must be 'raise' or 'nan'; got {on_unreachable!r}")
    single = scalar_coordinates(design, coords)
    if single is not None:
        d, code, leg, margin = scalar.ik(design, *single, check_limits=check_limits)
        if on_unreachable == "nan":
            return (np.full(3, np.nan), np.False_) if d is None else (np.array(d), np.True_)
        if d is None:
            raise UnreachablePoseError(leg + 1 if leg >= 0 else None, REASONS[code], margin)
        return np.array(d)
    (c0, c1, c2), shape = _as_flat(design, coords)
    result = _solve_flat(design, c0, c1, c2, check_limits, False)
    d = result.d.reshape(*shape, 3)
    if on_unreachable == "raise":
        result.raise_first(scalar=(shape == ()))
        return d
    return d, result.ok.reshape(shape)
