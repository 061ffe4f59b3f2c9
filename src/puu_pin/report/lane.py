"""The study's second lane: a group of independent sections run in a forked process beside the rest.

The study's sections run one after the other in one process; on two cores that leaves one idle
for much of the run. :data:`LANE` names a group of sections that need nothing the others make
(:data:`DEPENDS` says who uses whose output; a test checks it against what each section reads
and writes), and :class:`Lane` runs them in a child forked after the imports, the robot and
what both processes load on first use (:func:`load_shared`), so none is paid twice, while the
study's process runs the others. Each finished section comes
back whole: its :class:`~puu_pin.report.html.Section` (its figures as the plot requests the
study's process hands to its figure process: the figure writer's threads and pipe stay the
parent's, and the child builds no figure), its ``results.json`` record, the
headline numbers it published and the ``ctx.cache`` entries it left (the drilling plan, which
the 3D scene reuses). The study merges them in report order, so
``report.html`` and ``results.json`` are the serial run's.

Where fork is not available (not Linux), on one core, or with ``PUU_PIN_STUDY_LANE=0``, the
study runs serial as before. In a fresh environment the lane is forked once the compile-ahead
process has ended (:meth:`puu_pin.report.compile_ahead.Ahead.finish`), and the study runs serial
when that process fails or is too slow. A child that dies without saying so has its unfinished sections run
by the study's process; one interrupted by itself makes the study stop; the study stops it on its
own interrupt (:meth:`Lane.stop`) and it never outlives the study (``PR_SET_PDEATHSIG``).
"""

from __future__ import annotations

import html
import multiprocessing
import os
import pickle
import shutil
import signal
import sys
import tempfile
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.sections import SCENE_SERVER
from puu_pin.stop_signals import unwrapped_interrupts

ENV = "PUU_PIN_STUDY_LANE"
"""Environment variable: ``0`` runs every section in the study's process."""

DEPENDS: dict[str, tuple[str, ...]] = {
    "drilling": ("scan",),  # ctx.cache["scan_plan"]: the plan into a CT's bone, when --ct
    "accuracy": ("drilling",),  # ctx.cache["plan"]: the error budget along the plan
    "scene": ("drilling",),  # ctx.cache["plan"]: the animation of the plan
}
"""For each section, the sections whose output it uses when they run (else it makes its own).

Every other section needs nothing another makes (tests/test_study_lane.py checks this table
against the ``ctx.cache`` entries each section reads and writes, and ``ctx.results`` is written
only). No section reads a file another wrote.
"""

LANE: tuple[str, ...] = ("scan", "drilling", "accuracy")
"""The sections run in the second process, in this order (closed under :data:`DEPENDS`).

About half of the sections' time (3.1 + 1.0 s of 11 s on a quiet machine; its figures are
built in the figure process): the accuracy section needs the plan and runs beside the section
that makes it; the 3D scene, last in the study's process and with the meshcat server the study
launched, gets the plan long before it needs it. A first split, the drilling and drilling-hole sections
here (5.8 s and seven figures), left this lane 6 s behind the other on the loaded machine
(docs/performance.md). Measured again with the lane's numba loaded before the fork: both
processes end their last sections within about 0.3 s of each other, and adding the sweeps,
kinematics or paper section here (or trading the accuracy section for the drilling hole)
leaves the lane 1-5 s behind.
"""

_STOP_WAIT_S = 5.0
"""How long :meth:`Lane.stop` waits for the child to end after SIGTERM before SIGKILL."""

Build = Callable[[StudyContext], Section]


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def lane_wanted(names: list[str]) -> bool:
    """Whether the selected sections ``names`` run in two lanes.

    True when fork exists (Linux), at least two cores are available to this process,
    ``PUU_PIN_STUDY_LANE`` is not ``0``, and both lanes have a section to run.
    """
    if os.environ.get(ENV, "1").strip() == "0" or not sys.platform.startswith("linux"):
        return False
    if "fork" not in multiprocessing.get_all_start_methods() or _cores() < 2:
        return False
    inside = [n for n in names if n in LANE]
    return bool(inside) and len(inside) < len(names)


