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
        full = np.linalg.eigvalsh(M)[0] > eps
        k = _best_smallest_eigenvalue(M, A, info_c, free) if full else _best_log_det(M, info_c, free, eps)
        chosen.append(k)
        free[k] = False
        M = M + info_c[k]
    return d[chosen]


def _best_log_det(M: np.ndarray, info_c: np.ndarray, free: np.ndarray, eps: float) -> int:
    """The free candidate whose information most raises log det(M + info + eps) (first of equals)."""
    score = np.log(np.linalg.eigvalsh(M + info_c) + eps).sum(axis=1)
    score[~free] = -np.inf
    return int(np.argmax(score))


def _best_smallest_eigenvalue(M: np.ndarray, A: np.ndarray, info_c: np.ndarray, free: np.ndarray) -> int:
    """The free candidate k with the largest smallest eigenvalue of M + A_k^T A_k (first of equals).

    The same choice as decomposing every candidate's matrix, for a fraction of the cost: with
    (lam_j, v_j) the eigenpairs of M, each v_j bounds the smallest eigenvalue from above,
    lam_min(M + A_k^T A_k) <= lam_j + |A_k v_j|^2 (Rayleigh), so only the candidates whose bound
    reaches the best exact score found so far are decomposed, highest bound first. The bound is
    raised by a margin far above eigvalsh's rounding so that rounding cannot prune the winner; the
    scores compared are eigvalsh's, bit for bit those of the full batch.
    """
    lam, vectors = np.linalg.eigh(M)
    bound = (lam + (np.abs(A @ vectors) ** 2).sum(axis=1)).min(axis=1)
    bound += 1e-9 * (abs(lam[-1]) + np.einsum("kii->k", info_c))
    order = np.flatnonzero(free)[np.argsort(-bound[free], kind="stable")]
    best_score, best = -np.inf, -1
    batch = 8
    for start in range(0, len(order), batch):
        ks = order[start : start + batch]
        if bound[ks[0]] < best_score:
            break
        scores = np.linalg.eigvalsh(M + info_c[ks])[:, 0]
        for k, score in zip(ks, scores, strict=True):
            if score > best_score or (score == best_score and k < best):
                best_score, best = score, int(k)
    return best
