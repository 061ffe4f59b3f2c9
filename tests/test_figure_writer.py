"""The study's figure process: same PNG bytes as drawn in the study (save_figure), fallbacks, no orphan."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from matplotlib.ticker import FuncFormatter
from support import child_processes, process_alive

import puu_pin
from puu_pin.report import study
from puu_pin.report.figure_writer import FigureWriter, save_figure
from puu_pin.report.plots.canvas import new_figure


def _gone_within(pids: list[int], seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while any(process_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return not any(process_alive(p) for p in pids)


def _figure(seed: int, layout: str | None = "constrained"):
    rng = np.random.default_rng(seed)
    fig = new_figure((5, 3), layout=layout)
    ax = fig.subplots()
    ax.plot(rng.normal(size=50), label="a curve")
    image = ax.imshow(rng.random((8, 8)), extent=(0, 50, -2, 2), aspect="auto", alpha=0.5)
    fig.colorbar(image, ax=ax, label="a colour bar")
    ax.set_xlabel("x label [unit]")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2))
    return fig


def test_the_worker_writes_the_bytes_the_study_process_writes(tmp_path):
    writer = FigureWriter(use_worker=True)
    try:
        assert writer.worker_pid is not None
        cases = [
            (seed, layout, None if layout else "tight")
            for seed in range(3)
            for layout in ("constrained", None)
        ]
        indices = []
        for k, (seed, layout, bbox) in enumerate(cases):
            indices.append(writer.submit(_figure(seed, layout), tmp_path / f"w{k}.png", 90, bbox))
        for k, (seed, layout, bbox) in enumerate(cases):
            save_figure(_figure(seed, layout), tmp_path / f"s{k}.png", 90, bbox)
        for k, index in enumerate(indices):
            writer.finish(index)
            assert writer.written(index)
            assert (tmp_path / f"w{k}.png").read_bytes() == (tmp_path / f"s{k}.png").read_bytes()
    finally:
        writer.close()
    assert _gone_within([writer.worker_pid], 5)


def test_a_wait_for_the_last_figures_draws_the_newest_here_with_the_same_bytes(tmp_path):
    writer = FigureWriter(use_worker=True, workers=1)  # with two, the second worker is the help
    try:
        seeds = range(10, 18)
        indices = [writer.submit(_figure(s), tmp_path / f"w{s}.png", 90, None) for s in seeds]
        writer.finish(indices[-1])  # the worker is on the first ones: the newest are taken here
        assert writer.drawn_here >= 1
        for s, index in zip(seeds, indices, strict=True):
            writer.finish(index)
            save_figure(_figure(s), tmp_path / f"s{s}.png", 90)
            assert (tmp_path / f"w{s}.png").read_bytes() == (tmp_path / f"s{s}.png").read_bytes()
        assert writer.drawn_here < len(indices)  # the worker drew the others
    finally:
        writer.close()
    assert _gone_within([writer.worker_pid], 5)


def test_what_the_worker_cannot_do_is_drawn_here(tmp_path):
    writer = FigureWriter(use_worker=True)
    try:

        def with_lambda():
            fig = _figure(5)
            fig.axes[0].xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"<{x:g}>"))  # does not pickle
            return fig

        index = writer.submit(with_lambda(), tmp_path / "lambda.png", 80, None)
        assert writer.written(index)  # drawn at once, here
        save_figure(with_lambda(), tmp_path / "reference.png", 80)
        assert (tmp_path / "lambda.png").read_bytes() == (tmp_path / "reference.png").read_bytes()
        # a worker that dies: what it did not confirm is drawn here by finish()
        later = [writer.submit(_figure(s), tmp_path / f"late{s}.png", 80, None) for s in range(4)]
        writer.abort()
        assert not process_alive(writer.worker_pid)
        for s, index in enumerate(later):
            writer.finish(index)
            save_figure(_figure(s), tmp_path / f"late_reference{s}.png", 80)
            assert (tmp_path / f"late{s}.png").read_bytes() == (
                tmp_path / f"late_reference{s}.png"
            ).read_bytes()
    finally:
        writer.close()


def test_the_worker_ignores_sigint_and_ends_with_its_parent_even_after_sigkill(tmp_path):
    code = (
        "import sys, time\n"
        "from pathlib import Path\n"
        "from puu_pin.report.figure_writer import FigureWriter\n"
        "from puu_pin.report.plots.canvas import new_figure\n"
        "w = FigureWriter(use_worker=True)\n"
        # one figure written and confirmed: the worker is in its loop, its SIGINT handler set
        f"index = w.submit(new_figure(), Path({str(tmp_path / 'first.png')!r}), 50, None)\n"
        "w.finish(index)\n"
        "print(w.worker_pid, flush=True)\n"
        "time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        worker = int(parent.stdout.readline())
        assert (tmp_path / "first.png").read_bytes()[:4] == b"\x89PNG"
        os.kill(worker, signal.SIGINT)
        time.sleep(0.5)
        assert process_alive(worker), "a Ctrl-C must reach the study, not end its figure process"
        parent.kill()
        parent.wait()
        assert _gone_within([worker], 10), "the figure process outlived a SIGKILL of its parent"
    finally:
        if parent.poll() is None:
            parent.kill()


def _strip_stamp(page: str) -> str:
    return re.sub(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC", "", page)


def test_the_report_is_the_same_with_and_without_the_figure_process(tmp_path, monkeypatch):
    only = ["kinematics", "dynamics", "claims"]
    study.run_study(puu_pin.Design(), tmp_path / "worker", quick=True, progress=False, only=only)
    monkeypatch.setenv("PUU_PIN_FIGURE_PROCESS", "0")
    study.run_study(puu_pin.Design(), tmp_path / "here", quick=True, progress=False, only=only)
    worker, here = tmp_path / "worker", tmp_path / "here"
    assert (worker / "results.json").read_bytes() == (here / "results.json").read_bytes()
    assert _strip_stamp((worker / "report.html").read_text()) == _strip_stamp(
        (here / "report.html").read_text()
    )
    names = sorted(p.name for p in (here / "figures").iterdir())
    assert len(names) >= 4 and names == sorted(p.name for p in (worker / "figures").iterdir())
    for name in names:
        assert (worker / "figures" / name).read_bytes() == (here / "figures" / name).read_bytes()
    assert "puu-pin figure" not in (worker / "report.html").read_text()


@pytest.mark.parametrize(
    ("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["INT", "TERM"]
)
def test_a_signal_during_a_study_leaves_no_process_and_a_complete_interrupted_report(
    tmp_path, signum, status
):
    out = tmp_path / "s"
    process = subprocess.Popen(
        [sys.executable, "-m", "puu_pin.cli.main", "study", "--quick", "--no-progress", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # the signal goes to the whole group, as a terminal's Ctrl-C does
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list((out / "figures").glob("*.png"))) < 2:
            time.sleep(0.1)
        children = child_processes(process.pid)
        assert process.poll() is None and children, "the study should be running with its figure process"
        os.killpg(process.pid, signum)
        _, err = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert process.returncode == status, err
    assert len(lines) == 1 and "interrupted" in lines[0], err
    assert _gone_within(children, 10), "a process outlived the interrupted study"
    results = json.loads((out / "results.json").read_text())
    assert results["status"] == "interrupted"
    page = (out / "report.html").read_text()
    assert "INTERRUPTED" in page and "puu-pin figure" not in page and "being written" not in page
    finished = results["interrupted"]["finished_sections"]
    figures = [f for name in finished for f in results["sections"][name]["figures"]]
    for figure in figures:  # every figure of a finished section is embedded, from its complete file
        assert Path(out / figure["file"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert page.count("<figure><img ") == len(figures)


def test_two_workers_draw_the_queued_figures_with_the_same_bytes_and_end(tmp_path):
    writer = FigureWriter(use_worker=True, fork=True, workers=2)
    try:
        seeds = range(20, 26)
        indices = [writer.submit(_figure(s), tmp_path / f"w{s}.png", 90, None) for s in seeds]
        pids = writer.worker_pids
        assert len(pids) == 2 and len(set(pids)) == 2, "requests waited: a second worker is forked"
        for s, index in zip(seeds, indices, strict=True):
            writer.finish(index)
            save_figure(_figure(s), tmp_path / f"s{s}.png", 90)
            assert (tmp_path / f"w{s}.png").read_bytes() == (tmp_path / f"s{s}.png").read_bytes()
        assert writer.drawn_here == 0, "the two workers drew every figure"
    finally:
        writer.close()
    assert _gone_within(pids, 5)


def test_a_dead_second_worker_stops_the_first_and_its_figures_are_drawn_here(tmp_path):
    writer = FigureWriter(use_worker=True, fork=True, workers=2)
    try:
        seeds = range(30, 36)
        indices = [writer.submit(_figure(s), tmp_path / f"w{s}.png", 80, None) for s in seeds]
        pids = writer.worker_pids
        assert len(pids) == 2
        os.kill(pids[1], signal.SIGKILL)
        for s, index in zip(seeds, indices, strict=True):
            writer.finish(index)
            save_figure(_figure(s), tmp_path / f"s{s}.png", 80)
            assert (tmp_path / f"w{s}.png").read_bytes() == (tmp_path / f"s{s}.png").read_bytes()
        assert _gone_within(pids, 5), "a worker's death stops the other (the rest is drawn here)"
    finally:
        writer.close()
