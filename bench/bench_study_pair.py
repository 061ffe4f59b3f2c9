"""The full study's wall and CPU time, two source trees alternated in the same minutes.

Run: ``python bench/bench_study_pair.py BEFORE_TREE AFTER_TREE [--runs 3] [--warmup 1] [--quick]``

Each run is ``python -m puu_pin.cli.main study --no-progress --out TMP`` in a child process with
``PYTHONPATH=TREE/src`` (so any checkout of the repository can be the baseline: ``git worktree
add --detach ../before REV``), the two trees taking turns, after ``--warmup`` untimed runs of
each (numba's cache and the grid cache filled). Printed: each run's wall and CPU seconds (user +
system of the study and of every process it waited for: the lane, the figure process, the
meshcat server), then the medians, the ranges and after / before. On a shared machine only the
ratio of runs taken in turn means anything; say the load (``uptime``) with the figures.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed_study(tree: Path, quick: bool) -> tuple[float, float]:
    """(wall, CPU) seconds of one study run from ``tree``'s sources."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    args = [sys.executable, "-m", "puu_pin.cli.main", "study", "--no-progress"]
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run(
            [*args, "--out", out, *(["--quick"] if quick else [])],
            check=True,
            stdout=subprocess.DEVNULL,
            env=env,
            cwd=tree,
        )
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _tree(text: str) -> Path:
    path = Path(text).resolve()
    if not (path / "src" / "puu_pin" / "__init__.py").is_file():
        raise argparse.ArgumentTypeError(f"{text!r} is not a puu_pin source tree (no src/puu_pin/)")
    return path


def _count(text: str) -> int:
    value = int(text)
    if not 0 <= value <= 50:
        raise argparse.ArgumentTypeError(f"{value} is not a count from 0 to 50")
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("before", type=_tree, help="the baseline's source tree")
    parser.add_argument("after", type=_tree, help="the source tree compared with it")
    parser.add_argument("--runs", type=_count, default=3, help="timed runs of each tree (default 3)")
    parser.add_argument("--warmup", type=_count, default=1, help="untimed runs of each first (default 1)")
    parser.add_argument("--quick", action="store_true", help="time `study --quick`")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    trees = {"before": args.before, "after": args.after}
    for _ in range(args.warmup):
        for tree in trees.values():
            timed_study(tree, args.quick)
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in trees}
    for k in range(args.runs):
        for name, tree in trees.items():
            wall, cpu = timed_study(tree, args.quick)
            times[name].append((wall, cpu))
            print(f"run {k + 1} {name:6s} {wall:7.2f} s wall {cpu:7.2f} s CPU", flush=True)
    medians = {}
    for name, rows in times.items():
        walls, cpus = [w for w, _ in rows], [c for _, c in rows]
        medians[name] = (statistics.median(walls), statistics.median(cpus))
        print(
            f"{name:6s} median {medians[name][0]:6.2f} s wall ({min(walls):.2f}-{max(walls):.2f}), "
            f"{medians[name][1]:6.2f} s CPU ({min(cpus):.2f}-{max(cpus):.2f})"
        )
    (wb, cb), (wa, ca) = medians["before"], medians["after"]
    print(f"after / before: {wa / wb:.3f} wall, {ca / cb:.3f} CPU")


if __name__ == "__main__":
    main()
