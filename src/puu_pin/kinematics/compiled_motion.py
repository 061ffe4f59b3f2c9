"""Compiled closed-form motion of the nominal legs: q, q_dot, q_ddot and G = dq/dd in one call.

The one-pose inverse dynamics needs the tree's configuration q, its rates and accelerations on
the closure, and G = dq/dd (nv x 3, the tree's velocity per unit actuator rate: the forces are
f = G^T (tau - J_tool^T w) by the power balance). Pinocchio's closure Jacobian and its time
variation give them in general; for the nominal robot they follow from each leg's own serial
chain in closed form, which is what this kernel does (numba, ``math`` only).

Derivation (world frame, leg k, rail angle phi_k, psi = theta0 - pi/2). Leg k is the chain
slider (prismatic along e_z) - proximal U (axes u1, u2 through b_k, the slider joint) - rod of
length L - distal U (axes u3, u4 through a_k, the platform joint). With the frames of the URDF,
F1 = Rz(phi_k) Ry(psi + th1), F2 = F1 Rot(ax_b, th2), F3 = F2 Rot(ax_da, th3):

    u1 = Rz(phi_k) e_y,  u2 = F1 ax_b,  u3 = F2 ax_da,  u4 = F3 ax_db,  l_k = a_k - b_k = L F2 e_z

(2R1T: ax_b = e_z, the rod's own spin, ax_da = e_y, ax_db = e_x; 3T: e_x, e_x, e_y). The rod turns
at w_r = th1' u1 + th2' u2, the leg's end at w_k = w_r + th3' u3 + th4' u4, and a_k moves at

    a_k' = d_k' e_z + w_r x l_k.

Leg 1 carries the platform (w_p = w_1); legs 2 and 3 are welded to it at a_k, so each weld asks
that leg k's end twist at a_k equal the platform's, a_1' + w_p x rho_k (rho_k = a_k - a_1):

    [cols_k] th_k' - [T_k cols_1] th_1' = (d_1' - d_k') e_z   (linear rows),  0 (angular rows),

cols_k the leg's passive joint twists at a_k (linear u_j x l_k for the proximal axes, 0 for the
distal ones; angular u_j) and T_k the shift of a twist from a_1 to a_k (linear += angular x
rho_k). These 12 equations in the 12 passive rates are M th' = rhs, M the passive closure block.
Differentiating once more with u1' = 0, u2' = (th1' u1) x u2, u3' = w_r x u3, u4' = (w_r + th3'
u3) x u4 gives the same M on the left, and on the right

    linear:  (d_1'' - d_k'') e_z + beta_a1 - beta_ak + beta_w1 x rho_k + w_p x (w_p x rho_k),
    angular: beta_w1 - beta_wk,

with each leg's bias terms beta_a = th1' th2' (u1 x u2) x l + w_r x (w_r x l) (the rod end's
acceleration at zero joint accelerations) and beta_w = th1' th2' (u1 x u2) + th3' (w_r x u3) +
th4' ((w_r + th3' u3) x u4) (the end's angular acceleration at zero joint accelerations).

M is built with its rows in each weld's anchor frame (Rot = the leg end's frame, which is the
platform anchor's at the closure) and the linear rows divided by L: then it is Pinocchio's
scaled passive block D Jc_p up to the order and signs of its rows and columns, so its 1-norm
condition (which those do not change) is the batched route's Type II figure, to rounding.

numba is imported here only; :mod:`puu_pin.kinematics.compiled_inverse` explains the cache.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from puu_pin.kinematics.compiled_linear_algebra import invert, norm1
from puu_pin.kinematics.compiled_scalar import C0, C1, C2, S0, S1, S2, solve_pose

OK, FALLBACK, SINGULAR = 0, 1, 3
"""Status of :func:`leg_motion`: done, take the checked route, or a Type II pose (condition
above the threshold, or too near it to decide here)."""

NV = 15
"""Tree DOF: 3 legs x (slider, proximal a, b, distal a, b)."""

MARGIN = 1e-4
"""Relative margin below the Type II threshold: a condition this close to it is left to the
checked route, whose LAPACK figure differs from this one by up to about 50 condition x eps
(measured: 5e-13 relative over 2178 random poses of both layouts, conditions up to 690), so
about 1e-6 at the threshold 1e8. Poses within the U-joint limits stay below 1e3."""

P_TOOL, P_SETTINGS, P_LEG_Q, P_SIZE = 20, 23, 28, 43
"""Offsets in the parameter array of :func:`leg_motion` (:func:`motion_parameters`)."""

G_ROWS, V_ROW, A_ROW, TOOL_ROWS, COND, POSE, Q, SCRATCH = 0, 45, 60, 75, 93, 94, 100, 115
"""Offsets in the work array ``W`` of :func:`leg_motion`: G^T (3, nv) row-major, q_dot (nv,),
q_ddot (nv,), the tool twist per actuator rate (3, 6) row-major, the condition, the pose (6,),
q (nv,), then the kernel's scratch (its arrays, so that a call allocates nothing)."""

