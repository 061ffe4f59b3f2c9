"""The main job: a full study of one design, written as data files and one HTML report.

Each part of the study is a section builder ``(StudyContext) -> Section`` (one module each in
:mod:`puu_pin.report.sections`), run in the order of :data:`SECTIONS`. A section that fails is
reported as failed and the others still run, so a late error never loses the finished work.
An interrupt (Ctrl-C, SIGTERM) keeps the finished sections too: ``report.html`` then opens with
an "Interrupted" section and ``results.json`` has ``"status": "interrupted"`` (else
``"running"`` between sections, ``"complete"`` at the end). Progress is shown with tqdm.
While it runs, BLAS uses one thread in this process and the heap of its imports and robot is
frozen (:func:`one_blas_thread`, :func:`frozen_heap`); both are undone when it returns.
"""

from __future__ import annotations

import contextlib
import gc
import html
import json
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

from tqdm import tqdm

from puu_pin.design import Design
from puu_pin.exceptions import OutputDirectoryError
from puu_pin.output_files import make_folder, write_text
from puu_pin.report.compile_ahead import Ahead
from puu_pin.report.context import StudyContext
from puu_pin.report.figure_writer import FigureWriter
from puu_pin.report.html import Section, write
from puu_pin.report.lane import DEPENDS, LANE, Lane, build_section, lane_wanted, load_shared, ordered
from puu_pin.report.sections import (
    SCENE_SERVER,
    accuracy_section,
    assumptions_section,
    claims_section,
    design_section,
    drilling_hole_section,
    drilling_section,
    dynamics_section,
    kinematics_section,
    paper_section,
    scan_section,
    scene_section,
    sweep_section,
    workspace_section,
)
from puu_pin.robot import Robot
from puu_pin.stop_signals import raise_noted
from puu_pin.version import __version__, dependency_versions
from puu_pin.viz import launch_server, stop_server

SECTIONS: list[tuple[str, Callable[[StudyContext], Section]]] = [
    ("design", design_section),
    ("assumptions", assumptions_section),
    ("kinematics", kinematics_section),
    ("paper", paper_section),
    ("dynamics", dynamics_section),
    ("workspace", workspace_section),
    ("claims", claims_section),
    ("sweeps", sweep_section),
    ("scan", scan_section),
    ("drilling", drilling_section),
    ("drilling_hole", drilling_hole_section),
    ("accuracy", accuracy_section),
    ("scene", scene_section),
]
"""Section builders in report order, by key (the key of ``--only`` and of ``results.json``)."""


def run_study(
    design: Design,
    out: str | Path,
    quick: bool = False,
    progress: bool = True,
    only: list[str] | None = None,
    scan: object | None = None,
    ahead: Ahead | None = None,
) -> tuple[Path, list[Section]]:
    """Run every section of the study and write ``report.html`` into ``out``.

    Args:
        design: The design.
        out: Output directory.
        quick: Smaller grids (previews, tests).
        progress: Show a tqdm bar on stderr.
        only: Names of the sections to run (default all); unknown names raise ValueError.
        scan: A :class:`puu_pin.imaging.RegisteredScan`: the scan section plans into its bone and
            the drilling section and the 3D scene use that plan (default: the procedural bone).
        ahead: The compile-ahead process the caller started (and closes) before importing this
            module, so that it starts before the study's imports; default: one started here.

    Returns:
        The report path and the sections (a failed section has ``error`` set).
    """
    names = [name for name, _ in SECTIONS]
    if only:
        unknown = sorted(set(only) - set(names))
        if unknown:
            raise ValueError(f"unknown study sections {unknown}; valid: {', '.join(names)}")
    selected = [(n, f) for n, f in SECTIONS if not only or n in only]
    out_dir = writable_directory(out)
    # The figures' PNGs are written by a second process when there are two cores
    # (report/figure_writer.py); started first, its imports overlap the robot's construction.
    writer = FigureWriter()
    # A fresh environment's numba kernels are compiled by another process while this one
    # computes, each kernel in one process only (report/compile_ahead.py).
    # The caller may have started it already, before this module's imports (the CLI does).
    own = ahead is None
    ahead = Ahead(design.mobility, wanted=not only) if ahead is None else ahead
    try:
        with one_blas_thread():
            return _run_sections(design, out_dir, quick, progress, selected, writer, scan, ahead)
    finally:
        if own:
            ahead.close()
        writer.close()


def one_blas_thread() -> contextlib.AbstractContextManager:
    """BLAS and LAPACK on one thread in this process while the study runs (restored after).

    The study's other processes (figures, kernels compiled ahead, the meshcat server) and any
    other load keep the second core busy, and OpenBLAS threads waiting for a busy core make a
    small decomposition hundreds of times slower: an SVD of the calibration's (900, 30) Jacobian
    takes 0.3 s on two threads on a loaded 2-core machine, 1 ms on one; the whole study went
    from 89 to 31 s wall on that machine (docs/performance.md). The study's decompositions are
    small (that SVD is 1 ms on one thread), so a second thread has little to offer even on an
    idle machine. Every result is the same (``bench/compare_results.py``: 0 differences).
    """
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