def load_shared(ctx: StudyContext) -> None:
    """Load, before the fork, what the sections of both lanes load on first use.

    Measured (sys.modules of each process after each section, docs/performance.md): the only
    modules both lanes imported after the fork were numba and the kernel modules (0.15 s of CPU
    to import), and both loaded the batch IK kernel from numba's disk cache, the first kernel
    of each process and so 0.3 s (numba's code generator starts then; every later kernel loads
    in about 5 ms). Loaded here, once, both lanes have them. Called only when the lane is
    forked, so never while the compile-ahead process compiles; with an empty numba cache and no
    such process the kernel is compiled here once instead of in each lane.
    """
    import numpy as np

    from puu_pin.collision import compiled_bone_grid, compiled_segments  # noqa: F401  (both lanes)
    from puu_pin.kinematics import compiled_inverse, compiled_scalar  # noqa: F401  (both lanes)

    pose = np.zeros(1)
    try:
        with unwrapped_interrupts():
            compiled_inverse.solve_mask(ctx.robot.design, pose, pose, pose, True)
    except Exception:  # only a head start: a section that meets the failure reports it itself
        pass


def build_section(ctx: StudyContext, name: str, build: Build, out_dir: Path) -> tuple[Section, dict]:
    """Build one section, its failure included, and complete its ``results.json`` record.

    Returns:
        The section (``error`` set when it failed) and the headline numbers it published
        (``ctx.results`` entries added or changed).
    """
    ctx.section = name
    before = dict(ctx.results)
    try:
        with unwrapped_interrupts():  # a signal met inside a compiled kernel stops the study
            section = build(ctx)
    except Exception as error:  # a failed section must not lose the others
        detail = "".join(traceback.format_exception_only(type(error), error)).strip()
        section = Section(name, f"<pre>{html.escape(detail)}</pre>", error=detail)
    ctx.record().update(
        title=section.title,
        status="failed" if section.error else "ok",
        error=section.error,
        files=[str(f.relative_to(out_dir)) if f.is_relative_to(out_dir) else str(f) for f in section.files],
    )
    published = {k: v for k, v in ctx.results.items() if k not in before or before[k] is not v}
    return section, published


@dataclass
class Finished:
    """A section finished in the lane, as it comes back to the study's process."""

    name: str
    section: Section
    record: dict
    results: dict
    cache: dict = field(default_factory=dict)
    figures: dict = field(default_factory=dict)
    """The section's figures, for the study's figure writer (:meth:`StudyContext.adopt`)."""


def _die_with_parent(parent: int) -> None:
    """Have the kernel kill this process when its parent ends (Linux ``PR_SET_PDEATHSIG``)."""
    import ctypes

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent:  # it ended before the call
        os._exit(1)


def _child(
    connection, ctx: StudyContext, builds: list[tuple[str, Build]], out_dir: Path, parent: int, folder: str
) -> None:
    """The lane's process: build each section and send it back, then end.

    A finished section (megabytes: its embedded PNGs, the plan's scene) is pickled into a file
    of ``folder`` and only its name goes through the pipe, so the child never waits for the
    study to read a full pipe while it computes its own sections.
    """
    # A signal ends it at once: what it finished is with the parent already, which stops it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent(parent)
    # The figure writer's threads and pipe are the parent's: the figures go back with each section,
    # and the parent hands them to its figure process (none is built or drawn here).
    ctx.defer_figures()
    ctx.cache = {k: v for k, v in ctx.cache.items() if k != SCENE_SERVER}  # the parent's server
    try:
        for name, build in builds:
            connection.send(("start", name))
            cached = set(ctx.cache)
            section, published = build_section(ctx, name, build, out_dir)
            made = {k: v for k, v in ctx.cache.items() if k not in cached}
            path = Path(folder) / f"{name}.pickle"
            finished = Finished(name, section, ctx.sections[name], published, made, ctx.deferred_figures())
            with open(path, "wb") as handle:
                pickle.dump(finished, handle, protocol=5)
            connection.send(("done", str(path)))
    except BaseException as error:  # a KeyboardInterrupt of its own, or a section that does not pickle
        try:
            kind = "interrupted" if isinstance(error, KeyboardInterrupt) else "broken"
            connection.send((kind, ctx.section))
        except Exception:
            pass
    finally:
        connection.close()
        os._exit(0)  # no atexit, no finalizers: the parent's servers and writer are not this process's


