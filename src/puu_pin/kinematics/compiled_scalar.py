"""Compiled one-pose FK: the scalar Newton, the limit checks and the closed q in one numba call.

:mod:`puu_pin.kinematics.scalar` does one pose in Python floats (12-15 us a Newton iteration);
this is the same mathematics, expression for expression (``math`` functions, no fast-math), in
one compiled call of about a microsecond. It handles only the common case, a pose that converges
from the linear guess and passes every limit: any other outcome (a non-finite input, a leg that
cannot reach, a limit, no convergence) returns a status and the caller takes the Python route,
which gives the same typed errors as before. So the compiled path never decides a failure.

The seed (home + J_home^-1 d) is summed here in a fixed order, where numpy's matrix product may
fuse or reorder it: the seeds can differ in the last bit, and the converged coordinates by about
1e-17 (the tests compare both routes to 1e-15).

Its status (OK: done, FALLBACK: take the Python route) is :mod:`puu_pin.kinematics.scalar`'s,
whose :func:`~puu_pin.kinematics.scalar.solve_pose` is this kernel in Python floats, the same
bits: :func:`puu_pin.kinematics.forward.compiled_pose` calls that one while numba's disk cache
lacks this kernel (:func:`in_disk_cache`), so that a process making a few one-pose calls does
not compile it (about 2 s of CPU).

numba is imported here only; see :mod:`puu_pin.kinematics.compiled_inverse` for the cache.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from puu_pin.design import Design
from puu_pin.kinematics.legs import LEG_COS, LEG_SIN
from puu_pin.kinematics.scalar import FALLBACK
from puu_pin.kinematics.scalar import SOLVED as OK

C0, C1, C2 = LEG_COS
S0, S1, S2 = LEG_SIN


def fk_parameters(design: Design, home_inverse: np.ndarray) -> np.ndarray:
    """The numbers :func:`solve_pose` reads, one float array, cached on the design.

    Layout: r, R, L, stroke, proximal and distal U-joint limits, theta0, 2R1T (1) or 3T (0),
    the home coordinates (3), J_home^-1 (9, row-major). The Newton's tolerance, iteration count
    and angle step are arguments of :func:`solve_pose`, read from their module at each call.
    """
    cached = design.__dict__.get("_compiled_fk_parameters")
    if cached is not None:
        return cached
    two_r = design.mobility == "2R1T"
    p = np.array(
        [
            design.r,
            design.R,
            design.leg_length,
            design.stroke,
            design.proximal_u_limit,
            design.distal_u_limit,
            design.theta0,
            1.0 if two_r else 0.0,
            0.0,
            0.0,
            design.home_height,
            *np.asarray(home_inverse, dtype=float).ravel(),
        ]
    )
    object.__setattr__(design, "_compiled_fk_parameters", p)  # a cache, not a field: eq/hash unchanged
    return p


@njit(cache=True, error_model="numpy", inline="always")
def _leg_2r1t(r, R, L, c, s, x, y, z, r11, r12, r22, r31, r32):
    """scalar.legs_2r1t for one leg: (rise2, g, hv, d, wx, wy, wz); hv and d NaN where it misses."""
    wx, wy, wz = r11 * c + r12 * s, r12 * c + r22 * s, r31 * c + r32 * s
    rho = c * x + s * y + r * (c * wx + s * wy)
    az = z + r * wz
    g = R - rho
    rise2 = L * L - g * g
    hv = math.sqrt(rise2) if rise2 > 0.0 else math.nan
    return rise2, g, hv, az - hv, wx, wy, wz


@njit(cache=True, error_model="numpy", inline="always")
def _row_2r1t(r, c, s, g, hv, wx, wy, wz, vx0, vx1, vy0, vy1, o0, o1):
    """One row of scalar.legs_2r1t's Jacobian dd/d(alpha, beta, z)."""
    qx, qy, qz = r * wx, r * wy, r * wz
    dax = vx0 + o0[1] * qz - o0[2] * qy
    day = vy0 + o0[2] * qx - o0[0] * qz
    daz = o0[0] * qy - o0[1] * qx
    j0 = daz - g * (c * dax + s * day) / hv
    dax = vx1 + o1[1] * qz - o1[2] * qy
    day = vy1 + o1[2] * qx - o1[0] * qz
    daz = o1[0] * qy - o1[1] * qx
    j1 = daz - g * (c * dax + s * day) / hv
    return j0, j1


