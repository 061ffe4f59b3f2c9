"""Kinematics benchmarks: batch IK, batch FK, single-pose ik/configuration.

Prints rates and ratios against baselines measured in the same run:
- batch IK against a straightforward numpy version with einsum over (N, 3, 3) rotations;
- batch FK against Newton on the full 15-DOF Pinocchio closure, pose by pose.

Run: python bench/bench_kinematics.py   (one core: OMP/OPENBLAS threads are set to 1)
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import puu_pin
from puu_pin.kinematics import inverse as ik_module
from puu_pin.kinematics.inverse import COS, SIN


def best(fn, repeat=5, number=1):
    """Seconds per call: the best of ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(fn, repeat=repeat, number=number)) / number


def einsum_ik(design, alpha, beta, z):
    """Baseline: build (N, 3, 3) rotations, solve the parasitic motion, einsum the joints."""
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    gamma = np.arctan2(-sa * sb, ca + cb)
    cg, sg = np.cos(gamma), np.sin(gamma)
    n = alpha.size
    Rx = np.zeros((n, 3, 3))
    Rx[:, 0, 0] = 1
    Rx[:, 1, 1], Rx[:, 1, 2], Rx[:, 2, 1], Rx[:, 2, 2] = ca, -sa, sa, ca
    Ry = np.zeros((n, 3, 3))
    Ry[:, 1, 1] = 1
    Ry[:, 0, 0], Ry[:, 0, 2], Ry[:, 2, 0], Ry[:, 2, 2] = cb, sb, -sb, cb
    Rz = np.zeros((n, 3, 3))
    Rz[:, 2, 2] = 1
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1] = cg, -sg, sg, cg
    R = np.einsum("nij,njk,nkl->nil", Rx, Ry, Rz)
    p = np.stack([0.5 * design.r * (R[:, 0, 0] - R[:, 1, 1]), -design.r * R[:, 0, 1], z], -1)
    u = np.stack([COS[:, 0], SIN[:, 0], np.zeros(3)], -1)
    a = p[:, None, :] + design.r * np.einsum("nij,lj->nli", R, u)
    b = design.R * u
    horizontal = a[..., :2] - b[None, :, :2]
    rise = np.sqrt(design.leg_length**2 - np.einsum("nli,nli->nl", horizontal, horizontal))
    return a[..., 2] - rise


def main() -> None:
    robot = puu_pin.load()
    design = robot.design
    rng = np.random.default_rng(0)
    n = 1_000_000
    alpha, beta = rng.uniform(-0.35, 0.35, n), rng.uniform(-0.35, 0.35, n)
    z = design.home_height + rng.uniform(-0.02, 0.02, n)

    t_fast = best(lambda: ik_module.solve(design, check_limits=False, alpha=alpha, beta=beta, z=z))
    t_checked = best(lambda: ik_module.solve(design, alpha=alpha, beta=beta, z=z))
    t_base = best(lambda: einsum_ik(design, alpha, beta, z), repeat=3)
    d_fast = ik_module.solve(design, check_limits=False, alpha=alpha, beta=beta, z=z).d
    agree = np.max(np.abs(d_fast - einsum_ik(design, alpha, beta, z)))
    print(f"batch IK, 1e6 poses, reach check only : {n / t_fast / 1e6:6.2f} M poses/s")
    print(f"batch IK, 1e6 poses, stroke + U limits: {n / t_checked / 1e6:6.2f} M poses/s")
    print(f"einsum baseline (same run)            : {n / t_base / 1e6:6.2f} M poses/s")
    print(
        f"ratio fast / einsum: {t_base / t_fast:5.1f}x ; checked / einsum: {t_base / t_checked:5.1f}x "
        f"(max |d difference| {agree:.1e} m)"
    )

    m = 100_000
    d = robot.ik(alpha=alpha[:m], beta=beta[:m], z=z[:m], check_limits=False)
    t_fk = best(lambda: robot.fk(d, on_failure="nan"), repeat=3)
    from reference import closure_newton_fk

    k = 100
    t_ref = best(lambda: [closure_newton_fk(robot.mechanism, d[i]) for i in range(k)], repeat=1) / k
    print(f"batch FK, 1e5 poses                   : {m / t_fk / 1e3:8.1f} k poses/s")
    print(
        f"full-closure Newton (Pinocchio) per pose: {1 / t_ref / 1e3:8.2f} k poses/s; "
        f"ratio {t_ref / (t_fk / m):6.0f}x"
    )

    c = dict(alpha=0.2, beta=0.1, z=0.07)
    d1 = robot.ik(**c)
    t_ik1 = best(lambda: robot.ik(**c), repeat=7, number=2000)
    t_cfg = best(lambda: robot.configuration(d1), repeat=7, number=500)
    t_fk1 = best(lambda: robot.fk(d1), repeat=7, number=500)
    print(f"scalar ik            : {t_ik1 * 1e6:7.1f} us")
    print(f"scalar fk            : {t_fk1 * 1e6:7.1f} us")
    print(f"scalar configuration : {t_cfg * 1e6:7.1f} us (FK + passive angles + closure check)")


if __name__ == "__main__":
    main()
