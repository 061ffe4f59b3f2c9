"""Times every numba compilation of this process (loaded as ``sitecustomize``; bench only).

bench/bench_study.py ``--compile-table`` puts this folder first on ``PYTHONPATH`` of a study
and of its figure process. When ``numba.core.dispatcher`` is imported, ``Dispatcher.compile``
is wrapped: for each call that compiles or loads a signature it records the kernel, the
signature, whether numba's disk cache had it, the wall and CPU seconds (with the nested
compilations of the kernels it calls, and without them) and when it started (seconds after
this process started), and how long the study waited for the compile-ahead process
(``puu_pin.report.compile_ahead``) at each kernel module's import and for its end before the
study forks its lane (``Ahead.finish``), and each bone grid built
(``puu_pin.collision.grid_cache``'s ``distance_grid``). At exit the records go to
``$PUU_PIN_COMPILE_LOG/<pid>.json``, with the command line and whether numba was imported at all.
"""

from __future__ import annotations

import atexit
import importlib.abc
import importlib.machinery
import json
import os
import sys
import time

_START = time.perf_counter()
_RECORDS: list[dict] = []
_STACK: list[list[float]] = []  # per open compile: [nested wall, nested cpu]


def _wrap(dispatcher_module) -> None:
    original = dispatcher_module.Dispatcher.compile

    def compile(self, sig):
        hits, misses = sum(self._cache_hits.values()), sum(self._cache_misses.values())
        before = len(self.overloads)
        _STACK.append([0.0, 0.0])
        t0, c0 = time.perf_counter(), time.thread_time()
        try:
            return original(self, sig)
        finally:
            wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
            nested = _STACK.pop()
            if _STACK:
                _STACK[-1][0] += wall
                _STACK[-1][1] += cpu
            if len(self.overloads) > before:
                _RECORDS.append(
                    {
                        "kernel": f"{self.py_func.__module__}.{self.py_func.__qualname__}",
                        "signature": str(sig),
                        "cache": "hit" if sum(self._cache_hits.values()) > hits else
                        ("miss" if sum(self._cache_misses.values()) > misses else "?"),
                        "start": t0 - _START,
                        "wall": wall,
                        "cpu": cpu,
                        "own_wall": wall - nested[0],
                        "own_cpu": cpu - nested[1],
                        "depth": len(_STACK),
                    }
                )

    dispatcher_module.Dispatcher.compile = compile


_WAITS: list[dict] = []


def _wrap_ahead(ahead_module) -> None:
    original = ahead_module.Ahead.wait

    def wait(self, module):
        t0 = time.perf_counter()
        ready = original(self, module)
        wall = time.perf_counter() - t0
        _WAITS.append({"module": module, "start": t0 - _START, "wall": wall, "ready": ready})
        return ready

    ahead_module.Ahead.wait = wait
    finish = ahead_module.Ahead.finish

    def finished(self):
        t0 = time.perf_counter()
        ready = finish(self)
        wall = time.perf_counter() - t0
        _WAITS.append({"module": "the process's end (before the lane)", "start": t0 - _START, "wall": wall,
                       "ready": ready})
        return ready

    ahead_module.Ahead.finish = finished


_GRIDS: list[dict] = []


def _wrap_grid_cache(grid_cache_module) -> None:
    original = grid_cache_module.distance_grid

    def distance_grid(mesh, *args, **kwargs):
        t0, c0 = time.perf_counter(), time.thread_time()
        try:
            return original(mesh, *args, **kwargs)
        finally:
            wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
            _GRIDS.append({"start": t0 - _START, "wall": wall, "cpu": cpu})

    grid_cache_module.distance_grid = distance_grid


_WRAPPERS = {
    "numba.core.dispatcher": _wrap,
    "puu_pin.report.compile_ahead": _wrap_ahead,
    "puu_pin.collision.grid_cache": _wrap_grid_cache,
}


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name not in _WRAPPERS:
            return None
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None:
            return spec
        loader = spec.loader
        exec_module = loader.exec_module

        def exec_and_wrap(module):
            exec_module(module)
            _WRAPPERS[name](module)

        loader.exec_module = exec_and_wrap
        return spec


sys.meta_path.insert(0, _Finder())


@atexit.register
def _dump() -> None:
    folder = os.environ.get("PUU_PIN_COMPILE_LOG")
    if not folder:
        return
    with open(os.path.join(folder, f"{os.getpid()}.json"), "w") as handle:
        json.dump(
            {
                "argv": sys.argv,
                "command": getattr(sys, "orig_argv", sys.argv),
                "waits": _WAITS,
                "grids": _GRIDS,
                "cpu": time.process_time(),
                "numba": "numba" in sys.modules,
                "seconds": time.perf_counter() - _START,
                "records": _RECORDS,
            },
            handle,
        )