@njit(cache=True, error_model="numpy")
def legs(p, c0, c1, c2, jac, legs_out):
    """scalar.solve_legs: fill legs_out (3, 8) = (g, hv, d, wx, wy, wz, tau, _) and jac (3, 3).

    Returns False where a leg cannot reach its rail or the pose is off the home branch.
    """
    r, R, L = p[0], p[1], p[2]
    if p[7] == 0.0:  # 3T
        for i, (c, s) in enumerate(((C0, S0), (C1, S1), (C2, S2))):
            rho = c * c0 + s * c1 + r
            tau = -s * c0 + c * c1
            g = R - rho
            rise2 = L * L - g * g - tau * tau
            if not rise2 > 0.0:
                return False
            hv = math.sqrt(rise2)
            legs_out[i, 0], legs_out[i, 1], legs_out[i, 2], legs_out[i, 6] = g, hv, c2 - hv, tau
            jac[i, 0], jac[i, 1], jac[i, 2] = -(g * c + tau * s) / hv, -(g * s - tau * c) / hv, 1.0
        return True
    ca, sa, cb, sb = math.cos(c0), math.sin(c0), math.cos(c1), math.sin(c1)
    num, den = -sa * sb, ca + cb
    h = math.hypot(num, den)
    sg, cg = num / h, den / h
    r11, r12, r22 = cb * cg, -cb * sg, ca * cg + num * sg
    if den <= 0.0:
        return False
    r31, r32 = sa * sg - ca * sb * cg, sa * cg + ca * sb * sg
    x, y = 0.5 * r * (r11 - r22), -r * r12
    for i, (c, s) in enumerate(((C0, S0), (C1, S1), (C2, S2))):
        rise2, g, hv, d, wx, wy, wz = _leg_2r1t(r, R, L, c, s, x, y, c2, r11, r12, r22, r31, r32)
        if not rise2 > 0.0:
            return False
        legs_out[i, 0], legs_out[i, 1], legs_out[i, 2] = g, hv, d
        legs_out[i, 3], legs_out[i, 4], legs_out[i, 5] = wx, wy, wz
    h2 = h * h
    g_a = (den * (-ca * sb) - num * (-sa)) / h2
    g_b = (den * (-sa * cb) - num * (-sb)) / h2
    r11_a, r11_b = -cb * sg * g_a, -sb * cg - cb * sg * g_b
    r22_a = -sa * cg - ca * sg * g_a - ca * sb * sg - sa * sb * cg * g_a
    r22_b = -ca * sg * g_b - sa * cb * sg - sa * sb * cg * g_b
    r12_a, r12_b = -cb * cg * g_a, sb * sg - cb * cg * g_b
    vx0, vx1 = 0.5 * r * (r11_a - r22_a), 0.5 * r * (r11_b - r22_b)
    vy0, vy1 = -r * r12_a, -r * r12_b
    c3 = (sb, -sa * cb, ca * cb)
    o0 = (1.0 + g_a * c3[0], g_a * c3[1], g_a * c3[2])
    o1 = (g_b * c3[0], ca + g_b * c3[1], sa + g_b * c3[2])
    for i, (c, s) in enumerate(((C0, S0), (C1, S1), (C2, S2))):
        g, hv, wx, wy, wz = legs_out[i, 0], legs_out[i, 1], legs_out[i, 3], legs_out[i, 4], legs_out[i, 5]
        jac[i, 0], jac[i, 1] = _row_2r1t(r, c, s, g, hv, wx, wy, wz, vx0, vx1, vy0, vy1, o0, o1)
        jac[i, 2] = 1.0
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _solve3(J, f0, f1, f2):
    """cramer.solve3 on a (3, 3) array."""
    a, b, c = J[0, 0], J[0, 1], J[0, 2]
    d, e, g = J[1, 0], J[1, 1], J[1, 2]
    h, i, k = J[2, 0], J[2, 1], J[2, 2]
    co0, co1, co2 = e * k - g * i, g * h - d * k, d * i - e * h
    det = a * co0 + b * co1 + c * co2
    x0 = (f0 * co0 + b * (g * f2 - f1 * k) + c * (f1 * i - e * f2)) / det
    x1 = (a * (f1 * k - g * f2) + f0 * co1 + c * (d * f2 - f1 * h)) / det
    x2 = (a * (e * f2 - f1 * i) + b * (f1 * h - d * f2) + f0 * co2) / det
    return x0, x1, x2


