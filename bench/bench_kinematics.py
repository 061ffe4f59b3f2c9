"""Kinematics benchmarks: batch IK, feasibility, batch FK, single-pose ik/fk/configuration.

Prints rates and ratios against baselines measured in the same run:
- batch IK against a straightforward numpy version with einsum over (N, 3, 3) rotations (target:
  the checked solve >= 10x and >= 15 M poses/s), and against the numpy route it replaced;
- ``kinematics.feasible`` (the tilt search's yes/no) against its numpy reference;
- batch FK against Newton on the full 15-DOF Pinocchio closure, pose by pose;
- one-pose ``Robot.fk`` and ``Robot.configuration`` against ``pin.rnea`` on the 15-DOF tree
  (targets of issue 22: <= 2x and <= 4x);
- the first-call cost of the compiled kernels (numba), cold (empty cache) and cached, each in a
  fresh process (``--no-compile`` skips it).

Run: python bench/bench_kinematics.py   (one core: OMP/OPENBLAS threads are set to 1)
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import puu_pin
from puu_pin.kinematics import feasibility
from puu_pin.kinematics import inverse as ik_module
from puu_pin.kinematics.inverse import COS, SIN

FIRST_CALLS = """
import time
import numpy as np
import puu_pin
import puu_pin.dynamics  # scipy and the rest of the layer: not part of the figure
robot = puu_pin.load()
start = time.perf_counter()
import numba  # noqa: E402,F401
numba_import = time.perf_counter() - start
robot.ik(alpha=np.zeros(5), beta=np.zeros(5), z=np.full(5, 0.07))
puu_pin.kinematics.feasible(robot.design, np.zeros(5), np.zeros(5), np.full(5, 0.07))
robot.configuration(np.zeros(3))
robot.inverse_dynamics(np.zeros(3), np.zeros(3), np.zeros(3))
print(numba_import, time.perf_counter() - start - numba_import)
"""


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
    t_numpy = best(lambda: ik_module.solve_flat_reference(design, alpha, beta, z, True, False), repeat=3)
    d_fast = ik_module.solve(design, check_limits=False, alpha=alpha, beta=beta, z=z).d
    agree = np.max(np.abs(d_fast - einsum_ik(design, alpha, beta, z)))
    print(f"batch IK, 1e6 poses, reach check only : {n / t_fast / 1e6:6.2f} M poses/s")
    print(f"batch IK, 1e6 poses, stroke + U limits: {n / t_checked / 1e6:6.2f} M poses/s (target >= 15)")
    print(f"numpy route it replaced (same checks) : {n / t_numpy / 1e6:6.2f} M poses/s")
    print(f"einsum baseline (same run)            : {n / t_base / 1e6:6.2f} M poses/s")
    print(
        f"ratio fast / einsum: {t_base / t_fast:5.1f}x ; checked / einsum: {t_base / t_checked:5.1f}x "
        f"(target >= 10x); checked / numpy route: {t_numpy / t_checked:4.1f}x "
        f"(max |d difference| to einsum {agree:.1e} m)"
    )
    k = 120  # a tilt-search call: a few dozen to a hundred poses
    ca, cb, cz = alpha[:k], beta[:k], z[:k]
    t_feas = best(lambda: feasibility.feasible(design, ca, cb, cz), repeat=7, number=2000)
    t_feas_ref = best(lambda: feasibility.feasible_reference(design, ca, cb, cz), repeat=7, number=500)
    t_feas_big = best(lambda: feasibility.feasible(design, alpha, beta, z))
    t_feas_big_ref = best(lambda: feasibility.feasible_reference(design, alpha, beta, z), repeat=3)
    print(
        f"feasible, {k} poses a call             : {t_feas * 1e6:6.1f} us (numpy reference "
        f"{t_feas_ref * 1e6:.1f} us, {t_feas_ref / t_feas:.1f}x)"
    )
    print(
        f"feasible, 1e6 poses                   : {n / t_feas_big / 1e6:6.2f} M poses/s (numpy reference "
        f"{n / t_feas_big_ref / 1e6:.2f} M/s, {t_feas_big_ref / t_feas_big:.1f}x)"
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
    q1 = robot.configuration(d1)
    data = robot.model.createData()
    v1 = np.linspace(-0.1, 0.1, robot.model.nv)
    t_rnea = best(lambda: pin.rnea(robot.model, data, q1, v1, v1), repeat=7, number=20000)
    t_ik1 = best(lambda: robot.ik(**c), repeat=7, number=2000)
    t_cfg = best(lambda: robot.configuration(d1), repeat=7, number=2000)
    t_fk1 = best(lambda: robot.fk(d1), repeat=7, number=2000)
    print(f"pin.rnea (15-DOF tree, same run)      : {t_rnea * 1e6:7.2f} us")
    print(f"scalar ik            : {t_ik1 * 1e6:7.2f} us")
    print(f"scalar fk            : {t_fk1 * 1e6:7.2f} us = {t_fk1 / t_rnea:5.2f}x rnea (target <= 2x)")
    d_list, d_tuple = [float(v) for v in d1], tuple(float(v) for v in d1)
    t_list = best(lambda: robot.fk(d_list), repeat=7, number=2000)
    t_tuple = best(lambda: robot.fk(d_tuple), repeat=7, number=2000)
    print(
        f"scalar fk of a list  : {t_list * 1e6:7.2f} us = {t_list / t_fk1:5.2f}x the array's; "
        f"of a tuple {t_tuple * 1e6:.2f} us = {t_tuple / t_fk1:.2f}x (target within 1.5x)"
    )
    print(
        f"scalar configuration : {t_cfg * 1e6:7.2f} us = {t_cfg / t_rnea:5.2f}x rnea (target <= 4x; "
        "FK + passive angles + closure check)"
    )
    if "--no-compile" not in sys.argv:
        first_call_cost()


def first_call_cost() -> None:
    """Seconds of the first calls of every compiled path, in fresh processes: empty cache, then cached."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        runs = [
            [
                float(x)
                for x in subprocess.run(
                    [sys.executable, "-c", FIRST_CALLS], env=env, capture_output=True, text=True, check=True
                ).stdout.split()
            ]
            for _ in range(2)
        ]
    print(
        f"first call of the compiled kernels (IK, feasible, FK/configuration, one-sample ID), fresh "
        f"process: import numba {runs[1][0]:.2f} s, then cold {runs[0][1]:.2f} s (compiling) or cached "
        f"{runs[1][1]:.2f} s (loading the cache)"
    )


if __name__ == "__main__":
    main()