_COS, _SIN = (C0, C1, C2), (S0, S1, S2)

_Y = np.int64(1)
"""The axis e_y, typed int64 as the other axes: a literal 1 would compile a second _turn."""

W_SIZE = SCRATCH + 36 + 9 + 27 + 9 + 144 + 144 + 12 + 12 + 18 + 9


def motion_parameters(fk_p: np.ndarray, tool: np.ndarray, settings: tuple, leg_q: np.ndarray) -> np.ndarray:
    """The one float array :func:`leg_motion` reads (numba's dispatch costs about 0.2 us an argument).

    Args:
        fk_p: :func:`~puu_pin.kinematics.compiled_scalar.fk_parameters` of the design (20,).
        tool: (3,) the tool tip's offset from leg 1's distal U-joint centre, in that leg's end
            frame [m].
        settings: The FK's tolerance [m], iterations and angle step [rad], the Type II
            threshold on the condition, and the largest accepted entry of a weld's c1Mc2 - I.
        leg_q: (3, 5) indices of each leg's joints in q (and v: nq = nv).
    """
    p = np.concatenate(
        [fk_p, tool, np.asarray(settings, dtype=float), np.asarray(leg_q, dtype=float).ravel()]
    )
    assert p.size == P_SIZE and fk_p.size == P_TOOL
    return p