@njit(cache=True, error_model="numpy")
def passive_angles(p, c0, c1, legs_out, angles):
    """scalar.passive_angles: fill angles (3, 4) (proximal a, b, distal a, b) [rad]."""
    L, theta0 = p[2], p[6]
    if p[7] == 0.0:
        for i in range(3):
            g, hv, tau = legs_out[i, 0], legs_out[i, 1], legs_out[i, 6]
            t1 = math.atan2(hv, g) - theta0
            t2 = -math.asin(max(-1.0, min(1.0, tau / L)))
            angles[i, 0], angles[i, 1], angles[i, 2], angles[i, 3] = t1, t2, -t2, -t1
        return
    ca, sa, cb, sb = math.cos(c0), math.sin(c0), math.cos(c1), math.sin(c1)
    num, den = -sa * sb, ca + cb
    h = math.hypot(num, den)
    sg, cg = num / h, den / h
    r11, r12, r22 = cb * cg, -cb * sg, ca * cg + num * sg
    r31, r32 = sa * sg - ca * sb * cg, sa * cg + ca * sb * sg
    r13, r23, r33 = sb, -sa * cb, ca * cb
    c_psi, s_psi = math.sin(theta0), -math.cos(theta0)
    for i, (c, s) in enumerate(((C0, S0), (C1, S1), (C2, S2))):
        g, hv = legs_out[i, 0], legs_out[i, 1]
        p00 = c * c * r11 + 2 * c * s * r12 + s * s * r22
        p10 = c * s * (r22 - r11) + (c * c - s * s) * r12
        p20 = c * r31 + s * r32
        p21 = c * r32 - s * r31
        p02 = c * r13 + s * r23
        p12 = c * r23 - s * r13
        k1, s1 = hv / L, -g / L
        col0_x = c_psi * p00 - s_psi * p02
        col0_z = c_psi * p20 - s_psi * r33
        m00 = k1 * col0_x - s1 * col0_z
        m10 = c_psi * p10 - s_psi * p12
        m20 = s1 * col0_x + k1 * col0_z
        m21 = s1 * p10 + k1 * p21
        m22 = s1 * (s_psi * p00 + c_psi * p02) + k1 * (s_psi * p20 + c_psi * r33)
        angles[i, 0] = math.atan2(hv, g) - theta0
        angles[i, 1] = math.atan2(m10, m00)
        angles[i, 2] = -math.asin(max(-1.0, min(1.0, m20)))
        angles[i, 3] = math.atan2(m21, m22)


