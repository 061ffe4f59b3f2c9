"""The study with its figures drawn by the figure process against drawn in the study's process.

Run: ``python bench/bench_figures.py [--repeats 2] [--full]``

Each run is a fresh ``puu-pin study --quick`` (``--full``: the default study) in a child
process, alternating the figure process on and off (``PUU_PIN_FIGURE_PROCESS``). Printed per
run: the wall time, the study process's own CPU time (its critical path when a second core is
free) and its child processes' CPU time: the figure process and the scene section's meshcat
server (the server alone when the figure process is off). On a machine whose second core is busy
with other jobs, the wall time shows the sum rather than the longer of the two.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

CHILD = r"""
import json, os, sys, time
from puu_pin.cli.main import main
wall, cpu = time.perf_counter(), time.process_time()
status = main(sys.argv[1:])
cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
children = os.times().children_user + os.times().children_system  # ended and waited-for children
print(json.dumps({"status": status, "wall": wall, "study_cpu": cpu, "figure_cpu": children}))
"""


def run(full: bool, figure_process: bool, out: str) -> dict:
    """One study in a child process; its timings."""
    env = dict(os.environ, PUU_PIN_FIGURE_PROCESS="1" if figure_process else "0")
    args = ["study", "--no-progress", "--out", out, *([] if full else ["--quick"])]
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", CHILD, *args], env=env, capture_output=True, text=True, check=True
    )
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result["process_wall"] = time.perf_counter() - start
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--full", action="store_true", help="the default study instead of --quick")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        for k in range(args.repeats):
            for on in (True, False):
                r = run(args.full, on, os.path.join(folder, f"{k}-{on}"))
                print(
                    f"figure process {'on ' if on else 'off'}: wall {r['process_wall']:5.2f} s "
                    f"(study {r['wall']:5.2f} s after its imports), "
                    f"study process CPU {r['study_cpu']:5.2f} s, "
                    f"child processes CPU {r['figure_cpu']:5.2f} s, load {os.getloadavg()[0]:.1f}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
