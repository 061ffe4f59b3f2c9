"""Study benchmarks: the tilt-range search against its reference, and the study's wall time.

Run: ``.venv/bin/python bench/bench_study.py [--designs 5] [--study] [--cold-start REPEATS]
[--compile-table]``

- tilt search: :func:`puu_pin.kinematics.max_tilt` (both U-joint assumptions) on a few designs, with
  the fast path (outward scan, reasons-free :func:`puu_pin.kinematics.feasible`) and with the
  reference measured in the same run: the full -179..179 deg scan at every height and
  ``solve(...).ok`` (failure reasons and all) for every scan and bisection call. The
  results are checked equal, bit for bit.
- with ``--study``: ``puu-pin study --quick`` and ``puu-pin study`` in a subprocess (wall and
  CPU seconds; imports included), each twice: first with an empty grid cache (the bone's
  distance grid built, as on a machine's first run), then with the grid that run left on disk
  (``PUU_PIN_CACHE_DIR``; see ``puu_pin.collision.grid_cache``).
- with ``--paper-studies``: the study's ``sweeps`` section (``report.sections.paper_studies``),
  quick and full, in this process, against the same designs' :func:`puu_pin.paper.max_tilt`
  called directly (the route tests/test_sweep_report.py checks it against), measured in the
  same run: seconds of each and their ratio (the sweep's overhead, plots and files included).

- with ``--cold-start N`` (only that): ``puu-pin study --quick`` twice in a fresh environment (a
  new numba cache, ``NUMBA_CACHE_DIR``, and a new grid cache), the first against the second, N
  times; also the study process's own CPU seconds and how long it waited for the compile-ahead
  process (``report/compile_ahead.py``).
- with ``--compile-table`` (only that): one fresh quick study with every numba compilation of
  each process timed (``bench/compile_probe/sitecustomize.py``): kernel, signatures, own and
  total CPU seconds, when first needed, cache hit or miss; the waits and grid builds.

One core per process (BLAS threads set to 1).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import resource  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from puu_pin import Design  # noqa: E402
from puu_pin.kinematics import solve, tilt_ranges  # noqa: E402


def reference_ok(design, axis, angle, z, model):
    """``solve(...).ok``: every failure classified, as the search first did."""
    if model != "exact":
        return tilt_ranges._feasible(design, axis, angle, z, model)[0]
    alpha, beta = tilt_ranges._alpha_beta(axis, angle)  # axis: a name, or per pose True for alpha
    return solve(design, check_limits=True, alpha=alpha, beta=beta, z=z).ok


def reference_first_failures(design, axis, grid, centre, z, model):
    """Every scan angle at every height, then the first failure each side of the centre."""
    angle, height = np.meshgrid(grid, z, indexing="xy")
    lanes = axis if isinstance(axis, str) else np.repeat(axis, grid.size)  # per height -> per pose
    ok = reference_ok(design, lanes, angle.ravel(), height.ravel(), model).reshape(angle.shape)
    right, left = ok[:, centre:], ok[:, : centre + 1][:, ::-1]
    return tuple(np.where(s.all(axis=1), s.shape[1], np.argmin(s, axis=1)) for s in (right, left))


def tilts(designs):
    return [tilt_ranges.max_tilt(d, u) for d in designs for u in (False, True)]


def timed_tilts(designs, reference: bool):
    saved = tilt_ranges._ok, tilt_ranges._first_failures
    if reference:
        tilt_ranges._ok, tilt_ranges._first_failures = reference_ok, reference_first_failures
    try:
        start = time.perf_counter()
        values = tilts(designs)
        return time.perf_counter() - start, values
    finally:
        tilt_ranges._ok, tilt_ranges._first_failures = saved


def run_study(args: list[str], cache: str, **extra: str) -> tuple[float, float]:
    """Wall and CPU seconds of ``puu-pin study`` with ``args`` in a child process, grid cache ``cache``
    (``extra``: more environment variables)."""
    exe = Path(sys.executable).with_name("puu-pin")
    env = {**os.environ, "PUU_PIN_CACHE_DIR": cache, **extra}
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run(
            [str(exe), "study", "--no-progress", "--out", out, *args],
            check=True,
            stdout=subprocess.DEVNULL,
            env=env,
        )
        wall = time.perf_counter() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def cold_start(repeats: int) -> None:
    """The first ``puu-pin study --quick`` of a fresh environment against the second.

    Wall seconds (the target), and the study process's own CPU seconds with the seconds it
    waited for the compile-ahead process (``bench/compile_probe``): on a VM shared with other
    jobs the wall ratio swings by 2x from minute to minute, the CPU of the study process less.
    """
    for r in range(repeats):
        with tempfile.TemporaryDirectory() as numba_cache, tempfile.TemporaryDirectory() as cache:
            first, first_study = _probed_study(cache, numba_cache)
            second, second_study = _probed_study(cache, numba_cache)
        waited = sum(w["wall"] for w in first_study["waits"])
        compiled = sum(c["own_cpu"] for c in first_study["records"] if c["cache"] == "miss")
        grids = sum(g["cpu"] for g in first_study["grids"])
        print(
            f"repeat {r + 1}: first (empty numba and grid caches) {first[0]:6.2f} s wall {first[1]:6.2f} s "
            f"CPU; second {second[0]:6.2f} s wall {second[1]:6.2f} s CPU; first / second "
            f"{first[0] / second[0]:.2f} (target <= 1.3); the study process alone "
            f"{first_study['cpu']:5.2f} / {second_study['cpu']:5.2f} s CPU = "
            f"{first_study['cpu'] / second_study['cpu']:.2f}, it waited "
            f"{waited:4.2f} s for the compile-ahead process"
        )
        waits = ", ".join(
            f"{w['module'].rpartition('.')[2]} at {w['start']:.1f} s {w['wall']:.2f} s"
            + ("" if w["ready"] else " (then compiled here)")
            for w in first_study["waits"]
        )
        print(
            f"  first study process: compiled {compiled:4.2f} s CPU of kernels itself, built grids "
            f"{grids:4.2f} s CPU; waits: {waits or 'none'}"
        )


def _probed_study(cache: str, numba_cache: str) -> tuple[tuple[float, float], dict]:
    """``run_study --quick`` with the compile probe: (wall, CPU of all processes), the study's record."""
    probe = Path(__file__).with_name("compile_probe")
    with tempfile.TemporaryDirectory() as log:
        path = os.pathsep.join(p for p in (str(probe), os.environ.get("PYTHONPATH", "")) if p)
        seconds = run_study(
            ["--quick"], cache, NUMBA_CACHE_DIR=numba_cache, PYTHONPATH=path, PUU_PIN_COMPILE_LOG=log
        )
        runs = [json.loads(f.read_text()) for f in Path(log).glob("*.json")]
    (study,) = [r for r in runs if "study" in r["argv"]]
    return seconds, study


