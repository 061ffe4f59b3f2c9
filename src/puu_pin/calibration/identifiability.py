"""Which deviations the measurements can tell apart: the SVD of the scaled identification Jacobian.

Columns are scaled to comparable units first (1 mm for lengths, 10 mrad for tilts: about 1 mm at
the end of a 100 mm lever), so singular values compare across kinds. A direction whose singular
value is below ``RTOL`` times the largest is a combination the measurements cannot see at all:
for instance a base height and the actuator zero of the same leg (both shift the slider along
its rail). Those combinations are reported, and left at zero, never fitted.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from puu_pin import kinematics
from puu_pin.accuracy import tip_jacobian
from puu_pin.design import ANGULAR, PARAMETER_NAMES, Design, Deviations

SCALE = np.array([1e-2 if n.split(".")[1] in ANGULAR else 1e-3 for n in PARAMETER_NAMES])
"""Scale of each parameter in the SVD [m or rad]."""

RTOL = 1e-7
"""Singular values below RTOL x the largest are unidentifiable (they are 0 to rounding; the
smallest identifiable ones are above 1e-4 at spread poses)."""

SHOWN = 0.05
"""Coefficients of a reported combination smaller than this are left out of its description."""


@dataclass(frozen=True)
class Identifiability:
    """The SVD of a scaled identification Jacobian.

    Attributes:
        singular_values: All 30, largest first (scaled units).
        rank: Number of identifiable directions.
        basis: (30, rank) orthonormal identifiable directions, scaled units.
        null: (30, 30 - rank) the directions the measurements cannot see, scaled units.
        identifiable: Names of the parameters that lie wholly in the identifiable space.
        combinations: One ``{name: coefficient}`` per unseen direction (scaled units; only the
            coefficients above :data:`SHOWN`).
    """

    singular_values: np.ndarray
    rank: int
    basis: np.ndarray
    null: np.ndarray
    identifiable: tuple[str, ...]
    combinations: tuple[dict[str, float], ...]


def stack_rows(jacobian: np.ndarray, with_axis: bool, axis_weight: float) -> np.ndarray:
    """(rows, 30) scaled stacked Jacobian: tip rows, and the axis rows times ``axis_weight`` [m]."""
    J = (
        jacobian[:, :3, :]
        if not with_axis
        else np.concatenate([jacobian[:, :3, :], axis_weight * jacobian[:, 3:, :]], axis=1)
    )
    return J.reshape(-1, jacobian.shape[-1]) * SCALE


def analyse(rows: np.ndarray) -> Identifiability:
    """The identifiability of a scaled stacked Jacobian (rows, 30)."""
    # A tall Jacobian's thin SVD already has every right singular vector: the full one only adds
    # a (rows, rows) U that is never used (20x the time at 900 rows). A wide one needs the full
    # V for its null space.
    _, s, vt = np.linalg.svd(rows, full_matrices=rows.shape[0] < rows.shape[1])
    sv = np.zeros(vt.shape[0])
    sv[: s.size] = s
    rank = int(np.sum(sv > RTOL * sv[0]))
    basis, null = vt[:rank].T, vt[rank:].T
    seen = np.linalg.norm(null, axis=1) < 1e-6
    names = tuple(n for n, ok in zip(PARAMETER_NAMES, seen, strict=True) if ok)
    combos = tuple(
        {PARAMETER_NAMES[k]: round(float(v[k]), 3) for k in np.argsort(-np.abs(v)) if abs(v[k]) > SHOWN}
        for v in _readable(null).T
    )
    return Identifiability(sv, rank, basis, null, names, combos)


def _readable(null: np.ndarray) -> np.ndarray:
    """The same unseen space in a readable basis: reduced row echelon form of its transpose.

    Each combination then has coefficient 1 on one parameter (chosen by column pivoting) that no
    other combination uses, e.g. ``leg_1.base.z + leg_1.zero``.
    """
    if null.shape[1] == 0:
        return null
    m = null.T.copy()  # (k, 30)
    row = 0
    for col in range(m.shape[1]):
        if row == m.shape[0]:
            break
        pivot = row + int(np.argmax(np.abs(m[row:, col])))
        if abs(m[pivot, col]) < 1e-6:
            continue
        m[[row, pivot]] = m[[pivot, row]]
        m[row] /= m[row, col]
        others = np.arange(m.shape[0]) != row
        m[others] -= np.outer(m[others, col], m[row])
        row += 1
    return m.T


@lru_cache(maxsize=16)
def generic_rank(design: Design, with_axis: bool) -> int:
    """The identifiable rank at spread poses (what enough poses can reach), for the pose count check."""
    rng = np.random.default_rng(0)
    d = rng.uniform(-0.5, 0.5, (200, 3)) * design.stroke
    pose = kinematics.fk(design, d, on_failure="nan")
    d = d[np.asarray(pose.mask)][:40]
    J = tip_jacobian(design, Deviations(), d)
    return analyse(stack_rows(J, with_axis, design.drill_offset)).rank
