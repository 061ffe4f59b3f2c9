"""Plots handed to the figure process by function: the bytes built there are the bytes built here.

``StudyContext.plot`` hands the plot function (by module and qualified name) and its data to the
figure process, which builds and draws the figure; every fallback (no worker, data that does not
pickle, an error in the worker, a worker that died) builds it in the study's process instead.
"""

from __future__ import annotations

import os
import subprocess
import sys
import types

import numpy as np
import pytest

from puu_pin.report.figure_worker import fitted_bbox, plot_bytes
from puu_pin.report.figure_writer import FigureWriter, fork_available
from puu_pin.report.plots.accuracy import calibration_figure
from puu_pin.report.plots.drilling_process import scenarios_figure
from puu_pin.report.plots.kinematics import actuator_curves_figure


def _curves(seed: int) -> tuple:
    """Arguments of actuator_curves_figure (a fixed layout: not cropped)."""
    rng = np.random.default_rng(seed)
    angles = np.radians(np.linspace(-45, 45, 31))
    displacements = {tilt: rng.normal(scale=0.01, size=(31, 3)) for tilt in ("alpha", "beta")}
    parasitic = {key: rng.normal(scale=1e-3, size=31) for key in ("x", "y", "gamma")}
    return angles, displacements, parasitic


def _calibration(seed: int) -> tuple:
    """Arguments of calibration_figure (a fixed layout)."""
    rng = np.random.default_rng(seed)
    before, after, validation = (10.0 ** rng.uniform(-6, -3, n) for n in (60, 60, 200))
    return before, after, validation, np.sort(10.0 ** rng.uniform(-12, 1, 30))[::-1], 24


def _scenarios(seed: int) -> tuple:
    """Arguments of scenarios_figure (a constrained layout: not cropped)."""
    rng = np.random.default_rng(seed)
    keys = ("peak_thrust_N", "overdrill_m", "temperature_max_c")
    rows = [
        {"feed_m_s": feed, "speed_rpm": speed, **dict(zip(keys, rng.uniform(0.1, 50.0, 3), strict=True))}
        for speed in (1000.0, 1500.0) for feed in (5e-4, 1e-3, 2e-3)
    ]  # fmt: skip
    return (rows,)


PLOTS = [
    (actuator_curves_figure, _curves),
    (calibration_figure, _calibration),
    (scenarios_figure, _scenarios),
]


def _here(function, args, path, dpi: int = 90) -> bytes:
    """The file as the study's process builds and draws it without a worker (ctx.figure's route)."""
    from puu_pin.report.figure_writer import save_figure

    fig = function(*args)
    save_figure(fig, path, dpi, fitted_bbox(fig))
    return path.read_bytes()


def test_the_two_plots_cover_both_layouts():
    from matplotlib.layout_engine import ConstrainedLayoutEngine, PlaceHolderLayoutEngine

    fixed, constrained = actuator_curves_figure(*_curves(0)), scenarios_figure(*_scenarios(0))
    assert isinstance(fixed.get_layout_engine(), PlaceHolderLayoutEngine)
    assert isinstance(constrained.get_layout_engine(), ConstrainedLayoutEngine)
    assert fitted_bbox(fixed) is None and fitted_bbox(constrained) is None  # neither cropped


@pytest.mark.parametrize("fork", [True, False], ids=["forked", "script"])
def test_a_plot_built_in_the_worker_gives_the_bytes_built_here(tmp_path, fork):
    if fork and not fork_available():
        pytest.skip("no fork here")
    writer = FigureWriter(use_worker=True, fork=fork)
    try:
        assert writer.worker_pid is not None and writer.worker_pid != os.getpid()
        cases = [(function, make(seed)) for seed in range(2) for function, make in PLOTS]
        indices = [
            writer.submit_plot(function, args, {}, tmp_path / f"w{k}.png", 90)
            for k, (function, args) in enumerate(cases)
        ]
        for index in indices:
            writer.finish(index)
        assert writer.drawn_here == 0, "every plot should have been built by the worker"
        for k, (function, args) in enumerate(cases):
            reference = _here(function, args, tmp_path / f"h{k}.png")
            assert (tmp_path / f"w{k}.png").read_bytes() == reference
            assert reference == plot_bytes(function, args, {}, str(tmp_path / "x.png"), 90)
    finally:
        writer.close()


def test_without_a_worker_the_plot_is_built_here_at_once(tmp_path):
    writer = FigureWriter(use_worker=False)
    index = writer.submit_plot(actuator_curves_figure, _curves(3), {}, tmp_path / "a.png", 90)
    assert writer.written(index) and writer.worker_pid is None
    writer.finish(index)
    writer.close()
    assert (tmp_path / "a.png").read_bytes() == _here(actuator_curves_figure, _curves(3), tmp_path / "h.png")


def test_data_that_does_not_pickle_is_built_here_at_once(tmp_path):
    writer = FigureWriter(use_worker=True)
    try:
        angles, displacements, parasitic = _curves(4)
        unpicklable = types.MappingProxyType(parasitic)  # a mapping, but pickle refuses it
        index = writer.submit_plot(
            actuator_curves_figure, (angles, displacements, unpicklable), {}, tmp_path / "a.png", 90
        )
        assert writer.written(index)  # drawn at once, here
    finally:
        writer.close()
    assert (tmp_path / "a.png").read_bytes() == _here(actuator_curves_figure, _curves(4), tmp_path / "h.png")


def _fails_in_another_process(parent: int, *args):
    """actuator_curves_figure, but an error in any process other than ``parent``."""
    if os.getpid() != parent:
        raise RuntimeError("the worker fails on this plot")
    return actuator_curves_figure(*args)


