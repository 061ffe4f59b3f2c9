"""Measurement poses for calibration: greedy, to make the weakest identifiable direction strong.

Candidates are random reachable readings over the stroke. The identifiable directions come from
all candidates together; poses are then added one at a time, each the candidate that most
raises the smallest eigenvalue of the information matrix in those directions (the smallest
singular value of the identification Jacobian, squared). Until that matrix has full rank the
choice maximises its log-determinant instead, so the first poses already spread.
"""

from __future__ import annotations

import numpy as np

from puu_pin import kinematics
from puu_pin.accuracy import tip_jacobian
from puu_pin.calibration.identifiability import analyse, stack_rows
from puu_pin.design import Deviations
from puu_pin.exceptions import AccuracyError


def plan_calibration_poses(
    robot, n: int, candidates: int = 300, span: float = 0.8, with_axis: bool = False, seed: int = 0
) -> np.ndarray:
    """N actuator readings (n, 3) [m] for calibration measurements.

    Args:
        robot: A :class:`~puu_pin.Robot`.
        n: Number of poses (at least 1, at most ``candidates``).
        candidates: Random candidates to choose from.
        span: Candidates within +-span x stroke on each actuator.
        with_axis: Plan for tip and axis measurements (else tip only).
        seed: Of the candidates.

    Raises:
        AccuracyError: n not a positive integer, or more than the reachable candidates.
    """
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1:
        raise AccuracyError("n", n, "a positive integer number of poses")
    design = robot.design
    rng = np.random.default_rng(seed)
    d = rng.uniform(-span, span, (3 * candidates, 3)) * design.stroke
    pose = kinematics.fk(design, d, on_failure="nan")
    d = d[np.asarray(pose.mask)][:candidates]
    if n > len(d):
        raise AccuracyError("n", n, f"at most {len(d)} poses (the reachable candidates)")
    rows = 6 if with_axis else 3
    J = stack_rows(tip_jacobian(design, Deviations(), d), with_axis, design.drill_offset)
    basis = analyse(J).basis
    A = (J @ basis).reshape(len(d), rows, basis.shape[1])  # per candidate, in the seen directions
    info_c = np.swapaxes(A, 1, 2) @ A  # (C, r, r)
    r = basis.shape[1]
    eps = 1e-9 * np.trace(info_c.sum(0)) / r
    M = np.zeros((r, r))
    chosen: list[int] = []
    free = np.ones(len(d), dtype=bool)
    for _ in range(n):
        trial = M + info_c
        eig = np.linalg.eigvalsh(trial)
        full = np.linalg.eigvalsh(M)[0] > eps
        score = eig[:, 0] if full else np.log(eig + eps).sum(axis=1)
        score[~free] = -np.inf
        k = int(np.argmax(score))
        chosen.append(k)
        free[k] = False
        M = M + info_c[k]
    return d[chosen]