def _run_sections(
    design: Design,
    out_dir: Path,
    quick: bool,
    progress: bool,
    selected: list[tuple[str, Callable[[StudyContext], Section]]],
    writer: FigureWriter,
    scan: object | None = None,
    ahead: Ahead | None = None,
) -> tuple[Path, list[Section]]:
    """:func:`run_study`'s loop over the sections, with its figures handed to ``writer``."""
    with frozen_heap() as freeze:
        ctx = StudyContext(robot=Robot(design), out=out_dir, quick=quick, writer=writer, scan=scan)
        lanes = lane_wanted([name for name, _ in selected])
        if lanes and ahead is not None and ahead.pid is not None:
            # A fresh environment's kernels, compiled ahead: the lane forks once they are all in
            # numba's cache and the process's lines are read (its pipe and claims stay this
            # process's own), else serial.
            lanes = ahead.finish()
        if lanes:  # _run_loop forks the lane
            load_shared(ctx)  # what both lanes would each load after the fork
        freeze()  # and the robot, which lives as long as the study (and what both lanes share)
        return _run_loop(design, out_dir, quick, progress, selected, writer, ctx, lanes)


@contextlib.contextmanager
def frozen_heap() -> Iterator[Callable[[], None]]:
    """Keep the objects that exist now out of the garbage collector's passes until the end.

    By the first section the heap holds the imports and the robot (about 150,000 objects): every
    full collection the sections' figures and arrays trigger would walk them all again, 0.2-0.4 s
    each, about 1 s a study. Frozen (:func:`gc.freeze`; the function yielded freezes the objects
    made since, too), they are skipped; unfrozen at the end, any of them that became garbage is collected as
    before. Nothing else changes. A caller that froze objects itself keeps them frozen: then
    nothing is done here.
    """
    if gc.get_freeze_count():
        yield lambda: None
        return
    gc.freeze()
    try:
        yield gc.freeze
    finally:
        gc.unfreeze()