def test_an_error_in_the_worker_and_a_dead_worker_are_built_here_with_the_same_bytes(tmp_path):
    if not fork_available():
        pytest.skip("the test's function is importable by a forked worker only")
    writer = FigureWriter(use_worker=True)
    try:
        failing = writer.submit_plot(
            _fails_in_another_process, (os.getpid(), *_curves(5)), {}, tmp_path / "failed.png", 90
        )
        writer.finish(failing)
        assert writer.drawn_here == 1
        assert (tmp_path / "failed.png").read_bytes() == _here(
            actuator_curves_figure, _curves(5), tmp_path / "h5.png"
        )
        later = [
            writer.submit_plot(calibration_figure, _calibration(s), {}, tmp_path / f"late{s}.png", 90)
            for s in range(3)
        ]
        writer.abort()  # what the worker did not confirm is built here by finish()
        for s, index in enumerate(later):
            writer.finish(index)
            assert (tmp_path / f"late{s}.png").read_bytes() == _here(
                calibration_figure, _calibration(s), tmp_path / f"h_late{s}.png"
            )
    finally:
        writer.close()


def test_the_data_drawn_is_the_data_submitted(tmp_path):
    # a caller that changes its arrays after handing them over: the worker and every fallback
    # draw what was submitted (the pickled message), never the changed arrays
    writer = FigureWriter(use_worker=True)
    try:
        args = _curves(6)
        index = writer.submit_plot(actuator_curves_figure, args, {}, tmp_path / "a.png", 90)
        writer.abort()  # drawn here by finish(), after the change below
        args[1]["alpha"][:] = 0.0
        writer.finish(index)
    finally:
        writer.close()
    assert (tmp_path / "a.png").read_bytes() == _here(actuator_curves_figure, _curves(6), tmp_path / "h.png")


def test_a_section_built_elsewhere_has_its_figures_written_by_this_writer(tmp_path):
    # the lane's process defers its figures (defer_figures); the study's process adopts them
    import copy

    import puu_pin
    from puu_pin.report.context import StudyContext
    from puu_pin.report.html import Section

    writer = FigureWriter(use_worker=True)
    try:
        ctx = StudyContext(robot=puu_pin.load(), out=tmp_path, quick=True, writer=writer)
        ctx.section = "kinematics"
        own = ctx.plot(calibration_figure, "own", "drawn for the study's process", *_calibration(7))
        lane = copy.copy(ctx)  # as the fork gives the lane its copy
        lane.sections = {}
        lane.defer_figures()
        lane.section = "accuracy"
        body = "<p>a</p>" + lane.plot(actuator_curves_figure, "deferred", "from the lane", *_curves(7))
        body += lane.plot(actuator_curves_figure, "unpicklable", "drawn in the lane", *_unpicklable(8))
        figures = lane.deferred_figures()
        assert [f[3] for f in figures.values()] == ["from the lane", "drawn in the lane"]
        assert figures[1][0] is None and (tmp_path / "figures" / "unpicklable.png").exists()
        assert lane.deferred_figures() == {}  # taken once
        adopted = ctx.adopt(Section("Lane", body), figures)
        assert adopted.body.count("puu-pin figure") == 2 and adopted.body != body
        page = ctx.embedded([Section("Own", own), adopted], wait=True)
        assert all("puu-pin figure" not in s.body and "<img " in s.body for s in page)
        assert page[1].body.count("<img ") == 2
    finally:
        writer.close()
    files = tmp_path / "figures"
    assert (files / "deferred.png").read_bytes() == _here(
        actuator_curves_figure, _curves(7), tmp_path / "h7.png", 110
    )
    assert (files / "unpicklable.png").read_bytes() == _here(
        actuator_curves_figure, _curves(8), tmp_path / "h8.png", 110
    )
    assert (files / "own.png").read_bytes() == _here(
        calibration_figure, _calibration(7), tmp_path / "c7.png", 110
    )


def _unpicklable(seed: int) -> tuple:
    angles, displacements, parasitic = _curves(seed)
    return angles, displacements, types.MappingProxyType(parasitic)


_STUDY = (
    "import sys, puu_pin\n"
    "from puu_pin.report import study\n"
    "study.run_study(puu_pin.Design(), sys.argv[1], quick=True, progress=False,"
    " only=['kinematics', 'dynamics', 'claims', 'accuracy'])\n"
    "print(sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib')[:3])\n"
)


@pytest.mark.parametrize("worker", ["1", "0"])
def test_the_study_process_imports_matplotlib_only_when_it_draws_itself(tmp_path, worker):
    # the accuracy section runs in the lane (two cores): its figures come back as plot requests
    env = dict(os.environ, PUU_PIN_FIGURE_PROCESS=worker)
    done = subprocess.run(
        [sys.executable, "-c", _STUDY, str(tmp_path / "s")],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    imported = done.stdout.strip().splitlines()[-1]
    figures = sorted(p.name for p in (tmp_path / "s" / "figures").glob("*.png"))
    assert len(figures) >= 6 and "accuracy_calibration.png" in figures, figures  # the lane's too
    page = (tmp_path / "s" / "report.html").read_text()
    assert page.count("<figure><img ") == len(figures) and "puu-pin figure" not in page
    if worker == "1" and len(os.sched_getaffinity(0)) >= 2:
        assert imported == "[]", f"the study's process imported {imported} on the worker path"
    else:
        assert "'matplotlib'" in imported  # the fallback draws here, and imports it to do so
