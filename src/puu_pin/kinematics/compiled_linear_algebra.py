"""Compiled small dense linear algebra (numba): Gauss-Jordan inverse and the 1-norm.

For the one-pose kernels, where LAPACK through numpy costs more in its call than in its
arithmetic. numba is imported here only; :mod:`puu_pin.kinematics.compiled_inverse` explains
the cache.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True)
def invert(m, out):
    """Invert: out = m^-1 by Gauss-Jordan elimination with partial pivoting; False if m is singular.

    m is overwritten (the caller's copy, if it needs one: a call allocates nothing).
    """
    n = m.shape[0]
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


@njit(cache=True, error_model="numpy", no_cfunc_wrapper=True, no_cpython_wrapper=True)
def norm1(a):
    """The 1-norm (largest column sum of |a|)."""
    best = 0.0
    for j in range(a.shape[1]):
        s = 0.0
        for i in range(a.shape[0]):
            s += abs(a[i, j])
        if not s <= best:
            best = s
    return best
