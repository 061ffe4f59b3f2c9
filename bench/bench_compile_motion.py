"""First-compile cost of the one-pose inverse dynamics kernel (kinematics/compiled_motion.py).

Each run is a fresh process with a fresh, empty ``NUMBA_CACHE_DIR`` (``mktemp -d``): it loads
the robot, optionally compiles the FK kernel ``solve_pose`` first (with the argument types
``leg_motion`` calls it with), then times the first ``Robot.inverse_dynamics(d, d_dot, d_ddot)``
(process CPU time) and, through numba's event API (``numba.core.event``, kind
``numba:compile``), each function's compile (CPU seconds of the thread, with the functions it
calls nested inside). Runs alternate between the trees given (a read-only worktree of main and
this one, say), so a ratio compares runs under the same load.

Run: python bench/bench_compile_motion.py TREE [TREE ...] [--runs 2] [--no-fk-first]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

CHILD = r"""
import json, sys, time
import numpy as np
import puu_pin
from numba.core import event

fk_first = sys.argv[1] == "1"
robot = puu_pin.load()
if fk_first:
    from puu_pin.kinematics import compiled_pose_kernel
    kernel, p, tol, iterations, angle_step = compiled_pose_kernel(robot.mechanism.design)
    W = np.zeros(200)
    kernel(p, np.zeros(3), np.asarray(robot.mechanism.leg_q, dtype=np.int64).reshape(3, 5).copy(),
           W[0:6], W[10:25], tol, int(iterations), angle_step)


class Timer(event.Listener):
    # CPU seconds of each compile, with and without the compiles nested inside it

    def __init__(self):
        self.stack, self.done = [], []

    def on_start(self, ev):
        self.stack.append([time.thread_time(), 0.0])

    def on_end(self, ev):
        t0, nested = self.stack.pop()
        t = time.thread_time() - t0
        if self.stack:
            self.stack[-1][1] += t
        self.done.append((ev.data["dispatcher"].py_func.__qualname__, t, t - nested))


timer = Timer()
d = np.array([0.01, -0.005, 0.003]); v = np.array([0.02, -0.01, 0.03]); a = np.array([0.5, -0.2, 0.1])
with event.install_listener("numba:compile", timer):
    c0 = time.process_time()
    robot.inverse_dynamics(d, v, a)
    first = time.process_time() - c0
c0 = time.perf_counter()
for _ in range(1000):
    robot.inverse_dynamics(d, v, a)
print(json.dumps({"first": first, "warm_us": (time.perf_counter() - c0) * 1e3, "parts": timer.done}))
"""


def run(tree: str, fk_first: bool) -> dict:
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=os.path.join(tree, "src"))
        out = subprocess.run(
            [sys.executable, "-c", CHILD, "1" if fk_first else "0"],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trees", nargs="+")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--no-fk-first", action="store_true", help="do not compile solve_pose first")
    args = ap.parse_args()
    fk_first = not args.no_fk_first
    print(f"load {os.getloadavg()[0]:.1f}; FK kernel compiled first: {fk_first}")
    for i in range(args.runs):
        for tree in args.trees:
            r = run(tree, fk_first)
            parts = ", ".join(f"{name} {t:.2f} ({own:.2f})" for name, t, own in r["parts"])
            print(f"  run {i + 1} {tree}: first call {r['first']:.2f} s CPU (warm {r['warm_us']:.1f} us)")
            print(f"      compiles, CPU s (without nested compiles): {parts}")


if __name__ == "__main__":
    main()
