"""The calibration's fast routes against the routes they replace (kept here as the reference).

- :func:`puu_pin.calibration.plan_calibration_poses` decomposes only the candidates whose
  Rayleigh bound can still win; the reference decomposes every candidate at every step.
- :func:`puu_pin.calibration.analyse` takes the thin SVD of a tall Jacobian; the reference the
  full one (a (rows, rows) U that nothing uses).
"""

import numpy as np
import pytest

from puu_pin import kinematics
from puu_pin.accuracy import tip_jacobian
from puu_pin.calibration import analyse, plan_calibration_poses
from puu_pin.calibration.identifiability import RTOL, stack_rows
from puu_pin.design import Deviations


def _reference_poses(robot, n, candidates=300, span=0.8, with_axis=False, seed=0):
    """plan_calibration_poses as it was: every candidate's eigenvalues at every step."""
    design = robot.design
    rng = np.random.default_rng(seed)
    d = rng.uniform(-span, span, (3 * candidates, 3)) * design.stroke
    pose = kinematics.fk(design, d, on_failure="nan")
    d = d[np.asarray(pose.mask)][:candidates]
    rows = 6 if with_axis else 3
    J = stack_rows(tip_jacobian(design, Deviations(), d), with_axis, design.drill_offset)
    _, s, vt = np.linalg.svd(J, full_matrices=True)
    basis = vt[: int(np.sum(s > RTOL * s[0]))].T
    A = (J @ basis).reshape(len(d), rows, basis.shape[1])
    info_c = np.swapaxes(A, 1, 2) @ A
    r = basis.shape[1]
    eps = 1e-9 * np.trace(info_c.sum(0)) / r
    M = np.zeros((r, r))
    chosen = []
    free = np.ones(len(d), dtype=bool)
    for _ in range(n):
        eig = np.linalg.eigvalsh(M + info_c)
        full = np.linalg.eigvalsh(M)[0] > eps
        score = eig[:, 0] if full else np.log(eig + eps).sum(axis=1)
        score[~free] = -np.inf
        k = int(np.argmax(score))
        chosen.append(k)
        free[k] = False
        M = M + info_c[k]
    return d[chosen]


@pytest.mark.parametrize(
    ("n", "candidates", "with_axis", "seed"),
    [(60, 300, False, 0), (40, 300, True, 0), (25, 120, False, 3), (12, 60, True, 7)],
)
def test_planned_poses_are_those_of_the_full_search(robot, n, candidates, with_axis, seed):
    fast = plan_calibration_poses(robot, n, candidates=candidates, with_axis=with_axis, seed=seed)
    slow = _reference_poses(robot, n, candidates=candidates, with_axis=with_axis, seed=seed)
    assert np.array_equal(fast, slow)


@pytest.mark.parametrize("count", [60, 12, 5])
def test_thin_svd_identifiability_equals_the_full_one(robot, count):
    rng = np.random.default_rng(count)
    d = rng.uniform(-0.5, 0.5, (count, 3)) * robot.design.stroke
    d = d[np.asarray(robot.fk(d, on_failure="nan").mask)]
    rows = stack_rows(tip_jacobian(robot.design, Deviations(), d), True, robot.design.drill_offset)
    fast = analyse(rows)
    _, s, vt = np.linalg.svd(rows, full_matrices=True)
    sv = np.zeros(vt.shape[0])
    sv[: s.size] = s
    rank = int(np.sum(sv > RTOL * sv[0]))
    assert fast.rank == rank
    # same singular values; the same identifiable space (a basis is only defined up to signs)
    assert np.allclose(fast.singular_values, sv, rtol=1e-12, atol=1e-14 * sv[0])
    assert np.allclose(np.abs(fast.basis.T @ vt[:rank].T), np.eye(rank), atol=1e-9)
    assert fast.null.shape == (30, 30 - rank)
    assert np.abs(fast.null.T @ vt[:rank].T).max() < 1e-9
