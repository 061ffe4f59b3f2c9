"""The study's figure requests replayed in one process: CPU per figure and per stage, two trees in turn.

Run:
  ``python bench/bench_figure_replay.py capture FILE [--tree TREE]``: one full ``puu-pin study``
  from ``TREE``'s sources (default: this checkout) with every figure request the study's writer
  sends to its figure process kept in ``FILE`` (the pickled requests, as the worker reads them),
  and the CPU each forked worker spent on each request (its ``process_time`` and minor page
  faults around ``figure_worker.request_bytes``) and in all since its fork printed.
  ``python bench/bench_figure_replay.py replay FILE BEFORE_TREE AFTER_TREE [--rounds 3] [--forked]``:
  the requests replayed in a fresh child process per tree and round (``PYTHONPATH=TREE/src``,
  the trees taking turns, ``taskset -c 0`` advised), each request timed per stage as
  ``figure_worker.png_bytes`` draws it: building the figure (the plot function), its layout
  engine, the tight box, drawing, PNG encoding. A request is a plot function pickled by module
  and qualified name, so each tree builds it with its own plot code. Printed: the per-figure
  CPU of each tree (medians over rounds), the per-stage sums and after / before. ``--forked``
  also replays AFTER_TREE in a child forked from a process that unpickled every request and
  imported the plot modules first (as the study forks its worker), against the fresh process,
  with minor page faults and gc counts, to see whether a forked worker costs more.

The replay checks that its staged drawing gives ``figure_worker.request_bytes``'s bytes (first
round). Only ratios measured in one run mean anything on a shared machine: say ``uptime``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

CAPTURE = r"""
import json, os, pickle, resource, sys, time
from puu_pin.report import figure_worker, figure_writer
kept, log = [], sys.argv[2]
submit = figure_writer.FigureWriter.submit_pickled
def keep(self, request, path, root=None):
    if request is not None:
        kept.append((os.path.basename(str(path)), request))
    return submit(self, request, path, root)
figure_writer.FigureWriter.submit_pickled = keep
draw = figure_worker.request_bytes
def timed(path, dpi, bbox, what):  # runs in the forked worker (inherited), or here on a fallback
    cpu, faults = time.process_time(), resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    data = draw(path, dpi, bbox, what)
    row = {"pid": os.getpid(), "name": os.path.basename(path), "cpu": time.process_time() - cpu,
           "minflt": resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults}
    with open(log, "a") as out:
        out.write(json.dumps(row) + "\n")
    return data
figure_worker.request_bytes = timed
serve = figure_worker.serve
def served(source, sink):  # a forked worker's whole CPU: its usage starts at zero at the fork
    try:
        return serve(source, sink)
    finally:
        usage = resource.getrusage(resource.RUSAGE_SELF)
        with open(log, "a") as out:
            out.write(json.dumps({"pid": os.getpid(), "total": usage.ru_utime + usage.ru_stime}) + "\n")
figure_worker.serve = served
from puu_pin.cli.main import main
status = main(["study", "--no-progress", "--out", sys.argv[3]])
with open(sys.argv[1], "wb") as out:
    pickle.dump(kept, out, protocol=pickle.HIGHEST_PROTOCOL)
sys.exit(status)
"""

REPLAY = r"""
import gc, json, os, pickle, resource, sys, time
from puu_pin.report import figure_worker as fw

def staged(path, dpi, bbox_inches, what):
    # figure_worker.request_bytes / png_bytes, stage by stage (the same calls in the same order)
    import matplotlib as mpl
    from matplotlib import _tight_bbox, cbook
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    times, clock = {}, time.process_time
    t = clock()
    if bbox_inches == fw.PLOT:
        function, args, kwargs = what
        figure = function(*args, **kwargs)
        bbox_inches = fw.fitted_bbox(figure)
    else:
        figure = what
        FigureCanvasAgg(figure)
    times["build"] = clock() - t
    canvas, engine = figure.canvas, figure.get_layout_engine()
    saving = cbook._setattr_cm(canvas, _device_pixel_ratio=1, _is_saving=True)
    with cbook._setattr_cm(figure, dpi=dpi), saving:
        t = clock()
        if engine is not None and figure.axes:
            try:
                engine.execute(figure)
            except ValueError:
                pass
        times["layout"] = clock() - t
        t = clock()
        restore = None
        if bbox_inches == "tight":
            renderer = canvas.get_renderer()
            box = figure.get_tightbbox(renderer).padded(mpl.rcParams["savefig.pad_inches"])
            restore = _tight_bbox.adjust_bbox(figure, box, renderer, canvas.fixed_dpi)
        times["tight box"] = clock() - t
        try:
            t = clock()
            with figure._cm_set(layout_engine="none"):
                canvas.draw()
            times["draw"] = clock() - t
            t = clock()
            data = fw._encode_png(canvas.buffer_rgba(), dpi)
            times["png"] = clock() - t
        finally:
            if restore is not None:
                restore()
    return data, times