# The helpers are plain calls, not numba's inline="always" (LLVM inlines them in the final
# module): measured, numba's inliner cost more compile time than a call's fixed cost. No cfunc
# wrapper (nothing takes their address) and, where Python never calls them, no CPython wrapper:
# less to compile (docs/performance.md, issue 22, fourth round).
@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _turn(F, axis, angle):
    """F = F Rot(local axis 0/1/2, angle), in place on the columns of the (3, 3) array F."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    for r in range(3):
        fi, fj = F[r, i], F[r, j]
        F[r, i], F[r, j] = c * fi + s * fj, -s * fi + c * fj


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
def _leg_frames(p, q, leg_q, U, Lv, Fe, A):
    """Axes U (3 legs, 4, 3), rod vectors Lv (3, 3), end frames Fe (3, 3, 3), joints A (3, 3)."""
    R, L, psi = p[1], p[2], p[6] - 0.5 * math.pi
    two_r = p[7] != 0.0
    ax_b = 2 if two_r else 0
    ax_da = 1 if two_r else 0
    ax_db = 0 if two_r else 1
    for k in range(3):
        c, s, F = _COS[k], _SIN[k], Fe[k]
        F[0, 0], F[0, 1], F[0, 2] = c, -s, 0.0
        F[1, 0], F[1, 1], F[1, 2] = s, c, 0.0
        F[2, 0], F[2, 1], F[2, 2] = 0.0, 0.0, 1.0
        _turn(F, _Y, psi + q[leg_q[k, 1]])
        for r in range(3):
            U[k, 0, r] = F[r, 1]
            U[k, 1, r] = F[r, ax_b]
        _turn(F, ax_b, q[leg_q[k, 2]])
        for r in range(3):
            Lv[k, r] = L * F[r, 2]
            U[k, 2, r] = F[r, ax_da]
        _turn(F, ax_da, q[leg_q[k, 3]])
        for r in range(3):
            U[k, 3, r] = F[r, ax_db]
        _turn(F, ax_db, q[leg_q[k, 4]])
        A[k, 0], A[k, 1], A[k, 2] = R * c + Lv[k, 0], R * s + Lv[k, 1], q[leg_q[k, 0]] + Lv[k, 2]


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
def weld_error(p, Fe, A, F):
    """The largest entry of c1Mc2 - I over the two welds, from the legs' frames (F: scratch).

    Frame 1 is the platform anchor (the platform rides on leg 1's end: R_p = Fe_1 Ry(-psi), the
    anchor k at R_p (r_k - r_1) from a_1, turned by Rz(phi_k) Ry(psi)), frame 2 leg k's end
    (Fe_k at a_k). The test of Pinocchio's ``c1Mc2.isIdentity(precision)``, on these frames.
    """
    r, psi = p[0], p[6] - 0.5 * math.pi
    Fp = F
    for i in range(3):
        for j in range(3):
            Fp[i, j] = Fe[0, i, j]
    _turn(Fp, _Y, -psi)  # the platform's orientation R_p
    worst = 0.0
    for k in range(1, 3):
        c, s = _COS[k], _SIN[k]
        # the anchor's position from a_1, world: R_p r (c_k - c_1, s_k - s_1, 0)
        x, y = r * (c - C0), r * (s - S0)
        dp0 = A[k, 0] - A[0, 0] - (Fp[0, 0] * x + Fp[0, 1] * y)
        dp1 = A[k, 1] - A[0, 1] - (Fp[1, 0] * x + Fp[1, 1] * y)
        dp2 = A[k, 2] - A[0, 2] - (Fp[2, 0] * x + Fp[2, 1] * y)
        # the anchor's axes R_p Rz(phi_k) Ry(psi), column by column against Fe_k
        cp, sp = math.cos(psi), math.sin(psi)
        for j in range(3):
            # Rz(phi_k) Ry(psi) e_j in the platform frame
            if j == 0:
                v0, v1, v2 = c * cp, s * cp, -sp
            elif j == 1:
                v0, v1, v2 = -s, c, 0.0
            else:
                v0, v1, v2 = c * sp, s * sp, cp
            a0 = Fp[0, 0] * v0 + Fp[0, 1] * v1 + Fp[0, 2] * v2
            a1 = Fp[1, 0] * v0 + Fp[1, 1] * v1 + Fp[1, 2] * v2
            a2 = Fp[2, 0] * v0 + Fp[2, 1] * v1 + Fp[2, 2] * v2
            # row j of c1Mc2: (R1^T R2)[j, m] = a . Fe_k[:, m]; its translation a . dp
            for m in range(3):
                e = a0 * Fe[k, 0, m] + a1 * Fe[k, 1, m] + a2 * Fe[k, 2, m] - (1.0 if m == j else 0.0)
                if not abs(e) <= worst:
                    worst = abs(e)
            e = a0 * dp0 + a1 * dp1 + a2 * dp2
            if not abs(e) <= worst:
                worst = abs(e)
    return worst


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _put(M, row, col, v0, v1, v2, F, scale):
    """M[row:row+3, col] = scale F^T v (a world vector in the frame F)."""
    M[row, col] = scale * (F[0, 0] * v0 + F[1, 0] * v1 + F[2, 0] * v2)
    M[row + 1, col] = scale * (F[0, 1] * v0 + F[1, 1] * v1 + F[2, 1] * v2)
    M[row + 2, col] = scale * (F[0, 2] * v0 + F[1, 2] * v1 + F[2, 2] * v2)


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _column(leg):
    """The first column of leg ``leg``'s passive rates in M: legs 2, 3, then 1.

    Legs 2 and 3 each reach one weld's rows only: with their columns first, the elimination
    leaves the other weld's rows alone until leg 1's columns (half the work of the inverse).
    """
    return 4 * ((leg + 2) % 3)


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _closure_block(U, Lv, Fe, A, inv_L, M):
    """M (12, 12): the scaled passive closure block in the anchor frames (module docstring)."""
    M[:, :] = 0.0
    for w in range(2):
        k, F, row = w + 1, Fe[w + 1], 6 * w
        r0, r1, r2 = A[k, 0] - A[0, 0], A[k, 1] - A[0, 1], A[k, 2] - A[0, 2]
        for side in range(2):
            leg, sign = (k, 1.0) if side == 0 else (0, -1.0)
            for j in range(4):
                u0, u1, u2 = U[leg, j, 0], U[leg, j, 1], U[leg, j, 2]
                lx, ly, lz = 0.0, 0.0, 0.0
                if j < 2:
                    lx, ly, lz = _cross(u0, u1, u2, Lv[leg, 0], Lv[leg, 1], Lv[leg, 2])
                if leg == 0:  # shifted from a_1 to a_k
                    sx, sy, sz = _cross(u0, u1, u2, r0, r1, r2)
                    lx, ly, lz = lx + sx, ly + sy, lz + sz
                col = _column(leg) + j
                _put(M, row, col, lx, ly, lz, F, sign * inv_L)
                _put(M, row + 3, col, u0, u1, u2, F, sign)


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _biases(U, Lv, th, B):
    """B (3 legs, 2, 3): beta_a and beta_w of each leg at the joint rates th (3, 4)."""
    for k in range(3):
        t1, t2, t3, t4 = th[k, 0], th[k, 1], th[k, 2], th[k, 3]
        u1, u2, u3, u4 = U[k, 0], U[k, 1], U[k, 2], U[k, 3]
        wr0, wr1, wr2 = t1 * u1[0] + t2 * u2[0], t1 * u1[1] + t2 * u2[1], t1 * u1[2] + t2 * u2[2]
        c0, c1, c2 = _cross(u1[0], u1[1], u1[2], u2[0], u2[1], u2[2])
        c0, c1, c2 = t1 * t2 * c0, t1 * t2 * c1, t1 * t2 * c2
        l0, l1, l2 = Lv[k, 0], Lv[k, 1], Lv[k, 2]
        x0, x1, x2 = _cross(c0, c1, c2, l0, l1, l2)
        v0, v1, v2 = _cross(wr0, wr1, wr2, l0, l1, l2)
        y0, y1, y2 = _cross(wr0, wr1, wr2, v0, v1, v2)
        B[k, 0, 0], B[k, 0, 1], B[k, 0, 2] = x0 + y0, x1 + y1, x2 + y2
        e0, e1, e2 = _cross(wr0, wr1, wr2, u3[0], u3[1], u3[2])
        wd0, wd1, wd2 = wr0 + t3 * u3[0], wr1 + t3 * u3[1], wr2 + t3 * u3[2]
        f0, f1, f2 = _cross(wd0, wd1, wd2, u4[0], u4[1], u4[2])
        B[k, 1, 0] = c0 + t3 * e0 + t4 * f0
        B[k, 1, 1] = c1 + t3 * e1 + t4 * f1
        B[k, 1, 2] = c2 + t3 * e2 + t4 * f2


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
def leg_motion(p, d, d_dot, d_ddot, W):
    """q, q_dot, q_ddot, G = dq/dd and the tool twist map of the nominal robot at one sample.

    Args:
        p: :func:`motion_parameters`.
        d: (3,) actuator displacements [m].
        d_dot: (3,) actuator rates [m/s].
        d_ddot: (3,) actuator accelerations [m/s^2].
        W: (W_SIZE,) filled at the offsets of :data:`G_ROWS` ...: G^T, q_dot, q_ddot, the world
            twist (linear at the tool tip; angular) of ``drill_tip`` per unit actuator rate,
            the 1-norm condition of the scaled passive closure block, the platform pose (x, y,
            z, alpha, beta, gamma) and the closed configuration q.

    Returns:
        OK; FALLBACK when the FK leaves the pose to the Python route, a rate is not finite or
        a weld is not closed to the precision (:func:`weld_error`);
        SINGULAR when the condition is above the threshold times (1 - MARGIN).
    """
    leg_q = np.empty((3, 5), dtype=np.int64)
    for k in range(3):
        for j in range(5):
            leg_q[k, j] = int(p[P_LEG_Q + 5 * k + j])
    q = W[Q : Q + NV]
    ps = P_SETTINGS
    if solve_pose(p, d, leg_q, W[POSE : POSE + 6], q, p[ps], int(p[ps + 1]), p[ps + 2]):
        return FALLBACK
    for k in range(3):
        if not (math.isfinite(d_dot[k]) and math.isfinite(d_ddot[k])):
            return FALLBACK
    o = SCRATCH
    U = W[o : o + 36].reshape((3, 4, 3))
    Lv = W[o + 36 : o + 45].reshape((3, 3))
    Fe = W[o + 45 : o + 72].reshape((3, 3, 3))
    A = W[o + 72 : o + 81].reshape((3, 3))
    M = W[o + 81 : o + 225].reshape((12, 12))
    Mi = W[o + 225 : o + 369].reshape((12, 12))
    rhs = W[o + 369 : o + 381]
    th = W[o + 381 : o + 393].reshape((3, 4))
    B = W[o + 393 : o + 411].reshape((3, 2, 3))
    F = W[o + 411 : o + 420].reshape((3, 3))
    _leg_frames(p, q, leg_q, U, Lv, Fe, A)
    if not weld_error(p, Fe, A, F) <= p[ps + 4]:
        return FALLBACK
    inv_L = 1.0 / p[2]
    _closure_block(U, Lv, Fe, A, inv_L, M)
    norm = norm1(M)
    if not invert(M, Mi):  # M is overwritten
        W[COND] = math.inf
        return SINGULAR
    cond = norm * norm1(Mi)
    W[COND] = cond
    if not cond <= p[ps + 3] * (1.0 - MARGIN):
        return SINGULAR
    # G: actuator a's column of the right-hand side is (d_1' - d_k') e_z on weld k's linear rows
    for a in range(3):
        for w in range(2):
            sign = (1.0 if a == 0 else 0.0) - (1.0 if a == w + 1 else 0.0)
            _put_vec(rhs, 6 * w, 0.0, 0.0, sign * inv_L, Fe[w + 1])
            rhs[6 * w + 3], rhs[6 * w + 4], rhs[6 * w + 5] = 0.0, 0.0, 0.0
        for k in range(3):
            W[G_ROWS + a * NV + leg_q[k, 0]] = 1.0 if k == a else 0.0
            for j in range(4):
                t = 0.0
                for i in range(12):
                    t += Mi[_column(k) + j, i] * rhs[i]
                W[G_ROWS + a * NV + leg_q[k, j + 1]] = t
    for i in range(NV):
        W[V_ROW + i] = (
            W[G_ROWS + i] * d_dot[0] + W[G_ROWS + NV + i] * d_dot[1] + W[G_ROWS + 2 * NV + i] * d_dot[2]
        )
    for k in range(3):
        for j in range(4):
            th[k, j] = W[V_ROW + leg_q[k, j + 1]]
    _biases(U, Lv, th, B)
    wp0, wp1, wp2 = 0.0, 0.0, 0.0
    for j in range(4):
        wp0 += th[0, j] * U[0, j, 0]
        wp1 += th[0, j] * U[0, j, 1]
        wp2 += th[0, j] * U[0, j, 2]
    for w in range(2):
        k = w + 1
        r0, r1, r2 = A[k, 0] - A[0, 0], A[k, 1] - A[0, 1], A[k, 2] - A[0, 2]
        x0, x1, x2 = _cross(B[0, 1, 0], B[0, 1, 1], B[0, 1, 2], r0, r1, r2)
        v0, v1, v2 = _cross(wp0, wp1, wp2, r0, r1, r2)
        y0, y1, y2 = _cross(wp0, wp1, wp2, v0, v1, v2)
        lin0 = B[0, 0, 0] - B[k, 0, 0] + x0 + y0
        lin1 = B[0, 0, 1] - B[k, 0, 1] + x1 + y1
        lin2 = B[0, 0, 2] - B[k, 0, 2] + x2 + y2 + d_ddot[0] - d_ddot[k]
        _put_vec(rhs, 6 * w, lin0 * inv_L, lin1 * inv_L, lin2 * inv_L, Fe[k])
        _put_vec(
            rhs, 6 * w + 3, B[0, 1, 0] - B[k, 1, 0], B[0, 1, 1] - B[k, 1, 1], B[0, 1, 2] - B[k, 1, 2], Fe[k]
        )
    for k in range(3):
        W[A_ROW + leg_q[k, 0]] = d_ddot[k]
        for j in range(4):
            t = 0.0
            for i in range(12):
                t += Mi[_column(k) + j, i] * rhs[i]
            W[A_ROW + leg_q[k, j + 1]] = t
    _tool_map(p, U, Lv, Fe, leg_q, W)
    return OK


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _put_vec(out, row, v0, v1, v2, F):
    """out[row:row+3] = F^T v."""
    out[row] = F[0, 0] * v0 + F[1, 0] * v1 + F[2, 0] * v2
    out[row + 1] = F[0, 1] * v0 + F[1, 1] * v1 + F[2, 1] * v2
    out[row + 2] = F[0, 2] * v0 + F[1, 2] * v1 + F[2, 2] * v2


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def _tool_map(p, U, Lv, Fe, leg_q, W):
    """The tool tip's world twist (linear; angular) per unit actuator rate, into W[TOOL_ROWS:]."""
    F = Fe[0]
    o0, o1, o2 = p[P_TOOL], p[P_TOOL + 1], p[P_TOOL + 2]
    t0 = F[0, 0] * o0 + F[0, 1] * o1 + F[0, 2] * o2  # tip - a_1, world
    t1 = F[1, 0] * o0 + F[1, 1] * o1 + F[1, 2] * o2
    t2 = F[2, 0] * o0 + F[2, 1] * o1 + F[2, 2] * o2
    for a in range(3):
        g = W[G_ROWS + a * NV : G_ROWS + (a + 1) * NV]
        w0, w1, w2 = 0.0, 0.0, 0.0
        v0, v1, v2 = 0.0, 0.0, g[leg_q[0, 0]]
        for j in range(4):
            r = g[leg_q[0, j + 1]]
            w0 += r * U[0, j, 0]
            w1 += r * U[0, j, 1]
            w2 += r * U[0, j, 2]
            if j == 1:  # the rod's angular velocity moves a_1
                x0, x1, x2 = _cross(w0, w1, w2, Lv[0, 0], Lv[0, 1], Lv[0, 2])
                v0, v1, v2 = v0 + x0, v1 + x1, v2 + x2
        x0, x1, x2 = _cross(w0, w1, w2, t0, t1, t2)
        base = TOOL_ROWS + 6 * a
        W[base], W[base + 1], W[base + 2] = v0 + x0, v1 + x1, v2 + x2
        W[base + 3], W[base + 4], W[base + 5] = w0, w1, w2
