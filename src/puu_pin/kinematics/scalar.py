"""Single-pose fast paths in plain Python floats: IK, its Jacobian, FK and passive angles.

numpy costs about a microsecond a call, which dominates one pose; these functions do the same
mathematics with ``math`` and are tested against the batch paths of
:mod:`puu_pin.kinematics.inverse`, :mod:`puu_pin.kinematics.jacobians` and
:mod:`puu_pin.kinematics.forward`. The Jacobian here is an independent derivation: it
differentiates the closed-form parasitic motion instead of solving the differentiated
leg-plane constraints.

The functions of the 2R1T layout take the trigonometry they call (``trig``, default ``math``).
:func:`solve_pose` gives them :data:`KERNEL_TRIG`, the C library's ``hypot`` where Python's
``math.hypot`` is its own (the two differ in the last bit for about one pose in a thousand):
with it :func:`solve_pose` is the compiled one-pose kernel
(:mod:`puu_pin.kinematics.compiled_scalar`) in Python floats, its bits (tested), and a process
whose numba cache lacks that kernel answers its first one-pose calls with it instead of
compiling the kernel (:func:`puu_pin.kinematics.forward.compiled_pose`).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from puu_pin.design import Design
from puu_pin.kinematics.cramer import solve3
from puu_pin.kinematics.leg_planes import constrained_rotation, parasitic_translation, third_row
from puu_pin.kinematics.legs import BRANCH, LEG_DIRECTIONS, OK, REACH, STROKE, U_JOINT


def _c_hypot(x: float, y: float) -> float:
    """The C library's hypot (numpy's, and the one numba's ``math.hypot`` calls)."""
    return float(np.hypot(x, y))


KERNEL_TRIG = SimpleNamespace(cos=math.cos, sin=math.sin, hypot=_c_hypot)
"""``math``'s cos and sin (the C library's) and the C library's hypot: what the compiled kernels
call, for the functions here that take ``trig``."""


def parasitic(alpha: float, beta: float, r: float, trig=math) -> tuple[float, float, float]:
    """Parasitic x [m], y [m], gamma [rad] of the 2R1T layout."""
    *_, num, den, _h, _cg, _sg, r11, r12, r22 = constrained_rotation(alpha, beta, trig)
    return (*parasitic_translation(r, r11, r12, r22), math.atan2(num, den))


def legs_2r1t(design: Design, alpha: float, beta: float, z: float, jacobian: bool = False, trig=math):
    """Per leg (rho, az, g, hv, d) and optionally the 3 x 3 Jacobian dd/d(alpha, beta, z)."""
    r, R, L = design.r, design.R, design.leg_length
    ca, sa, cb, sb, num, den, h, cg, sg, r11, r12, r22 = constrained_rotation(alpha, beta, trig)
    if den <= 0.0:
        return None, BRANCH, -1, den
    r31, r32 = third_row(ca, sa, cb, sb, cg, sg)
    x, y = parasitic_translation(r, r11, r12, r22)
    out = []
    for c, s in LEG_DIRECTIONS:
        wx, wy, wz = r11 * c + r12 * s, r12 * c + r22 * s, r31 * c + r32 * s
        rho = c * x + s * y + r * (c * wx + s * wy)
        az = z + r * wz
        g = R - rho
        rise2 = L * L - g * g
        if not rise2 > 0.0:
            return None, REACH, len(out), L - abs(g)
        hv = math.sqrt(rise2)
        out.append((rho, az, g, hv, az - hv, wx, wy, wz))
    if not jacobian:
        return out, OK, -1, 0.0
    h2 = h * h
    g_a = (den * (-ca * sb) - num * (-sa)) / h2
    g_b = (den * (-sa * cb) - num * (-sb)) / h2
    r11_a, r11_b = -cb * sg * g_a, -sb * cg - cb * sg * g_b
    r22_a = -sa * cg - ca * sg * g_a - ca * sb * sg - sa * sb * cg * g_a
    r22_b = -ca * sg * g_b - sa * cb * sg - sa * sb * cg * g_b
    r12_a, r12_b = -cb * cg * g_a, sb * sg - cb * cg * g_b
    vx = (0.5 * r * (r11_a - r22_a), 0.5 * r * (r11_b - r22_b))
    vy = (-r * r12_a, -r * r12_b)
    c3 = (sb, -sa * cb, ca * cb)
    omegas = (
        (1.0 + g_a * c3[0], g_a * c3[1], g_a * c3[2]),
        (g_b * c3[0], ca + g_b * c3[1], sa + g_b * c3[2]),
    )
    rows = []
    for (c, s), (_rho, _az, g, hv, _d, wx, wy, wz) in zip(LEG_DIRECTIONS, out, strict=True):
        qx, qy, qz = r * wx, r * wy, r * wz
        row = []
        for j in range(2):
            ox, oy, oz = omegas[j]
            dax = vx[j] + oy * qz - oz * qy
            day = vy[j] + oz * qx - ox * qz
            daz = ox * qy - oy * qx
            row.append(daz - g * (c * dax + s * day) / hv)
        row.append(1.0)
        rows.append(row)
    return out, OK, -1, rows