def _run_loop(
    design: Design,
    out_dir: Path,
    quick: bool,
    progress: bool,
    selected: list[tuple[str, Callable[[StudyContext], Section]]],
    writer: FigureWriter,
    ctx: StudyContext,
    lanes: bool = True,
) -> tuple[Path, list[Section]]:
    """The sections of :func:`_run_sections`, with the report and ``results.json`` after each.

    With ``lanes`` (and :func:`~puu_pin.report.lane.lane_wanted`), the sections of
    :data:`~puu_pin.report.lane.LANE` run in a forked process beside the others
    (report/lane.py); both files are the serial run's, in report order.
    """
    names = [name for name, _ in selected]
    versions = dependency_versions()  # 35 ms of metadata; results.json is rewritten after each section
    done: dict[str, Section] = {}
    published: dict[str, dict] = {}  # per section, the headline numbers it set: their order
    title = f"3-PUU study ({design.mobility})"
    bar = None
    # Forked first: before the meshcat server and the progress bar's thread exist.
    beside = [(n, f) for n, f in selected if n in LANE]
    lane = Lane(ctx, beside, out_dir) if lanes and lane_wanted(names) else None
    here = [(n, f) for n, f in selected if lane is None or n not in lane.names]
    ctx.section = (here or selected)[0][0]  # an interrupt before the first section is its

    def finished(name: str, section: Section, results: dict) -> None:
        done[name], published[name] = section, results
        if bar is not None:
            bar.update(1)
        # The report is rewritten after each section, so an interruption keeps what is done
        # (a figure still being written shows as a note until the next rewrite). Its title
        # says it is unfinished: a kill -9 leaves this one, which must not pass for a result.
        interim = incomplete_title(title, len(done), len(selected))
        write(out_dir / "report.html", interim, ctx.embedded(in_order(), wait=False))
        _write_results(out_dir / "results.json", design, ctx, quick, versions, "running")

    def in_order() -> list[Section]:
        # A serial run inserts sections, records and headline numbers in report order: so here.
        for mapping, parts in ((ctx.results, published), (ctx.sections, None)):
            arranged = ordered(mapping, names, parts)
            mapping.clear()
            mapping.update(arranged)
        return [done[n] for n in names if n in done]

    def merge(lane: Lane) -> None:
        for item in lane.finished:
            if item.name not in done:
                ctx.sections[item.name] = item.record
                ctx.results.update(item.results)
                ctx.cache.update(item.cache)
                finished(item.name, ctx.adopt(item.section, item.figures), item.results)

    def wait_for(wanted: list[str]) -> None:
        # The lane's sections in ``wanted``, from the lane, or built here if it ended without them.
        assert lane is not None
        while lane.alive() and any(n in lane.pending() for n in wanted):
            ctx.section = lane.current or lane.pending()[0]  # what an interrupt now stops
            lane.receive(block=True)
            merge(lane)
        if lane.interrupted:  # interrupted by itself: the study stops as on its own interrupt
            ctx.section = lane.current or ctx.section
            raise KeyboardInterrupt
        for name in lane.pending() if any(n in lane.pending() for n in wanted) else []:
            raise_noted()
            finished(name, *build_section(ctx, name, lane.builds[name], out_dir))
            lane.taken(name)

    try:
        if "scene" in names:
            # The meshcat server takes about a second to start: launched now, it is ready when the
            # scene (the last section) needs it, instead of the study waiting for it there.
            ctx.cache[SCENE_SERVER] = launch_server()
        bar = tqdm(total=len(selected), desc="study", unit="section", disable=not progress)
        for name, build in here:
            ctx.section = name  # from here an interrupt is this section's, never a finished one's
            if lane is not None:
                lane.receive(block=False)
                merge(lane)
                wait_for([d for d in DEPENDS.get(name, ()) if d in lane.names])
            raise_noted()  # a stop signal whose raise Python dropped (in a finalizer) stops here
            finished(name, *build_section(ctx, name, build, out_dir))
        if lane is not None:
            wait_for(lane.names)
        # Every figure's file is complete before the final report embeds it.
        sections = ctx.embedded(in_order(), wait=True)
        write(out_dir / "report.html", title, sections)
    except KeyboardInterrupt:
        # Ctrl-C or SIGTERM: the finished sections of both lanes stay, and both files say the study stopped.
        other = None
        if lane is not None:
            lane.stop()
            merge(lane)
            other = lane.current if lane.current not in (None, ctx.section) else None
        kept = in_order()
        missing = [n for n in names if n not in done]
        reason = f"interrupted during the {ctx.section!r} section"
        if other is not None:
            reason += f" (and the {other!r} section beside it)"
        reason += f"; not run: {', '.join(missing)}"
        for interrupted in [n for n in (ctx.section, other) if n and n not in done]:
            ctx.sections.setdefault(interrupted, {"tables": {}, "figures": []}).update(
                title=interrupted, status="interrupted", error=reason, files=[]
            )
        note = Section("Interrupted", f"<p>{html.escape(reason)}.</p>", error=reason)
        writer.abort()  # the figures it did not confirm are drawn here
        write(out_dir / "report.html", f"{title}: INTERRUPTED", [note, *ctx.embedded(kept, wait=True)])
        in_order()
        kept_names = [n for n in names if n in done]
        path = out_dir / "results.json"
        _write_results(path, design, ctx, quick, versions, "interrupted", reason, kept_names)
        raise
    finally:
        if bar is not None:
            bar.close()
        if lane is not None:
            lane.stop()
        server = ctx.cache.pop(SCENE_SERVER, None)  # not taken by the scene: it failed or was not run
        if server is not None:
            stop_server(server)
    _write_results(out_dir / "results.json", design, ctx, quick, versions, "complete")
    return out_dir / "report.html", sections


def incomplete_title(title: str, done: int, total: int) -> str:
    """The title of a report written while the study still runs: it says so, and how far it got."""
    return f"{title} (INCOMPLETE: still running, {done} of {total} sections done)"


def _write_results(
    path: Path,
    design: Design,
    ctx: StudyContext,
    quick: bool,
    versions: dict[str, str],
    status: str,
    reason: str | None = None,
    done: list[str] | None = None,
) -> None:
    """Write ``results.json`` (atomically: a temporary file renamed over it).

    ``status`` is ``"running"`` while sections remain, ``"complete"`` at the end, or
    ``"interrupted"`` (with ``reason`` and the ``done`` sections) after Ctrl-C or SIGTERM.
    """
    document = {
        "puu_pin": __version__,
        "versions": versions,
        "status": status,
        **({"interrupted": {"reason": reason, "finished_sections": done}} if status == "interrupted" else {}),
        "units": "SI (m, rad, s, kg, N); a column or key naming mm or deg says so",
        "quick": quick,
        "design": design.to_dict(),
        "summary": ctx.results,
        "sections": ctx.sections,
    }
    write_text(path, json.dumps(document, indent=1, sort_keys=False), root=path.parent)


def writable_directory(out: str | Path) -> Path:
    """Create ``out`` if needed and prove it writable, before any work is done.

    Raises:
        OutputDirectoryError: When it cannot be created or written, with the reason.
    """
    path = Path(out)
    try:
        make_folder(path)
        with tempfile.TemporaryFile(dir=path):  # anonymous: no name a link could be planted at
            pass
    except OutputDirectoryError:
        raise
    except OSError as error:
        raise OutputDirectoryError(path, error.strerror or str(error)) from None
    return path


__all__ = ["SECTIONS", "frozen_heap", "one_blas_thread", "run_study", "writable_directory"]
