"""The study with its second lane (report/lane.py) against serial, alternately, in one run.

Run: ``python bench/bench_study_lane.py [--repeats 2] [--quick] [--figures-off] [--base-src DIR]``

Each run is a fresh ``puu-pin study`` (``--quick``: the quick one) in a child process (imports
included), alternating the lane off (``PUU_PIN_STUDY_LANE=0``) and on. With ``--base-src``, the
baseline is another tree's ``src`` instead (e.g. a worktree of main), still alternating. With
``--figures-off``, both draw their figures in the study's process (``PUU_PIN_FIGURE_PROCESS=0``).
Printed: each run's wall time and the load, then the median ratio new/baseline.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")


def run(src: str, lane: bool, figures: bool, quick: bool, out: str) -> tuple[float, float]:
    """One study in a child process; its wall time and the CPU time of its process tree [s]."""
    env = dict(
        os.environ,
        PYTHONPATH=src,
        PUU_PIN_STUDY_LANE="1" if lane else "0",
        PUU_PIN_FIGURE_PROCESS="1" if figures else "0",
    )
    args = ["study", "--no-progress", "--out", out, *(["--quick"] if quick else [])]
    start, before = time.perf_counter(), os.times()
    subprocess.run(
        [sys.executable, "-m", "puu_pin.cli.main", *args], env=env, capture_output=True, check=True
    )
    after = os.times()  # the study and every process it waited for (lane, figures, server)
    cpu = after.children_user + after.children_system - before.children_user - before.children_system
    return time.perf_counter() - start, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="the quick study instead of the default")
    parser.add_argument("--figures-off", action="store_true", help="PUU_PIN_FIGURE_PROCESS=0 for both")
    parser.add_argument("--base-src", help="the baseline's src folder (default: this tree, lane off)")
    args = parser.parse_args()
    base_src = args.base_src or SRC
    ratios, cpu_ratios = [], []
    with tempfile.TemporaryDirectory() as folder:
        for k in range(args.repeats):
            base, base_cpu = run(
                base_src, False, not args.figures_off, args.quick, os.path.join(folder, f"{k}-b")
            )
            load_base = os.getloadavg()[0]
            new, new_cpu = run(SRC, True, not args.figures_off, args.quick, os.path.join(folder, f"{k}-n"))
            ratios.append(new / base)
            cpu_ratios.append(new_cpu / base_cpu)
            print(
                f"pair {k}: baseline {base:5.2f} s wall, {base_cpu:5.2f} s CPU (load {load_base:.1f}); "
                f"lane {new:5.2f} s wall, {new_cpu:5.2f} s CPU (load {os.getloadavg()[0]:.1f}); "
                f"ratio {new / base:.3f} wall, {new_cpu / base_cpu:.3f} CPU",
                flush=True,
            )
    print(
        f"median ratio lane / baseline: {statistics.median(ratios):.3f} wall, "
        f"{statistics.median(cpu_ratios):.3f} CPU, over {len(ratios)} pairs"
    )


if __name__ == "__main__":
    main()
