"""Compiled linear algebra of closed-loop inverse-dynamics samples (numba).

The one-sample route (:mod:`puu_pin.dynamics.one_sample`) does with these kernels what the
batched route (:mod:`puu_pin.dynamics.joint_space`) does with some forty numpy calls of a
microsecond each, on the arrays Pinocchio returns, with few arguments (each costs numba's
dispatch about 0.2 us): the actuated and passive columns and the weld signs packed in one
integer array ``ci`` (:attr:`~puu_pin.dynamics.solver.SolverCache.ci`: act (na,), pas (nr,),
then the signs (2, nv)), the work in one float array ``W`` (nr + 3, nv): Jc_p^-1 in its first
nr rows and columns, then the rows q_dot, q_ddot and the row scaling D.

- :func:`velocity_kernel`: the inverse of the scaled passive closure block and its 1-norm
  condition (as :func:`~puu_pin.dynamics.solver.passive_inverse`, by Gauss-Jordan elimination
  with partial pivoting instead of LAPACK), and q_dot;
- :func:`acceleration_kernel`: the closure drift and q_ddot. The drift is the one of
  :func:`~puu_pin.dynamics.solver.closure_drift`: oMc1^-1 of (dJ1 - dJ2) q_dot, from
  Pinocchio's world Jacobian time variation ``dJ`` at (q, q_dot) (the module docstring of
  :mod:`~puu_pin.dynamics.solver` says why it is the drift);
- :func:`forces_kernel`: the closure multipliers and the actuator forces (as
  :func:`~puu_pin.dynamics.joint_space.actuator_forces`).

A kernel that finds something to report (a non-finite rate, a Type II pose) returns a status,
and the caller takes the batched route, which raises the typed error.

numba is imported here only; :mod:`puu_pin.kinematics.compiled_inverse` explains the cache.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

OK, NOT_FINITE, SINGULAR = 0, 1, 3
"""Statuses of :func:`velocity_kernel`."""


@njit(cache=True, error_model="numpy")
def _invert(a, out):
    """Invert: out = a^-1 by Gauss-Jordan elimination with partial pivoting; False if a is singular."""
    n = a.shape[0]
    m = a.copy()
    out[:, :] = 0.0
    for i in range(n):
        out[i, i] = 1.0
    for col in range(n):
        piv = col
        for r in range(col + 1, n):
            if abs(m[r, col]) > abs(m[piv, col]):
                piv = r
        if not abs(m[piv, col]) > 0.0:
            return False
        # m's columns left of col are never read again: its updates start at col + 1 (the
        # same operations on every entry that is read, so the same bits in out)
        if piv != col:
            for k in range(col, n):
                m[col, k], m[piv, k] = m[piv, k], m[col, k]
            for k in range(n):
                out[col, k], out[piv, k] = out[piv, k], out[col, k]
        inv_p = 1.0 / m[col, col]
        for k in range(col + 1, n):
            m[col, k] *= inv_p
        for k in range(n):
            out[col, k] *= inv_p
        for r in range(n):
            if r != col:
                f = m[r, col]
                if f != 0.0:
                    for k in range(col + 1, n):
                        m[r, k] -= f * m[col, k]
                    for k in range(n):
                        out[r, k] -= f * out[col, k]
    return True


@njit(cache=True, error_model="numpy")
def _norm1(a):
    """The 1-norm (largest column sum of |a|)."""
    best = 0.0
    for j in range(a.shape[1]):
        s = 0.0
        for i in range(a.shape[0]):
            s += abs(a[i, j])
        if not s <= best:
            best = s
    return best


@njit(cache=True, error_model="numpy")
def _passive_inverse(Jc, ci, row_scale, out):
    """out[:nr, :nr] = Jc_p^-1 = inv(D Jc_p) D; returns the 1-norm condition of D Jc_p (inf if singular)."""
    n, nv = Jc.shape
    na = nv - n
    scaled = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            scaled[i, j] = Jc[i, ci[na + j]] * row_scale[i]
    inv = np.empty((n, n))
    if not _invert(scaled, inv):
        return math.inf
    for i in range(n):
        for j in range(n):
            out[i, j] = inv[i, j] * row_scale[j]
    return _norm1(scaled) * _norm1(inv)


@njit(cache=True, error_model="numpy")
def velocity_kernel(Jc, d_dot, d_ddot, ci, max_condition, W):
    """Check the rates, invert the passive block, fill Jc_p^-1 and the row q_dot of ``W``.

    Args:
        Jc: (nr, nv) closure Jacobian (Pinocchio's, LOCAL frame of each platform anchor).
        d_dot: (na,) actuator rates [m/s] (checked finite).
        d_ddot: (na,) actuator accelerations [m/s^2] (checked finite).
        ci: The packed indices (module docstring).
        max_condition: Largest accepted condition of D Jc_p.
        W: The work array (module docstring): reads D (1/L on the linear rows, row nr + 2);
            fills Jc_p^-1 = inv(D Jc_p) D and q_dot (row nr): d_dot on the actuators,
            -Jc_p^-1 Jc_a d_dot on the passive joints.

    Returns:
        OK, NOT_FINITE or SINGULAR.
    """
    n, nv = Jc.shape
    na = nv - n
    for k in range(na):
        if not (math.isfinite(d_dot[k]) and math.isfinite(d_ddot[k])):
            return NOT_FINITE
    if not _passive_inverse(Jc, ci, W[n + 2], W) <= max_condition:
        return SINGULAR
    for k in range(na):
        W[n, ci[k]] = d_dot[k]
    for i in range(n):
        s = 0.0
        for j in range(n):
            t = 0.0
            for k in range(na):
                t += Jc[j, ci[k]] * d_dot[k]
            s += W[i, j] * t
        W[n, ci[na + i]] = -s
    return OK


@njit(cache=True, error_model="numpy")
def acceleration_kernel(dJ, O0, O1, Jc, d_ddot, ci, W):
    """Fill the row q_ddot of ``W`` on the closure from the drift (see the module docstring).

    Args:
        dJ: (6, nv) Pinocchio's ``data.dJ`` at (q, q_dot), world frame.
        O0: (4, 4) oMc1 of the first weld (world placement of its frame 1).
        O1: (4, 4) the same for the second weld.
        Jc: (nr, nv) closure Jacobian.
        d_ddot: (na,) actuator accelerations [m/s^2].
        ci: The packed indices (module docstring).
        W: The work array after :func:`velocity_kernel` (Jc_p^-1, q_dot); fills q_ddot (row
            nr + 1): d_ddot on the actuators, -Jc_p^-1 (drift + Jc_a d_ddot) on the others.
    """
    n, nv = Jc.shape
    na = nv - n
    drift = np.empty(n)
    rel = np.empty(6)
    for c in range(2):
        rel[:] = 0.0
        base = nv + c * nv
        for k in range(nv):
            sign = ci[base + k]
            if sign != 0:
                x = sign * W[n, k]
                for i in range(6):
                    rel[i] += dJ[i, k] * x
        X = O0 if c == 0 else O1
        # oMc1^-1 acting on the motion (linear; angular): R^T (lin - p x ang); R^T ang
        px, py, pz = X[0, 3], X[1, 3], X[2, 3]
        lx = rel[0] - (py * rel[5] - pz * rel[4])
        ly = rel[1] - (pz * rel[3] - px * rel[5])
        lz = rel[2] - (px * rel[4] - py * rel[3])
        for i in range(3):
            drift[6 * c + i] = X[0, i] * lx + X[1, i] * ly + X[2, i] * lz
            drift[6 * c + 3 + i] = X[0, i] * rel[3] + X[1, i] * rel[4] + X[2, i] * rel[5]
    for k in range(na):
        W[n + 1, ci[k]] = d_ddot[k]
    for i in range(n):
        s = 0.0
        for j in range(n):
            t = drift[j]
            for k in range(na):
                t += Jc[j, ci[k]] * d_ddot[k]
            s += W[i, j] * t
        W[n + 1, ci[na + i]] = -s


@njit(cache=True, error_model="numpy")
def forces_kernel(tau, Jc, ci, W):
    """F (na,) [N]: f = tau_a - Jc_a^T Jc_p^-T tau_p, tau = rnea - J_tool^T w.

    ``W`` holds Jc_p^-1 (:func:`velocity_kernel`); the caller subtracts the tool load, if any.
    """
    n, nv = Jc.shape
    na = nv - n
    lam = np.zeros(n)
    for j in range(n):
        for i in range(n):
            lam[j] += W[i, j] * tau[ci[na + i]]
    f = np.empty(na)
    for k in range(na):
        s = 0.0
        for j in range(n):
            s += Jc[j, ci[k]] * lam[j]
        f[k] = tau[ci[k]] - s
    return f