def legs_3t(design: Design, x: float, y: float, z: float, jacobian: bool = False):
    """Per leg (rho, tau, g, hv, d) and optionally the Jacobian dd/d(x, y, z)."""
    r, R, L = design.r, design.R, design.leg_length
    out = []
    for c, s in LEG_DIRECTIONS:
        rho = c * x + s * y + r
        tau = -s * x + c * y
        g = R - rho
        rise2 = L * L - g * g - tau * tau
        if not rise2 > 0.0:
            return None, REACH, len(out), L - math.hypot(g, tau)
        hv = math.sqrt(rise2)
        out.append((rho, tau, g, hv, z - hv))
    if not jacobian:
        return out, OK, -1, 0.0
    rows = [
        [-(g * c + tau * s) / hv, -(g * s - tau * c) / hv, 1.0]
        for (c, s), (_rho, tau, g, hv, _d) in zip(LEG_DIRECTIONS, out, strict=True)
    ]
    return out, OK, -1, rows


def solve_legs(design: Design, c0: float, c1: float, c2: float, jacobian: bool, trig=math):
    """:func:`legs_2r1t` or :func:`legs_3t`, by the design's mobility."""
    if design.mobility == "2R1T":
        return legs_2r1t(design, c0, c1, c2, jacobian, trig)
    return legs_3t(design, c0, c1, c2, jacobian)


def passive_angles(
    design: Design, c0: float, c1: float, legs, trig=math
) -> list[tuple[float, float, float, float]]:
    """Passive joint angles (proximal a, b, distal a, b) [rad] of each leg at a solved pose."""
    L, theta0 = design.leg_length, design.theta0
    if design.mobility == "3T":
        out = []
        for _rho, tau, g, hv, _d in legs:
            t1 = math.atan2(hv, g) - theta0
            t2 = -math.asin(max(-1.0, min(1.0, tau / L)))
            out.append((t1, t2, -t2, -t1))
        return out
    ca, sa, cb, sb, _num, _den, _h, cg, sg, r11, r12, r22 = constrained_rotation(c0, c1, trig)
    r31, r32 = third_row(ca, sa, cb, sb, cg, sg)
    r13, r23, r33 = sb, -sa * cb, ca * cb
    c_psi, s_psi = math.sin(theta0), -math.cos(theta0)
    out = []
    for (c, s), (_rho, _az, g, hv, _d, *_w) in zip(LEG_DIRECTIONS, legs, strict=True):
        p00 = c * c * r11 + 2 * c * s * r12 + s * s * r22
        p10 = c * s * (r22 - r11) + (c * c - s * s) * r12
        p20 = c * r31 + s * r32
        p21 = c * r32 - s * r31
        p02 = c * r13 + s * r23
        p12 = c * r23 - s * r13
        c1, s1 = hv / L, -g / L
        col0_x = c_psi * p00 - s_psi * p02
        col0_z = c_psi * p20 - s_psi * r33
        m00 = c1 * col0_x - s1 * col0_z
        m10 = c_psi * p10 - s_psi * p12
        m20 = s1 * col0_x + c1 * col0_z
        m21 = s1 * p10 + c1 * p21
        m22 = s1 * (s_psi * p00 + c_psi * p02) + c1 * (s_psi * p20 + c_psi * r33)
        out.append(
            (
                math.atan2(hv, g) - theta0,
                math.atan2(m10, m00),
                -math.asin(max(-1.0, min(1.0, m20))),
                math.atan2(m21, m22),
            )
        )
    return out


def check(design: Design, c0: float, c1: float, legs, check_limits: bool, trig=math):
    """(code, leg, margin, angles) of a solved pose against stroke and U-joint limits."""
    angles = passive_angles(design, c0, c1, legs, trig)
    if not check_limits:
        return OK, -1, math.nan, angles
    stroke = design.stroke
    worst = min(range(3), key=lambda i: stroke - abs(legs[i][4]))
    if stroke - abs(legs[worst][4]) < 0.0:
        return STROKE, worst, stroke - abs(legs[worst][4]), angles
    limits = (design.proximal_u_limit,) * 2 + (design.distal_u_limit,) * 2
    slack = [min(lim - abs(a) for lim, a in zip(limits, leg_angles, strict=True)) for leg_angles in angles]
    worst = min(range(3), key=slack.__getitem__)
    if slack[worst] < 0.0:
        return U_JOINT, worst, slack[worst], angles
    return OK, -1, math.nan, angles


def ik(design: Design, c0: float, c1: float, c2: float, check_limits: bool = True):
    """(d, code, leg, margin) for one pose; d is None when the pose fails."""
    legs, code, leg, margin = solve_legs(design, c0, c1, c2, False)
    if code != OK:
        return None, code, leg, margin
    code, leg, margin, _angles = check(design, c0, c1, legs, check_limits)
    if code != OK:
        return None, code, leg, margin
    return [leg_data[4] for leg_data in legs], OK, -1, math.nan


