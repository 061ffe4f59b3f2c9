"""A first study's numba kernels compiled by a second process, each by one process.

With an empty numba cache a quick study compiles its kernels on first use, several seconds of
CPU (listed in docs/performance.md). numba's compiler is mostly Python and keeps the GIL (a
thread compiling leaves the main thread a quarter of its speed), so a thread would not overlap
it. :class:`Ahead` starts one process that compiles the kernels of :data:`KERNEL_MODULES`
through their public routes, with the argument types the study passes (the batch IK first, then
the golden search and the grid bounds); numba writes each into its disk cache (every kernel is
``cache=True``) and the process then prints ``ready <module>``. The process imports only what
those routes need: ``puu_pin`` and the subpackages of :data:`BARE_PACKAGES` are made importable
without running their ``__init__`` (every layer, Pinocchio's robot, coal, trimesh: about 1.2 s
of CPU), so it starts compiling about half a second after it starts, early enough to have the
batch IK, which the study needs about two seconds in.

Each module is claimed by whichever process gets to it first (a file created with ``O_EXCL`` in
a folder of this study). Until its first import of one of these modules the study computes; at
that import (the kernels are imported on their first call only) a module the process has
claimed is waited for (its line), so numba finds its kernels in the disk cache when the study
first calls them, and a module the process has not reached is claimed by the study, which
compiles it, and skipped by the process. So no kernel is compiled twice, and the study waits at
most for the module the process is on. If the process fails, ends without the line or takes
longer than :data:`WAIT_S`, the study compiles that module's kernels itself, as without this
process. (The default bone's distance grid is not built here: it ships with the package,
:mod:`puu_pin.collision.grid_cache`.)

Started only when the study runs every section, at least two cores are available, no stamp
says it was done for these sources, this numba and Python and this numba cache folder, and
``PUU_PIN_COMPILE_AHEAD`` is not ``0``. The stamp is written by the process when it is done;
:meth:`Ahead.close` ends the process with the study. A stale stamp (a numba cache emptied by
hand) only means the study compiles its kernels itself.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.abc
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ENV = "PUU_PIN_COMPILE_AHEAD"
"""Set to ``0`` to switch the process off."""

KERNEL_MODULES = (
    "puu_pin.kinematics.compiled_inverse",
    "puu_pin.collision.compiled_segments",
    "puu_pin.collision.compiled_bone_grid",
)
"""The modules whose kernels a quick study needs, in the order the process compiles them.

