"""Compiled batch IK: each pose's three legs and limit checks in one numba loop.

The numpy route of :mod:`puu_pin.kinematics.inverse` makes some forty passes over (3, N) arrays
for a checked solve; here every pose is done in registers, one pass. The arithmetic is the numpy
route's, operation for operation (same order, no fused multiply-add, no fast-math), so the
displacements and the yes/no answers are the same bits wherever ``math.cos``, ``sin`` and
``hypot`` are numpy's (they are on this project's machines; the tests check it). The 3T U-joint
test uses the C library's ``atan2`` and ``asin`` where numpy may use its own vector versions: the
two can differ in the last bit, which changes an answer only for an angle within about 1e-16 rad
of its limit.

Only the failure *mask* is computed here; the reasons, legs and margins of the failing poses are
classified by the numpy route on that subset (:func:`puu_pin.kinematics.inverse.solve`).

One kernel for each mobility, so that a process compiles only the one its designs use (the
kernel of both, with a second kernel for the mask alone, compiled three times as long).

numba is imported here and nowhere on ``import puu_pin``: the kinematics functions import this
module on their first call. Kernels are cached on disk (``cache=True``): the first call of a
fresh install compiles them (about a second each, measured in docs/performance.md), later
processes load them in milliseconds.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from puu_pin.design import Design
from puu_pin.kinematics.legs import LEG_COS, LEG_SIN

C0, C1, C2 = LEG_COS
S0, S1, S2 = LEG_SIN


def ik_parameters(design: Design) -> np.ndarray:
    """The design numbers the kernels read, as one float array (cached on the design).

    Layout: r, R, L, L*L, stroke, sin(prox), cos(prox), sin(dist), cos(dist),
    L sin(min(dist, pi/2)), sin(theta0), cos(theta0), prox, dist, theta0 - pi/2, mobility
    (0 = 2R1T, 1 = 3T). Each is computed as the numpy route computes it.
    """
    cached = design.__dict__.get("_compiled_ik_parameters")
    if cached is not None:
        return cached
    L, prox, dist, theta0 = design.leg_length, design.proximal_u_limit, design.distal_u_limit, design.theta0
    p = np.array(
        [
            design.r,
            design.R,
            L,
            L * L,
            design.stroke,
            math.sin(prox),
            math.cos(prox),
            math.sin(dist),
            math.cos(dist),
            L * math.sin(min(dist, 0.5 * math.pi)),
            math.sin(theta0),
            math.cos(theta0),
            prox,
            dist,
            theta0 - 0.5 * math.pi,
            0.0 if design.mobility == "2R1T" else 1.0,
        ]
    )
    object.__setattr__(design, "_compiled_ik_parameters", p)  # a cache, not a field: eq/hash unchanged
    return p


@njit(cache=True, error_model="numpy", inline="always")
def _leg_2r1t(p, c, s, x, y, z, r11, r12, r22, r31, r32, r13, r23, r33, check):
    """One 2R1T leg: (ok, d). The expressions of inverse._platform_2r1t and _u_joints_ok_2r1t.

    Branch-free (NaN flows through where a leg cannot reach), so that the compiler vectorizes
    the loop over poses.
    """
    r, R, L = p[0], p[1], p[2]
    p00 = c * c * r11 + (2 * c * s) * r12 + s * s * r22
    p20 = c * r31 + s * r32
    rho = c * x + s * y + r * p00
    az = z + r * p20
    g = R - rho
    gap2 = g * g
    hv = math.sqrt(p[3] - gap2)
    d = az - hv
    c_psi, s_psi = p[10], -p[11]
    p02 = c * r13 + s * r23
    p10 = (c * s) * (r22 - r11) + (c * c - s * s) * r12
    p12 = c * r23 - s * r13
    p21 = c * r32 - s * r31
    col0_x = c_psi * p00 - s_psi * p02
    col0_z = c_psi * p20 - s_psi * r33
    m22 = hv * (s_psi * p20 + c_psi * r33) - g * (s_psi * p00 + c_psi * p02)
    m00 = hv * col0_x + g * col0_z
    m10 = L * (c_psi * p10 - s_psi * p12)
    m20 = hv * col0_z - g * col0_x
    m21 = hv * p21 - g * p10
    s0, c0 = p[10], p[11]
    limits = abs(d) <= p[4]
    limits &= p[5] * (g * c0 + hv * s0) - p[6] * abs(hv * c0 - g * s0) >= 0.0  # proximal a
    limits &= p[5] * m00 - p[6] * abs(m10) >= 0.0  # proximal b
    limits &= abs(m20) <= p[9]  # distal a
    limits &= p[7] * m22 - p[8] * abs(m21) >= 0.0  # distal b
    return (gap2 < p[3]) & (limits | (not check)), d


@njit(cache=True, error_model="numpy", inline="always")
def _pose_2r1t(p, ca, sa, cb, sb, h, z, check):
    """(ok, d0, d1, d2) of one 2R1T pose from its trigonometry: constrained_rotation, third_row, legs."""
    r = p[0]
    num, den = -sa * sb, ca + cb
    sg, cg = num / h, den / h
    r11, r12, r22 = cb * cg, -cb * sg, ca * cg + num * sg
    r31, r32 = sa * sg - ca * sb * cg, sa * cg + ca * sb * sg
    r13, r23, r33 = sb, -sa * cb, ca * cb
    x, y = 0.5 * r * (r11 - r22), -r * r12
    ok0, d0 = _leg_2r1t(p, C0, S0, x, y, z, r11, r12, r22, r31, r32, r13, r23, r33, check)
    ok1, d1 = _leg_2r1t(p, C1, S1, x, y, z, r11, r12, r22, r31, r32, r13, r23, r33, check)
    ok2, d2 = _leg_2r1t(p, C2, S2, x, y, z, r11, r12, r22, r31, r32, r13, r23, r33, check)
    return ok0 & ok1 & ok2 & (den > 0.0), d0, d1, d2


BLOCK = 256
"""Poses per block of the 2R1T loops: the trigonometry (C library calls) fills a block of
buffers, then a branch-free loop over the block does the rest, vectorized."""


@njit(cache=True, error_model="numpy", inline="always")
def _trigonometry(c0, c1, start, m, buf):
    """The trigonometry of a block: cos, sin of alpha and beta, hypot(-sa sb, ca + cb)."""
    for k in range(m):
        ca, sa = math.cos(c0[start + k]), math.sin(c0[start + k])
        cb, sb = math.cos(c1[start + k]), math.sin(c1[start + k])
        buf[0, k], buf[1, k], buf[2, k], buf[3, k] = ca, sa, cb, sb
        buf[4, k] = math.hypot(-sa * sb, ca + cb)


@njit(cache=True, error_model="numpy", inline="always")
def _leg_3t(p, c, s, x, y, z, check):
    """One 3T leg: (ok, d). The expressions of inverse._platform_3t and _u_joints_ok_3t."""
    rho = c * x + s * y + p[0]
    tau = -s * x + c * y
    g = p[1] - rho
    gap2 = g * g + tau * tau
    hv = math.sqrt(p[3] - gap2)
    d = z - hv
    ok = gap2 < p[3]
    if not check or not ok:
        return ok, d
    t1 = abs(math.atan2(-g, hv) - p[14])
    t2 = abs(math.asin(min(max(tau / p[2], -1.0), 1.0)))
    ok = abs(d) <= p[4] and t1 <= p[12] and t2 <= p[12] and t2 <= p[13] and t1 <= p[13]
    return ok, d


@njit(cache=True, error_model="numpy", inline="always")
def _pose_3t(p, x, y, z, check):
    ok0, d0 = _leg_3t(p, C0, S0, x, y, z, check)
    ok1, d1 = _leg_3t(p, C1, S1, x, y, z, check)
    ok2, d2 = _leg_3t(p, C2, S2, x, y, z, check)
    return ok0 and ok1 and ok2, d0, d1, d2


@njit(cache=True, error_model="numpy")
def solve_3t(p, c0, c1, c2, check, d, ok):
    """Fill d (N, 3) [m] (NaN rows where a pose fails) and ok (N,) for N 3T poses."""
    for i in range(c0.shape[0]):
        good, d0, d1, d2 = _pose_3t(p, c0[i], c1[i], c2[i], check)
        ok[i] = good
        d[i, 0], d[i, 1], d[i, 2] = (d0, d1, d2) if good else (math.nan, math.nan, math.nan)


@njit(cache=True, error_model="numpy")
def solve_2r1t(p, c0, c1, c2, check, d, ok):
    """Fill d (N, 3) [m] (NaN rows where a pose fails) and ok (N,) for N 2R1T poses."""
    n = c0.shape[0]
    buf = np.empty((8, BLOCK))
    for start in range(0, n, BLOCK):
        m = min(BLOCK, n - start)
        _trigonometry(c0, c1, start, m, buf)
        for k in range(m):  # vectorized: contiguous stores only
            good, d0, d1, d2 = _pose_2r1t(
                p, buf[0, k], buf[1, k], buf[2, k], buf[3, k], buf[4, k], c2[start + k], check
            )
            ok[start + k] = good
            buf[5, k] = d0 if good else math.nan
            buf[6, k] = d1 if good else math.nan
            buf[7, k] = d2 if good else math.nan
        for k in range(m):
            d[start + k, 0], d[start + k, 1], d[start + k, 2] = buf[5, k], buf[6, k], buf[7, k]


def solve_mask(
    design: Design, c0: np.ndarray, c1: np.ndarray, c2: np.ndarray, check_limits: bool
) -> tuple[np.ndarray, np.ndarray]:
    """(d (N, 3) [m] with NaN rows where a pose fails, ok (N,)) for flat float arrays c0, c1, c2."""
    n = c0.shape[0]
    d = np.empty((n, 3))
    ok = np.empty(n, dtype=np.bool_)
    p = ik_parameters(design)
    (solve_3t if p[15] != 0.0 else solve_2r1t)(p, c0, c1, c2, check_limits, d, ok)
    return d, ok


def feasible_mask(
    design: Design, c0: np.ndarray, c1: np.ndarray, c2: np.ndarray, check_limits: bool
) -> np.ndarray:
    """(N,) True where the pose closes, for float arrays c0, c1, c2 of one shape (N,).

    The solve kernel's mask: a kernel of its own for the mask alone compiled as long again
    (2-3 s) and was no faster on the tilt search's 120 poses a call.
    """
    return solve_mask(design, c0, c1, c2, check_limits)[1]