def fk(design: Design, d, seed, tolerance: float, iterations: int, angle_step: float, trig=math):
    """Newton from ``seed`` for one pose: (coords, residual, legs); residual inf on failure.

    ``legs`` is the per-leg data at the returned coordinates (None on failure).
    """
    c0, c1, c2 = seed
    cap = angle_step if design.mobility == "2R1T" else math.inf
    for _ in range(iterations):
        legs, code, _leg, rows = solve_legs(design, c0, c1, c2, True, trig)
        if code != OK:
            return (c0, c1, c2), math.inf, None
        f = [legs[i][4] - d[i] for i in range(3)]
        err = max(abs(f[0]), abs(f[1]), abs(f[2]))
        if err < tolerance:
            return (c0, c1, c2), err, legs
        s0, s1, s2 = solve3(rows, f)
        scale = max(1.0, abs(s0) / cap, abs(s1) / cap)
        c0, c1, c2 = c0 - s0 / scale, c1 - s1 / scale, c2 - s2 / scale
    legs, code, _leg, _ = solve_legs(design, c0, c1, c2, False, trig)
    if code != OK:
        return (c0, c1, c2), math.inf, None
    return (c0, c1, c2), max(abs(legs[i][4] - d[i]) for i in range(3)), legs


SOLVED, FALLBACK, UNDECIDED = 0, 1, 2
"""Status of :func:`solve_pose` and of the compiled kernel it copies (which never says UNDECIDED):
done, the Python route of :func:`puu_pin.kinematics.forward.fk` must decide, or only the kernel's
arithmetic can (Python raised where IEEE arithmetic goes on)."""


def solve_pose(
    design: Design,
    p: np.ndarray,
    d: np.ndarray,
    leg_q: np.ndarray,
    pose: np.ndarray,
    q: np.ndarray,
    tol: float,
    iterations: int,
    angle_step: float,
) -> int:
    """:func:`puu_pin.kinematics.compiled_scalar.solve_pose` in Python floats: the same bits, no compiling.

    The same arguments as the kernel, the design first (its numbers are the kernel's ``p``; ``p``
    gives the seed's home and J_home^-1). Each expression is the kernel's, in its order, with the
    C library's functions (:data:`KERNEL_TRIG`); tested against the kernel on thousands of poses
    of both layouts. Where a Python float raises instead of giving an inf or a NaN (a division by
    zero, the cosine of an infinite angle: degenerate Newton steps) it returns UNDECIDED and the
    caller asks the kernel.

    Returns:
        SOLVED (pose (6,) and, when q has entries, q at ``leg_q`` filled as the kernel fills them),
        FALLBACK where the kernel returns its FALLBACK, or UNDECIDED.
    """
    stroke = design.stroke
    dl = [float(v) for v in d]
    for v in dl:
        if not (math.isfinite(v) and abs(v) - stroke <= 0.0):
            return FALLBACK
    if iterations < 1:
        return FALLBACK
    p = p.tolist()
    try:
        # the kernel's seed: home + J_home^-1 d summed in a fixed order, angle steps capped
        s0 = p[11] * dl[0] + p[12] * dl[1] + p[13] * dl[2]
        s1 = p[14] * dl[0] + p[15] * dl[1] + p[16] * dl[2]
        s2 = p[17] * dl[0] + p[18] * dl[1] + p[19] * dl[2]
        two_r = design.mobility == "2R1T"
        cap = angle_step if two_r else math.inf
        scale = max(1.0, abs(s0) / cap, abs(s1) / cap)
        seed = (p[8] + s0 / scale, p[9] + s1 / scale, p[10] + s2 / scale)
        # fk's last evaluation is the kernel's last one: `iterations` evaluations either way
        (c0, c1, c2), residual, legs = fk(design, dl, seed, tol, iterations - 1, angle_step, KERNEL_TRIG)
        if not residual < tol:
            return FALLBACK
        code, _leg, _margin, angles = check(design, c0, c1, legs, True, KERNEL_TRIG)
        if code != OK:
            return FALLBACK
        if two_r:
            x, y, gamma = parasitic(c0, c1, design.r, KERNEL_TRIG)
            pose[0], pose[1], pose[2], pose[3], pose[4], pose[5] = x, y, c2, c0, c1, gamma
        else:
            pose[0], pose[1], pose[2], pose[3], pose[4], pose[5] = c0, c1, c2, 0.0, 0.0, 0.0
    except (ZeroDivisionError, ValueError, OverflowError):
        return UNDECIDED
    if q.shape[0]:
        for i, columns in enumerate(leg_q.tolist()):
            q[columns[0]] = dl[i]
            for k in range(4):
                q[columns[k + 1]] = angles[i][k]
    return SOLVED