def replay(requests, check):
    rows = []
    for name, blob in requests:
        request = pickle.loads(blob)
        data, times = staged(*request)
        if check and data != fw.request_bytes(*pickle.loads(blob)):
            raise SystemExit(f"{name}: the staged bytes differ from request_bytes'")
        rows.append({"name": name, **times})
    return rows

with open(sys.argv[1], "rb") as source:
    requests = pickle.load(source)
check, forked = sys.argv[2] == "1", sys.argv[3] == "1"
import matplotlib.backends.backend_agg  # noqa: F401  (the worker imports it before its first figure)
replay(requests[:1], False)  # warm: the first figure's one-time costs (fonts, caches) left out
if not forked:
    usage, gcs = resource.getrusage(resource.RUSAGE_SELF), sum(s["collections"] for s in gc.get_stats())
    rows = replay(requests, check)
    after = resource.getrusage(resource.RUSAGE_SELF)
    print(json.dumps({"rows": rows, "minflt": after.ru_minflt - usage.ru_minflt,
                      "gc": sum(s["collections"] for s in gc.get_stats()) - gcs}))
else:  # the study's way: the data and modules in the parent, the figures in a forked child
    held = [pickle.loads(blob) for _, blob in requests]
    reader, writer = os.pipe()
    pid = os.fork()
    if pid == 0:
        gc.freeze()
        usage, gcs = resource.getrusage(resource.RUSAGE_SELF), sum(s["collections"] for s in gc.get_stats())
        rows = replay(requests, False)
        after = resource.getrusage(resource.RUSAGE_SELF)
        os.write(writer, json.dumps({"rows": rows, "minflt": after.ru_minflt - usage.ru_minflt,
                 "gc": sum(s["collections"] for s in gc.get_stats()) - gcs}).encode())
        os._exit(0)
    os.close(writer)
    chunks = []
    while chunk := os.read(reader, 1 << 16):
        chunks.append(chunk)
    os.waitpid(pid, 0)
    print(b"".join(chunks).decode())
