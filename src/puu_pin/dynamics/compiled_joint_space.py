"""Compiled linear algebra of one closed-loop inverse-dynamics sample (numba).

The batched route (:mod:`puu_pin.dynamics.joint_space`) handles a sample as a batch of one:
some forty small numpy calls of a microsecond each. For one sample these kernels do the same
steps on the arrays Pinocchio returns, with few arguments (each costs numba's dispatch about
0.2 us): the actuated and passive columns and the weld signs packed in one integer array
``ci`` (see :func:`packed_indices`), the work in one float array ``W`` (nr + 3, nv): Jc_p^-1
in its first nr rows and columns, then the rows q_dot, q_ddot and the row scaling D.

- :func:`velocity_kernel`: the inverse of the scaled passive closure block and its 1-norm
  condition (as :func:`~puu_pin.dynamics.solver.passive_inverse`, by Gauss-Jordan elimination
  with partial pivoting instead of LAPACK), and q_dot;
- :func:`acceleration_kernel`: the closure drift and q_ddot. The drift is read from Pinocchio's
  world-frame Jacobian time variation ``dJ`` (``computeJointJacobiansTimeVariation`` at q,
  q_dot): the world spatial velocity of the weld's two bodies differs by (J1 - J2) q_dot, zero
  on the closure, so its rate (dJ1 - dJ2) q_dot + (J1 - J2) q_ddot is zero too, and the
  drift in the LOCAL frame of frame 1 is that rate's bias (dJ1 - dJ2) q_dot seen from
  oMc1. It equals :func:`~puu_pin.dynamics.solver.closure_drift` (a1 - X a2 + (v1 - X v2) x
  X v2, from the joint motions) on the closure, where the last term is zero; one array
  from Pinocchio instead of six joint motions read one by one (7 us);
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


def packed_indices(act: np.ndarray, pas: np.ndarray, weld_signs: np.ndarray) -> np.ndarray:
    """``ci`` of the kernels: act (na,), pas (nr,), then the weld signs (2, nv), int64.

    ``weld_signs`` is :attr:`~puu_pin.dynamics.solver.SolverCache.weld_signs`: +1 where column
    k moves the weld's joint 1 and not its joint 2, -1 for the reverse, 0 else.
    """
    return np.ascontiguousarray(np.concatenate([act, pas, np.ravel(weld_signs)]), dtype=np.int64)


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
def velocity_kernel(Jc, d_dot, d_ddot, ci, max_condition, W):
    """Check the rates, invert the passive block, fill Jc_p^-1 and the row q_dot of ``W``.

    Args:
        Jc: (nr, nv) closure Jacobian (Pinocchio's, LOCAL frame of each platform anchor).
        d_dot: (na,) actuator rates [m/s] (checked finite).
        d_ddot: (na,) actuator accelerations [m/s^2] (checked finite).
        ci: :func:`packed_indices`.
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
    row_scale = W[n + 2]
    scaled = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            scaled[i, j] = Jc[i, ci[na + j]] * row_scale[i]
    inv = np.empty((n, n))
    if not _invert(scaled, inv):
        return SINGULAR
    if not _norm1(scaled) * _norm1(inv) <= max_condition:
        return SINGULAR
    for i in range(n):
        for j in range(n):
            W[i, j] = inv[i, j] * row_scale[j]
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
        ci: :func:`packed_indices`.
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
