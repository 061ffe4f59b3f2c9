"""Heat conduction around the drill axis: axisymmetric finite volumes, implicit in time.

The bone is a cylinder r in [0, R], z in [z0, z1] about the drill axis (z along the drill, from
the entry). Cells are rings of (dr, dz); the temperature rise theta = T - T_body obeys

    C dtheta/dt + L theta = Q,

C the cells' heat capacities rho c V, L the conductance matrix (2 pi r k dz / dr between rings, k
pi (r_o^2 - r_i^2) / dz between layers, to theta = 0 at the outer radius and, if ``ends`` is
"body", at the two end faces; "insulated" ends carry no heat), Q the power put into each cell.
Backward Euler, (C/dt + L) theta' = C/dt theta + Q, factorised once: the matrix is symmetric
positive definite and, cells numbered layer by layer (or ring by ring, whichever is fewer), banded
with the half-bandwidth of the shorter side, so a banded Cholesky factor (LAPACK dpbtrf, dpbtrs)
solves each step; a grid wider than :data:`BAND_MAX` both ways goes to SuperLU (scipy.sparse).

The balance is kept in joules: heat_in = sum Q dt, heat_stored = sum C theta, heat_lost = sum over
the boundary faces of G theta' dt; the discrete scheme conserves energy, so heat_in = heat_stored
+ heat_lost up to the linear solver's round-off.

Simplification, stated in the docs: the drilled hole is not removed from the grid (bone fills it);
the heat enters where the tip is.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from puu_pin.exceptions import InvalidValueError
from puu_pin.process.dose import dose_rate
from puu_pin.process.properties import BoneThermal

ENDS = ("body", "insulated")
MAX_CELLS = 200_000
"""Largest grid accepted (memory of the factorisation stays below ~1 GB)."""
BAND_MAX = 128
"""Widest half-bandwidth (cells on the grid's shorter side) solved as a banded Cholesky factor.

Its storage is (band + 1) * cells doubles (at most 206 MB) and its cost per step 4 * band * cells
flops; a wider grid goes to SuperLU, whose fill-reducing ordering costs less there."""


@dataclass(frozen=True)
class Grid:
    """Cell edges of the axisymmetric grid [m]: r_edges (nr + 1,) from 0, z_edges (nz + 1,)."""

    r_edges: np.ndarray
    z_edges: np.ndarray

    @classmethod
    def uniform(cls, radius: float, nr: int, z0: float, z1: float, nz: int) -> Grid:
        """A uniform grid over r in [0, radius], z in [z0, z1]."""
        if not (radius > 0 and z1 > z0 and nr >= 2 and nz >= 1):
            raise InvalidValueError("grid", (radius, nr, z0, z1, nz), "radius > 0, z1 > z0, nr >= 2, nz >= 1")
        if nr * nz > MAX_CELLS:
            raise InvalidValueError("grid", (nr, nz), f"at most {MAX_CELLS} cells (nr * nz)")
        return cls(np.linspace(0.0, radius, nr + 1), np.linspace(z0, z1, nz + 1))

    @property
    def r(self) -> np.ndarray:
        """(nr,) ring centre radii [m]."""
        return 0.5 * (self.r_edges[1:] + self.r_edges[:-1])

    @property
    def z(self) -> np.ndarray:
        """(nz,) layer centres [m]."""
        return 0.5 * (self.z_edges[1:] + self.z_edges[:-1])

    @property
    def volume(self) -> np.ndarray:
        """(nz, nr) cell volumes [m^3]."""
        ring = math.pi * np.diff(self.r_edges**2)
        return np.diff(self.z_edges)[:, None] * ring[None, :]


@dataclass
class ThermalResult:
    """The temperature field over time, its dose and its energy balance.

    Attributes:
        grid: The grid.
        t: (N,) times [s] (t[0] = 0, the initial state).
        temperature_c: (nz, nr) temperature at the end [degC].
        peak_c: (nz, nr) highest temperature of every cell over the run [degC].
        cem43: (nz, nr) thermal dose of every cell [CEM43 min].
        probe_c: (N, P) temperature histories at the probe cells [degC] (P = 0 without probes).
        heat_in, heat_stored, heat_lost: [J] energy put in, held by the bone at the end, and
            conducted out through the boundary.
    """

    grid: Grid
    t: np.ndarray
    temperature_c: np.ndarray
    peak_c: np.ndarray
    cem43: np.ndarray
    probe_c: np.ndarray
    heat_in: float
    heat_stored: float
    heat_lost: float

    @property
    def balance_error(self) -> float:
        """|heat_in - heat_stored - heat_lost| / heat_in (0 without heat)."""
        if self.heat_in == 0:
            return 0.0
        return abs(self.heat_in - self.heat_stored - self.heat_lost) / self.heat_in


def _operator(grid: Grid, props: BoneThermal, ends: str):
    """Sparse conductance matrix L (n, n) and the boundary conductance of every cell (n,)."""
    from scipy import sparse  # heavy: imported where used

    k = props.conductivity
    re, ze = grid.r_edges, grid.z_edges
    rc, dz = grid.r, np.diff(ze)
    nr, nz = rc.size, dz.size
    idx = np.arange(nz * nr).reshape(nz, nr)
    rows, cols, vals = [], [], []
    # radial faces between ring i and i+1
    g_r = 2 * math.pi * k * re[1:-1][None, :] * dz[:, None] / np.diff(rc)[None, :]
    a, b = idx[:, :-1].ravel(), idx[:, 1:].ravel()
    rows += [a, b]
    cols += [b, a]
    vals += [-g_r.ravel(), -g_r.ravel()]
    diag = np.zeros((nz, nr))
    diag[:, :-1] += g_r
    diag[:, 1:] += g_r
    # axial faces between layer j and j+1
    ring = math.pi * np.diff(re**2)
    g_z = k * ring[None, :] / (0.5 * (dz[:-1] + dz[1:]))[:, None]
    a, b = idx[:-1, :].ravel(), idx[1:, :].ravel()
    rows += [a, b]
    cols += [b, a]
    vals += [-g_z.ravel(), -g_z.ravel()]
    diag[:-1, :] += g_z
    diag[1:, :] += g_z
    # boundary: outer radius always at body temperature; the end faces if ends == "body"
    boundary = np.zeros((nz, nr))
    boundary[:, -1] += 2 * math.pi * k * re[-1] * dz / (re[-1] - rc[-1])
    if ends == "body":
        boundary[0, :] += k * ring / (0.5 * dz[0])
        boundary[-1, :] += k * ring / (0.5 * dz[-1])
    diag += boundary
    rows.append(idx.ravel())
    cols.append(idx.ravel())
    vals.append(diag.ravel())
    n = nz * nr
    L = sparse.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return L, boundary.ravel()


def _solver(matrix, shape: tuple[int, int]) -> Callable[[np.ndarray], np.ndarray]:
    """``solve(b) -> x`` with matrix @ x = b, for the constant SPD matrix of :func:`conduct` on ``shape``.

    Numbered layer by layer (cell j * nr + i) the neighbours of a cell are 1 and nr apart; ring by
    ring, 1 and nz apart: the shorter side is the half-bandwidth. Raises ``LinAlgError`` if the
    matrix is not positive definite (it always is: C/dt > 0 plus a conductance Laplacian).
    """
    from scipy.linalg import cholesky_banded  # heavy: imported where used
    from scipy.linalg.lapack import dpbtrs

    nz, nr = shape
    band = min(nz, nr)
    if band > BAND_MAX:
        from scipy.sparse.linalg import splu

        lu = splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
        return lu.solve
    order = None if nr <= nz else np.arange(nz * nr).reshape(nz, nr).T.ravel()
    a = matrix.tocsr() if order is None else matrix.tocsr()[order][:, order]
    upper = np.zeros((band + 1, nz * nr))  # LAPACK's upper band storage: upper[band + i - j, j] = a[i, j]
    for offset in range(band + 1):
        upper[band - offset, offset:] = a.diagonal(offset)
    factor = cholesky_banded(upper, lower=False, check_finite=False)

    if order is None:
        return lambda b: dpbtrs(factor, b)[0]
    back = np.argsort(order)
    return lambda b: dpbtrs(factor, b[order])[0][back]


def conduct(
    grid: Grid,
    t: np.ndarray,
    power: Callable[[int, float], np.ndarray],
    props: BoneThermal | None = None,
    ends: str = "body",
    probes: np.ndarray | None = None,
) -> ThermalResult:
    """Integrate the temperature over the times t with the heat input ``power``.

    Args:
        grid: The axisymmetric grid.
        t: (N,) times [s], t[0] = 0 and a constant step (one factorisation).
        power: ``power(k, t_k)`` -> (nz, nr) heat [W] put into every cell over step k
            (t[k-1] .. t[k], k = 1 .. N-1).
        props: Bone thermal properties (default :class:`BoneThermal`).
        ends: "body" (the end faces at body temperature) or "insulated".
        probes: (P, 2) integer (layer, ring) indices whose temperature history is recorded.

    Raises:
        InvalidValueError: Bad times, an unknown ``ends``, a power of another shape or not finite.
    """
    from scipy.sparse import diags  # heavy: imported where used

    props = props or BoneThermal()
    if ends not in ENDS:
        raise InvalidValueError("ends", ends, f"one of {', '.join(ENDS)}")
    tt = np.asarray(t, dtype=float)
    steps = np.diff(tt)
    if tt.ndim != 1 or tt.size < 2 or tt[0] != 0 or not np.all(steps > 0):
        raise InvalidValueError("t", "times", "increasing times from 0 [s]")
    dt = float(steps[0])
    if not np.allclose(steps, dt, rtol=1e-9, atol=0):
        raise InvalidValueError("t", "times", "a constant time step")
    cap = (props.density * props.specific_heat * grid.volume).ravel()
    L, boundary = _operator(grid, props, ends)
    shape = (grid.z.size, grid.r.size)
    cap_dt = cap / dt
    solve = _solver(diags(cap_dt) + L, shape)
    theta = np.zeros(cap.size)
    peak = np.zeros(cap.size)
    dose = np.zeros(cap.size)
    probe_idx = None if probes is None else np.ravel_multi_index(np.asarray(probes, int).T, shape)
    probe = np.zeros((tt.size, 0 if probe_idx is None else probe_idx.size))
    base = props.body_temperature_c
    heat_in = heat_lost = 0.0
    for k in range(1, tt.size):
        q = np.asarray(power(k, tt[k]), dtype=float)
        if q.shape != shape or not np.all(np.isfinite(q)):
            raise InvalidValueError("power", q.shape, f"a finite (nz, nr) = {shape} array of cell powers [W]")
        # the dose of step k uses the temperature held from its start (as cem43 does)
        dose += dt / 60.0 * dose_rate(base + theta)
        theta = solve(cap_dt * theta + q.ravel())
        np.maximum(peak, theta, out=peak)
        heat_in += dt * float(q.sum())
        heat_lost += dt * float(boundary @ theta)
        if probe_idx is not None:
            probe[k] = theta[probe_idx]
    probe += base
    return ThermalResult(
        grid,
        tt,
        (base + theta).reshape(shape),
        (base + peak).reshape(shape),
        dose.reshape(shape),
        probe,
        heat_in,
        float(cap @ theta),
        heat_lost,
    )


def line_source_rise(q_per_length: float, r, t, props: BoneThermal | None = None) -> np.ndarray:
    """Analytic temperature rise [K] of a continuous line source in an infinite medium.

    dT = q' / (4 pi k) E1(r^2 / (4 alpha t)) (Carslaw & Jaeger, Conduction of Heat in Solids,
    2nd ed., 1959, section 10.4), q' [W/m] switched on at t = 0.
    """
    from scipy.special import exp1  # heavy: imported where used

    props = props or BoneThermal()
    u = np.asarray(r, dtype=float) ** 2 / (4 * props.diffusivity * np.asarray(t, dtype=float))
    return q_per_length / (4 * math.pi * props.conductivity) * exp1(u)