class Lane:
    """The second lane of one study: its process, and the sections it sent back.

    Args:
        ctx: The study's context (the child gets a copy at the fork).
        builds: The lane's sections, in order.
        out_dir: The study's output directory.
    """

    def __init__(self, ctx: StudyContext, builds: list[tuple[str, Build]], out_dir: Path) -> None:
        self.names = [n for n, _ in builds]
        self.builds = dict(builds)
        self.current: str | None = None
        """The section the child is building (None before its first and after its last)."""
        self.finished: list[Finished] = []
        self.interrupted = False
        """The child stopped on an interrupt of its own."""
        self._delivered: set[str] = set()
        self._folder = tempfile.mkdtemp(prefix="puu-pin-lane-")
        fork = multiprocessing.get_context("fork")
        self._connection, child_end = fork.Pipe(duplex=False)
        self._process = fork.Process(
            target=_child,
            args=(child_end, ctx, builds, out_dir, os.getpid(), self._folder),
            name="puu-pin study lane",
            daemon=True,
        )
        self._process.start()
        child_end.close()
        self._open = True
        self.pid: int = self._process.pid
        """The child's process id."""

    def pending(self) -> list[str]:
        """The lane's sections not yet sent back, in order."""
        return [n for n in self.names if n not in self._delivered]

    def receive(self, block: bool) -> None:
        """Take what the child sent into :attr:`finished`; with ``block``, wait for one section.

        Returns at once when the child has ended (then :meth:`pending` is what it left).
        Each section is in :attr:`finished` as soon as it is read, so an interrupt loses none.
        """
        got = False
        while self._open and (self._connection.poll() or (block and not got)):
            try:
                kind, value = self._connection.recv()
                if kind == "done":
                    with open(value, "rb") as handle:
                        item = pickle.load(handle)
                    os.unlink(value)  # read: a kill -9 of the study leaves only what it had not read
            except Exception:  # ended, a truncated last message, or one cut by an interrupt here
                self._close()  # what it did not send is built by the study
                break
            if kind == "start":
                self.current = value
            elif kind == "done":
                self.current = None
                self._delivered.add(item.name)
                self.finished.append(item)
                got = True
            else:  # interrupted or broken: its current section is not done
                self.interrupted = kind == "interrupted"
                self._close()

    def taken(self, name: str) -> None:
        """Mark ``name`` as no longer pending (the study built it itself)."""
        self._delivered.add(name)

    def alive(self) -> bool:
        """Whether the child may still send sections."""
        return self._open

    def _close(self) -> None:
        # Once closed, the child is gone (joined) and its files removed.
        self._open = False
        self._connection.close()
        self._process.join(timeout=_STOP_WAIT_S)
        if self._process.is_alive():
            self._process.kill()
            self._process.join()
        self._process.close()
        shutil.rmtree(self._folder, ignore_errors=True)

    def stop(self) -> None:
        """End the child (SIGTERM, then SIGKILL), keeping the sections it finished before.

        Safe to call more than once; afterwards the child is gone.
        """
        if self._open and self._process.is_alive():
            self._process.terminate()
        while self._open:  # up to its end: what it sent before the signal
            self.receive(block=True)


def ordered(mapping: dict, order: list[str], parts: dict[str, dict] | None = None) -> dict:
    """``mapping`` rebuilt in report order: what a serial run inserts in that order.

    Args:
        mapping: By section (``parts`` None), or by headline key (then ``parts`` says which keys
            each section published).
        order: The sections in report order.
        parts: Per section, the headline numbers it published.
    """
    if parts is None:
        return {
            **{n: mapping[n] for n in order if n in mapping},
            **{k: v for k, v in mapping.items() if k not in order},
        }
    known = {k for p in parts.values() for k in p}
    result = {k: v for k, v in mapping.items() if k not in known}
    for name in order:
        result.update({k: mapping[k] for k in parts.get(name, {}) if k in mapping})
    return result


__all__ = [
    "DEPENDS",
    "ENV",
    "LANE",
    "Finished",
    "Lane",
    "build_section",
    "lane_wanted",
    "load_shared",
    "ordered",
]