The batch IK first (the kinematics section, a fifth of the way in), then the golden search and
the grid bounds (0.7 and 0.4 s of CPU; needed a third of the way in). The one-pose FK
(``kinematics.compiled_scalar``, about 2 s) is not compiled for the study: while numba's cache
lacks it, a process answers its first calls with the kernel's copy in Python floats (the same
bits, :func:`puu_pin.kinematics.forward.compiled_pose`), and a quick study makes three.
Measured in docs/performance.md ("The cold start (issue 22, fifth round)" and "sixth
round")."""

BARE_PACKAGES = ("puu_pin", "puu_pin.kinematics", "puu_pin.collision")
"""The packages the process imports modules of without running their ``__init__``."""

WAIT_S = 30.0
"""The longest the study waits for a module the process is compiling before it compiles it too [s]."""

READY, FAILED = "ready", "failed"
_SELF = Path(__file__)
_PACKAGE = _SELF.parents[1]


def _stamp_path() -> Path | None:
    """The stamp of this environment, in the grid cache folder (None: no disk cache, no stamp)."""
    from importlib.metadata import PackageNotFoundError, version

    from puu_pin.cache_folder import cache_dir  # stdlib only: no layer imported for the stamp

    folder = cache_dir()
    if folder is None:
        return None
    try:
        numba_version = version("numba")
    except PackageNotFoundError:
        return None
    digest = hashlib.sha256()
    for name in KERNEL_MODULES:
        path = _PACKAGE.joinpath(*name.split(".")[1:]).with_suffix(".py")
        digest.update(name.encode())
        digest.update(path.read_bytes() if path.exists() else b"")
    digest.update(f"{sys.version}|{numba_version}|{os.environ.get('NUMBA_CACHE_DIR', '')}".encode())
    return folder / f"compiled-{digest.hexdigest()[:24]}.stamp"


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _claim(folder: str, module: str) -> bool:
    """Claim ``module`` for this process: True if no other process has (atomic, ``O_EXCL``)."""
    try:
        os.close(os.open(os.path.join(folder, module), os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600))
    except FileExistsError:
        return False
    return True


def _bare_packages() -> None:
    """Make :data:`BARE_PACKAGES` importable as folders only (their ``__init__`` not run).

    The kernels' modules and the routes to them import numpy, numba and a few modules of their
    own layer, by module path; the packages' ``__init__`` would import every layer. The modules
    keep their names and files, so numba's disk cache holds their kernels under the same keys
    as in the study's process.
    """
    import importlib.machinery
    import importlib.util

    for name in BARE_PACKAGES:
        if name in sys.modules:
            continue
        spec = importlib.machinery.ModuleSpec(name, None, is_package=True)
        spec.submodule_search_locations = [str(_PACKAGE.joinpath(*name.split(".")[1:]))]
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        parent, _, child = name.rpartition(".")
        if parent:
            setattr(sys.modules[parent], child, module)


def prepare(mobility: str, claims: str) -> None:
    """Compile every kernel of :data:`KERNEL_MODULES`, in that order.

    What the process runs. Each module's kernels are called through the route the study calls
    them by, with the argument types it passes (one signature each), for a design of
    ``mobility``, and ``ready <module>`` is printed. A module the study has claimed (in the
    folder ``claims``) is skipped; for a step that fails ``failed <module>`` is printed, and the
    study compiles it then.
    """
    _bare_packages()
    for module, step in _steps(mobility).items():
        try:
            if not _claim(claims, module):
                continue  # the study got there first and compiles it
        except OSError:  # the claims folder is gone: the study has ended
            return
        try:
            step()
        except Exception:  # the study compiles what this could not
            print(FAILED, module, flush=True)
            continue
        print(READY, module, flush=True)


def _steps(mobility: str) -> dict:
    """For each module of :data:`KERNEL_MODULES`, in order, the call that compiles its kernels.

    Each calls the kernels through the route the study calls them by, with the argument types
    it passes, for a design of ``mobility``.
    """
    import numpy as np

    from puu_pin.design import Design

    design = Design(mobility=mobility)

    def inverse() -> None:
        from puu_pin.kinematics.compiled_inverse import solve_mask

        flat = np.zeros(2)
        solve_mask(design, flat, flat, flat, True)

    def segments() -> None:
        from puu_pin.collision.segments import box_sdf, segment_convex_sdf

        segment_convex_sdf(np.zeros((2, 3)), np.ones((2, 3)), box_sdf, (0.01, 0.01, 0.01))

    def bone_grid() -> None:
        from puu_pin.collision.bone_grid import DistanceGrid

        grid = DistanceGrid(
            sdf=np.zeros((2, 2, 2), dtype=np.float32), origin=np.zeros(3), pitch=1.0, slack=0.0,
            box_lo=np.zeros(3), box_hi=np.ones(3),
        )
        grid.part_bounds(np.full((1, 2, 3), 0.5), np.ones(2, dtype=bool))

    return dict(zip(KERNEL_MODULES, (inverse, segments, bone_grid), strict=True))


class _WaitOnImport(importlib.abc.MetaPathFinder):
    """Holds the first import of a module the process is compiling until it is ready."""

    def __init__(self, ahead: Ahead) -> None:
        self._ahead = ahead

    def find_spec(self, name, path=None, target=None):
        if name in self._ahead.pending:
            self._ahead.wait(name)
        return None  # the usual finders import it


class Ahead:
    """The compile-ahead process of one study (or none); :meth:`close` ends it.

    Args:
        mobility: The study design's mobility (the design its kernels are called for).
        wanted: Whether the study would use it (all sections); False starts nothing.
    """

    def __init__(self, mobility: str, wanted: bool = True) -> None:
        self._process: subprocess.Popen | None = None
        self._finder: _WaitOnImport | None = None
        self.pending: set[str] = set()
        self._buffer = b""
        self._claims: str | None = None
        self._mobility = mobility
        if not wanted or os.environ.get(ENV, "1").strip() == "0" or _cores() < 2:
            return
        stamp = _stamp_path()
        todo = [m for m in KERNEL_MODULES if m not in sys.modules]
        if stamp is None or stamp.exists() or not todo:
            return
        self._claims = tempfile.mkdtemp(prefix="puu-pin-compile-")
        code = (
            "import pathlib, importlib.util as u\n"
            f"spec = u.spec_from_file_location('puu_pin_compile_ahead', {str(_SELF)!r})\n"
            "module = u.module_from_spec(spec)\n"
            "spec.loader.exec_module(module)\n"
            f"module.prepare({mobility!r}, {self._claims!r})\n"
            f"stamp = pathlib.Path({str(stamp)!r})\n"
            "stamp.parent.mkdir(parents=True, exist_ok=True)\n"
            "stamp.touch()\n"
        )
        safe_path = ["-P"] if sys.version_info >= (3, 11) else []
        try:
            self._process = subprocess.Popen(
                [sys.executable, *safe_path, "-c", code],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
            )
        except OSError:  # no process: the study compiles what it needs itself
            self._process = None
            shutil.rmtree(self._claims, ignore_errors=True)
            return
        self.pending = set(todo)
        self._finder = _WaitOnImport(self)
        sys.meta_path.insert(0, self._finder)

    @property
    def pid(self) -> int | None:
        """The process id, or None when none was started."""
        return None if self._process is None else self._process.pid

    @property
    def running(self) -> bool:
        """Whether the process is still compiling (it has not ended)."""
        return self._process is not None and self._process.poll() is None

    def wait(self, module: str) -> bool:
        """Wait until ``module``'s kernels are in numba's cache; False if this process compiles them.

        A module the other process has not claimed is claimed here (False at once). Whatever the
        outcome, ``module`` is no longer pending: its import goes on.
        """
        assert self._process is not None and self._process.stdout is not None and self._claims
        try:
            mine = _claim(self._claims, module)
        except OSError:  # no claims folder: compile it here
            mine = True
        if mine:
            self.pending.discard(module)
            return False
        deadline = time.monotonic() + WAIT_S
        while module in self.pending:
            chunk = self._read(deadline)
            if not chunk:  # ended, or too slow: what is left is compiled by the study
                self.pending.clear()
                return False
            if module in self._take(chunk):
                return False
        return True

    def finish(self) -> bool:
        """Wait until the process has ended; True if it did with every kernel it took ready.

        The study calls it before it forks its second lane (:mod:`puu_pin.report.lane`), which
        would share this object's pipe and claims: forked after the process, both lanes load the
        kernels from numba's disk cache. While it waits this process compiles the modules after
        the first that the other has not claimed yet (from the last), so that the two compile at
        once; with three kernels (about 2 s of CPU) the wait ends about when the study would have
        waited for the batch IK. False when a kernel failed, the process died, or :data:`WAIT_S`
        passed: the study then runs serial, as without this.
        """
        if self._process is None:
            return True
        deadline = time.monotonic() + WAIT_S
        # Meanwhile this process compiles the modules the other has not reached, from the last
        # (it goes from the first): the two compile at once instead of one after the other. The
        # first (the batch IK, the largest) stays the other's even before it has claimed it.
        steps = _steps(self._mobility)
        for module in reversed(KERNEL_MODULES[1:]):
            try:
                if module not in self.pending or not _claim(self._claims, module):
                    break  # the process has it, and every module before it
            except OSError:
                break
            self.pending.discard(module)
            with contextlib.suppress(Exception):  # else its first call compiles it, as without this
                steps[module]()
        failed: set[str] = set()
        while chunk := self._read(deadline):
            failed |= self._take(chunk)
        if self._process.poll() is None:  # too slow: it goes on, and imports wait as before
            return False
        return not failed and self._process.returncode == 0 and not self.pending

    def _read(self, deadline: float) -> bytes:
        """The process's next output, b"" when it has ended or ``deadline`` (monotonic) passed."""
        assert self._process is not None and self._process.stdout is not None
        stream = self._process.stdout
        left = deadline - time.monotonic()
        readable = select.select([stream], [], [], left)[0] if left > 0 else []
        chunk = os.read(stream.fileno(), 4096) if readable else b""
        if not chunk and readable:  # the end of its output: it has ended or is ending
            with contextlib.suppress(subprocess.TimeoutExpired):
                self._process.wait(timeout=max(deadline - time.monotonic(), 0.1))
        return chunk

    def _take(self, chunk: bytes) -> set[str]:
        """Note the modules ``chunk`` completes as no longer pending; returns those that failed."""
        self._buffer += chunk
        *lines, self._buffer = self._buffer.split(b"\n")
        failed = set()
        for line in lines:
            word, _, name = line.decode(errors="replace").partition(" ")
            if word in (READY, FAILED):
                self.pending.discard(name.strip())
            if word == FAILED:
                failed.add(name.strip())
        return failed

    def close(self) -> None:
        """Stop holding imports, end the process (finished or not) and wait for it."""
        self.pending.clear()
        if self._finder is not None and self._finder in sys.meta_path:
            sys.meta_path.remove(self._finder)
        self._finder = None
        if self._process is None:
            return
        if self._process.poll() is None:
            self._process.kill()
        self._process.wait()
        if self._process.stdout is not None:
            self._process.stdout.close()
        if self._claims is not None:
            shutil.rmtree(self._claims, ignore_errors=True)


__all__ = ["BARE_PACKAGES", "ENV", "KERNEL_MODULES", "WAIT_S", "Ahead", "prepare"]