"""

STAGES = ("build", "layout", "tight box", "draw", "png")


def capture(file: Path, tree: Path) -> None:
    """One full study from ``tree`` with its figure requests kept in ``file``."""
    with tempfile.TemporaryDirectory() as folder:
        log = os.path.join(folder, "worker.jsonl")
        env = {**os.environ, "PYTHONPATH": str(tree / "src")}
        out = os.path.join(folder, "study")
        subprocess.run([sys.executable, "-c", CAPTURE, str(file), log, out], env=env, cwd=tree, check=True)
        rows = [json.loads(line) for line in Path(log).read_text().splitlines()]
    by_pid: dict[int, list[dict]] = {}
    totals = {row["pid"]: row["total"] for row in rows if "total" in row}
    for row in rows:
        if "total" not in row:
            by_pid.setdefault(row["pid"], []).append(row)
    for pid, done in by_pid.items():
        whole = f", {totals[pid]:.2f} s CPU since its fork" if pid in totals else ""
        print(f"process {pid}: {len(done)} figures, {sum(r['cpu'] for r in done):.2f} s CPU in them{whole}")
        for r in done:
            print(f"  {r['name']:32s} {r['cpu']:6.3f} s  {r['minflt']:7d} minor faults")
    print(f"{file}: {file.stat().st_size / 1e6:.1f} MB of requests")


def run_replay(file: Path, tree: Path, check: bool, forked: bool, pin: bool) -> dict:
    """The replay's result (rows of per-stage CPU, page faults, gc runs) in a fresh child process."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    command = [sys.executable, "-c", REPLAY, str(file), "1" if check else "0", "1" if forked else "0"]
    if pin:
        command = ["taskset", "-c", "0", *command]
    done = subprocess.run(command, env=env, cwd=tree, check=True, capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def summary(results: list[dict]) -> tuple[dict[str, float], dict[str, float]]:
    """Per-figure and per-stage medians over rounds (CPU seconds)."""
    names = [r["name"] for r in results[0]["rows"]]
    per_figure = {
        n: statistics.median(sum(r["rows"][i][s] for s in STAGES) for r in results)
        for i, n in enumerate(names)
    }
    per_stage = {s: statistics.median(sum(row[s] for row in r["rows"]) for r in results) for s in STAGES}
    return per_figure, per_stage


def replay(file: Path, before: Path, after: Path, rounds: int, forked: bool, pin: bool) -> None:
    """The requests of ``file`` replayed from both trees in turn; the table and the ratios."""
    trees = {"before": before, "after": after}
    results: dict[str, list[dict]] = {name: [] for name in trees}
    fork_results: list[dict] = []
    for k in range(rounds):
        for name, tree in trees.items():
            results[name].append(run_replay(file, tree, k == 0, False, pin))
        if forked:
            fork_results.append(run_replay(file, after, False, True, pin))
        total = {n: sum(sum(row[s] for s in STAGES) for row in r[-1]["rows"]) for n, r in results.items()}
        print(f"round {k + 1}: before {total['before']:.2f} s, after {total['after']:.2f} s CPU", flush=True)
    figures = {name: summary(rows) for name, rows in results.items()}
    print(f"{'figure':32s} {'before':>8s} {'after':>8s} {'ratio':>6s}")
    for name, cpu in figures["before"][0].items():
        new = figures["after"][0][name]
        print(f"{name:32s} {cpu:8.3f} {new:8.3f} {new / cpu:6.2f}")
    print(f"{'stage':32s} {'before':>8s} {'after':>8s}")
    for stage in STAGES:
        print(f"{stage:32s} {figures['before'][1][stage]:8.3f} {figures['after'][1][stage]:8.3f}")
    b, a = (sum(figures[n][1].values()) for n in trees)
    print(
        f"all figures: before {b:.2f} s, after {a:.2f} s CPU (sum of stage medians); "
        f"after / before {a / b:.3f}"
    )
    if forked:
        fresh = [sum(sum(row[s] for s in STAGES) for row in r["rows"]) for r in results["after"]]
        fork = [sum(sum(row[s] for s in STAGES) for row in r["rows"]) for r in fork_results]
        print(
            f"after, fresh process: {statistics.median(fresh):.2f} s CPU, "
            f"minor faults {statistics.median(r['minflt'] for r in results['after']):.0f}, "
            f"gc runs {statistics.median(r['gc'] for r in results['after']):.0f}; "
            f"forked child: {statistics.median(fork):.2f} s CPU, "
            f"minor faults {statistics.median(r['minflt'] for r in fork_results):.0f}, "
            f"gc runs {statistics.median(r['gc'] for r in fork_results):.0f}; "
            f"forked / fresh {statistics.median(fork) / statistics.median(fresh):.3f}"
        )


def _tree(text: str) -> Path:
    path = Path(text).resolve()
    if not (path / "src" / "puu_pin" / "__init__.py").is_file():
        raise argparse.ArgumentTypeError(f"{text!r} is not a puu_pin source tree (no src/puu_pin/)")
    return path


def _rounds(text: str) -> int:
    value = int(text)
    if not 1 <= value <= 50:
        raise argparse.ArgumentTypeError(f"{value} is not a count from 1 to 50")
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    kept = commands.add_parser("capture", help="run a full study and keep its figure requests")
    kept.add_argument("file", type=Path)
    kept.add_argument("--tree", type=_tree, default=Path(__file__).resolve().parents[1])
    again = commands.add_parser("replay", help="replay kept requests from two trees in turn")
    again.add_argument("file", type=Path)
    again.add_argument("before", type=_tree)
    again.add_argument("after", type=_tree)
    again.add_argument("--rounds", type=_rounds, default=3)
    again.add_argument("--forked", action="store_true", help="also the after tree in a forked child")
    again.add_argument("--no-pin", action="store_true", help="do not run the replays under taskset -c 0")
    args = parser.parse_args()
    if args.command == "capture":
        capture(args.file, args.tree)
    else:
        if not args.file.is_file():
            parser.error(f"{args.file} is not a file of captured requests (run `capture` first)")
        replay(args.file, args.before, args.after, args.rounds, args.forked, not args.no_pin)


if __name__ == "__main__":
    main()