@njit(cache=True, error_model="numpy")
def solve_pose(p, d, leg_q, pose, q, tol, iterations, angle_step):
    """One pose from actuator displacements d (3,) [m], checked against every limit.

    The Newton stops below ``tol`` [m] within ``iterations``, angle steps capped at
    ``angle_step`` [rad] (2R1T).

    Fills pose (6,) = (x, y, z, alpha, beta, gamma) and, when q has nq entries, the closed
    configuration (actuators from d, passive angles from the pose, at leg_q (3, 5)).

    Returns:
        OK, or FALLBACK when the Python route must decide (see the module docstring).
    """
    stroke = p[3]
    for i in range(3):
        if not (math.isfinite(d[i]) and abs(d[i]) - stroke <= 0.0):
            return FALLBACK
    # the linear guess: home + J_home^-1 d, angle steps capped
    s0 = p[11] * d[0] + p[12] * d[1] + p[13] * d[2]
    s1 = p[14] * d[0] + p[15] * d[1] + p[16] * d[2]
    s2 = p[17] * d[0] + p[18] * d[1] + p[19] * d[2]
    cap = angle_step if p[7] != 0.0 else math.inf
    scale = max(1.0, abs(s0) / cap, abs(s1) / cap)
    c0, c1, c2 = p[8] + s0 / scale, p[9] + s1 / scale, p[10] + s2 / scale
    jac = np.empty((3, 3))
    legs_out = np.zeros((3, 8))
    converged = False
    for _ in range(iterations):
        if not legs(p, c0, c1, c2, jac, legs_out):
            return FALLBACK
        f0, f1, f2 = legs_out[0, 2] - d[0], legs_out[1, 2] - d[1], legs_out[2, 2] - d[2]
        if max(abs(f0), abs(f1), abs(f2)) < tol:
            converged = True
            break
        s0, s1, s2 = _solve3(jac, f0, f1, f2)
        scale = max(1.0, abs(s0) / cap, abs(s1) / cap)
        c0, c1, c2 = c0 - s0 / scale, c1 - s1 / scale, c2 - s2 / scale
    if not converged:
        return FALLBACK
    angles = np.empty((3, 4))
    passive_angles(p, c0, c1, legs_out, angles)
    prox, dist = p[4], p[5]
    for i in range(3):
        if stroke - abs(legs_out[i, 2]) < 0.0:
            return FALLBACK
        slack = min(prox - abs(angles[i, 0]), prox - abs(angles[i, 1]))
        slack = min(slack, dist - abs(angles[i, 2]), dist - abs(angles[i, 3]))
        if slack < 0.0:
            return FALLBACK
    if p[7] != 0.0:
        ca, sa, cb, sb = math.cos(c0), math.sin(c0), math.cos(c1), math.sin(c1)
        num, den = -sa * sb, ca + cb
        h = math.hypot(num, den)
        sg, cg = num / h, den / h
        r11, r12, r22 = cb * cg, -cb * sg, ca * cg + num * sg
        pose[0], pose[1], pose[2] = 0.5 * p[0] * (r11 - r22), -p[0] * r12, c2
        pose[3], pose[4], pose[5] = c0, c1, math.atan2(num, den)
    else:
        pose[0], pose[1], pose[2], pose[3], pose[4], pose[5] = c0, c1, c2, 0.0, 0.0, 0.0
    if q.shape[0]:
        for i in range(3):
            q[leg_q[i, 0]] = d[i]
            for k in range(4):
                q[leg_q[i, k + 1]] = angles[i, k]
    return OK


def in_disk_cache(*args) -> bool:
    """Whether :func:`solve_pose` for these arguments' types is loaded here or in numba's disk cache.

    Reads numba's index file of the kernel (numba's own cache key: argument types, CPU, the
    bytecode's hash, the source file's stamp), the check numba makes before it compiles, without
    loading or compiling anything. Uses numba's private cache classes (0.68): if they change, or
    the cache is off, it answers True, and the kernel is called (compiled if need be) as before.
    """
    sig = tuple(solve_pose.typeof_pyval(a) for a in args)
    if sig in solve_pose.overloads:
        return True
    try:
        cache = solve_pose._cache
        key = cache._index_key(sig, solve_pose.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # numba's internals changed: behave as without this check
        return True