def compile_table() -> None:
    """Every numba compilation of one quick study in a fresh environment, and of its figure process.

    ``bench/compile_probe/sitecustomize.py`` (first on the children's ``PYTHONPATH``) times each
    ``Dispatcher.compile``; kernels called from a compiled kernel compile inside their caller, so
    the table gives each one's own seconds (without the kernels it calls) and its total.
    """
    probe = Path(__file__).with_name("compile_probe")
    with (
        tempfile.TemporaryDirectory() as numba_cache,
        tempfile.TemporaryDirectory() as cache,
        tempfile.TemporaryDirectory() as log,
    ):
        path = os.pathsep.join(p for p in (str(probe), os.environ.get("PYTHONPATH", "")) if p)
        wall, cpu = run_study(
            ["--quick"], cache, NUMBA_CACHE_DIR=numba_cache, PYTHONPATH=path, PUU_PIN_COMPILE_LOG=log
        )
        runs = [json.loads(f.read_text()) for f in sorted(Path(log).glob("*.json"))]
    print(f"quick study, fresh environment: {wall:.2f} s wall, {cpu:.2f} s CPU (all processes)")
    for run in runs:
        code = " ".join(run["command"])
        command = (
            "study" if "study" in run["argv"] else "compile-ahead process" if "compile_ahead" in code
            else "figure process" if "figure_worker" in code else code
        )
        records = run["records"]
        total = sum(r["own_cpu"] for r in records)
        print(
            f"{command}: numba imported {run['numba']}, {len(records)} compilations, {total:.2f} s CPU, "
            f"process {run['seconds']:.1f} s wall, {run['cpu']:.1f} s CPU"
        )
        for g in run["grids"]:
            print(f"  built a bone grid at {g['start']:5.1f} s: {g['cpu']:5.2f} s CPU")
        for w in run["waits"]:
            print(
                f"  waited for {w['module']} at {w['start']:5.1f} s: {w['wall']:5.2f} s "
                f"({'ready' if w['ready'] else 'not ready: compiled here'})"
            )
        kernels: dict[str, list[dict]] = {}
        for r in records:
            kernels.setdefault(r["kernel"], []).append(r)
        for name, rs in sorted(kernels.items(), key=lambda kv: -sum(r["own_cpu"] for r in kv[1])):
            own, whole = sum(r["own_cpu"] for r in rs), sum(r["cpu"] for r in rs)
            first = min(r["start"] for r in rs)
            caches = ",".join(sorted({r["cache"] for r in rs}))
            print(
                f"  {name.removeprefix('puu_pin.'):<55} {len(rs)} sig  own {own:5.2f} s  with callees "
                f"{whole:5.2f} s CPU  first at {first:5.1f} s  cache {caches}"
            )
            for r in rs:
                print(f"      {r['signature']}")


def paper_studies() -> None:
    """The sweeps section, quick and full, against max_tilt on its designs (both in this process)."""
    import puu_pin
    from puu_pin.report.context import StudyContext
    from puu_pin.report.sections.paper_studies import sweep_section
    from puu_pin.studies.paper_studies import paper_study_designs

    robot = puu_pin.load()
    for quick in (True, False):
        with tempfile.TemporaryDirectory() as out:
            ctx = StudyContext(robot=robot, out=Path(out), quick=quick)
            start = time.perf_counter()
            section = sweep_section(ctx)
            seconds = time.perf_counter() - start
            assert section.error is None, section.error
        designs = [robot.design.replace(**p) for p in paper_study_designs(robot.design, quick)[0]]
        assumptions = (True,) if quick else (True, False)
        start = time.perf_counter()
        for design in designs:
            for u_limits in assumptions:
                tilt_ranges.max_tilt(design, u_limits)
        direct = time.perf_counter() - start
        print(
            f"sweeps section {'quick' if quick else 'full '}: {seconds:6.2f} s, {len(designs)} designs x "
            f"{len(assumptions)} assumption(s); max_tilt on them directly {direct:6.2f} s; "
            f"ratio {seconds / direct:5.1f}x"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=5)
    parser.add_argument("--study", action="store_true", help="also time puu-pin study (--quick and full)")
    parser.add_argument("--paper-studies", action="store_true", help="also time the study's sweeps section")
    parser.add_argument(
        "--cold-start", type=int, default=0, metavar="REPEATS",
        help="only time a fresh environment's first quick study against its second, REPEATS times",
    )
    parser.add_argument(
        "--compile-table", action="store_true",
        help="only list what each numba kernel of a fresh quick study costs to compile",
    )
    args = parser.parse_args()
    if args.compile_table:
        compile_table()
        return
    if args.cold_start:
        cold_start(args.cold_start)
        return
    thetas = np.linspace(1.0, 1.4, args.designs)
    designs = [Design(theta0=float(t)) for t in thetas]
    tilts(designs[:1])  # warm up
    t_fast, fast = min((timed_tilts(designs, False) for _ in range(3)), key=lambda r: r[0])
    t_ref, ref = timed_tilts(designs, True)
    same = all(a == b for a, b in zip(fast, ref, strict=True))
    calls = 2 * len(designs)
    print(
        f"max_tilt, {calls} calls ({len(designs)} designs x 2 U-joint assumptions), resolution "
        f"{tilt_ranges.SCAN_DEG / 2**tilt_ranges.BISECTIONS:.1e} deg"
    )
    print(f"  fast path       {t_fast / calls * 1e3:8.1f} ms a call")
    print(
        f"  reference       {t_ref / calls * 1e3:8.1f} ms a call   ratio {t_ref / t_fast:5.1f}x   "
        f"(results identical: {same})"
    )
    if args.paper_studies:
        paper_studies()
    if args.study:
        for flags in (["--quick"], []):
            with tempfile.TemporaryDirectory() as cache:
                for state in ("cold", "warm"):
                    wall, cpu = run_study(flags, cache)
                    label = " ".join(["puu-pin study", *flags])
                    print(
                        f"{label:<24} {state} grid cache: {wall:6.2f} s wall, {cpu:6.2f} s CPU "
                        f"(target {6 if flags else 12} s)"
                    )


if __name__ == "__main__":
    main()
