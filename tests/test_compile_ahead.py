"""The compile-ahead process: each kernel compiled in one process only, found in numba's disk cache."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from puu_pin.report import compile_ahead
from puu_pin.report.compile_ahead import KERNEL_MODULES, Ahead

# In a fresh process (the kernel modules not yet imported): start the process, then call each
# kernel by the route the study calls it, and report numba's cache hits and misses of each.
PROBE = """
import json, sys
import numpy as np
from puu_pin.report.compile_ahead import Ahead, KERNEL_MODULES
mode = sys.argv[1]
ahead = Ahead("2R1T")
started = ahead.pid is not None
if mode.startswith("killed") and started:
    ahead._process.kill()
if mode == "later" and started:  # the study reaches the kernels after the process has done them all
    ahead._process.wait(timeout=240)
finished = ahead.finish() if mode.endswith("finish") else None  # what the study does before its lane
running = ahead.running
from puu_pin import Design
from puu_pin.collision.bone_grid import DistanceGrid
from puu_pin.collision.segments import box_sdf, segment_convex_sdf
from puu_pin.kinematics import feasible
from puu_pin.kinematics.forward import NO_LEGS, NO_Q, compiled_pose
pending_before = sorted(ahead.pending)  # the kernel modules are imported on the first call only
mask = feasible(Design(), np.zeros(4), np.zeros(4), np.linspace(0.15, 0.25, 4))
segment_convex_sdf(np.zeros((3, 3)), np.ones((3, 3)), box_sdf, (0.02, 0.01, 0.01))
grid = DistanceGrid(sdf=np.ones((3, 3, 3), dtype=np.float32), origin=np.zeros(3), pitch=0.5, slack=0.1,
                    box_lo=np.zeros(3), box_hi=np.ones(3))
grid.part_bounds(np.full((2, 3, 3), 0.25), np.ones(3, dtype=bool))
pose = compiled_pose(Design(), np.full(3, 0.001), NO_LEGS, NO_Q)
pending_after = sorted(ahead.pending)
from puu_pin.collision import compiled_bone_grid, compiled_segments
from puu_pin.kinematics import compiled_inverse, compiled_scalar
kernels = [compiled_inverse.solve_2r1t, compiled_segments.search, compiled_bone_grid.part_bounds]
stats = [[sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values())] for k in kernels]
fk = compiled_scalar.solve_pose  # answered in Python (the kernel's bits): neither compiled nor loaded
fk_stats = [sum(fk.stats.cache_hits.values()), sum(fk.stats.cache_misses.values()), len(fk.overloads)]
if started:
    ahead._process.wait(timeout=120)
ahead.close()
print(json.dumps({"started": started, "stats": stats, "fk": fk_stats, "before": pending_before,
                  "after": pending_after, "finished": finished, "running": running,
                  "pose": list(pose), "mask": mask.tolist()}))
"""


def _run(tmp_path, mode: str = "normal", **env: str) -> dict:
    environ = {k: v for k, v in os.environ.items() if k != compile_ahead.ENV}
    environ.update(NUMBA_CACHE_DIR=str(tmp_path / "numba"), PUU_PIN_CACHE_DIR=str(tmp_path / "grids"), **env)
    command = [sys.executable, "-c", PROBE, mode]
    out = subprocess.run(command, env=environ, capture_output=True, text=True, check=True, timeout=300)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


@pytest.mark.skipif(_cores() < 2, reason="the process is started with two cores or more only")
def test_the_study_loads_what_the_process_compiled_and_compiles_nothing_twice(tmp_path):
    first = _run(tmp_path, "later")
    assert first["started"]
    assert first["before"] == sorted(KERNEL_MODULES)
    assert first["after"] == []  # every module's import waited for its line
    assert first["stats"] == [[1, 0]] * len(KERNEL_MODULES)  # loaded from numba's cache, not compiled
    assert first["fk"] == [0, 0, 0]  # the one-pose FK is not compiled for the study
    assert list((tmp_path / "grids").glob("compiled-*.stamp"))
    # The next study of this environment starts nothing (the stamp) and loads the same kernels.
    again = _run(tmp_path, "later")
    assert not again["started"]
    assert again["stats"] == [[1, 0]] * len(KERNEL_MODULES)
    assert again["fk"] == [0, 0, 0]
    assert again["pose"] == first["pose"] and again["mask"] == first["mask"]


@pytest.mark.skipif(_cores() < 2, reason="the process is started with two cores or more only")
def test_a_study_that_gets_there_first_compiles_the_module_itself_once(tmp_path):
    result = _run(tmp_path, "at once")  # the kernels called while the process is still starting
    assert result["started"]
    assert result["before"] == sorted(KERNEL_MODULES) and result["after"] == []
    assert all(hits + misses == 1 for hits, misses in result["stats"])  # compiled here, or loaded


@pytest.mark.skipif(_cores() < 2, reason="the process is started with two cores or more only")
def test_finish_waits_for_the_process_to_end_with_every_kernel_in_the_cache(tmp_path):
    result = _run(tmp_path, "finish")  # at once: the process has just started
    assert result["started"] and result["finished"] is True and result["running"] is False
    assert result["before"] == [] and result["after"] == []  # nothing left to wait for at the imports
    assert result["stats"][0] == [1, 0]  # the batch IK is the process's: loaded here
    assert all(hits + misses == 1 for hits, misses in result["stats"])  # the others: compiled by one
    assert list((tmp_path / "grids").glob("compiled-*.stamp"))
    assert _run(tmp_path, "finish")["finished"] is True  # no process: nothing to wait for


@pytest.mark.skipif(_cores() < 2, reason="the process is started with two cores or more only")
def test_finish_says_no_when_the_process_died(tmp_path):
    result = _run(tmp_path, "killed finish")
    assert result["started"] and result["finished"] is False and result["running"] is False
    assert result["after"] == []  # the imports then compile what is missing, here
    assert all(hits + misses == 1 for hits, misses in result["stats"])


def test_a_module_is_claimed_by_one_process_only(tmp_path):
    assert compile_ahead._claim(str(tmp_path), KERNEL_MODULES[0])
    assert not compile_ahead._claim(str(tmp_path), KERNEL_MODULES[0])  # the other process's answer
    assert compile_ahead._claim(str(tmp_path), KERNEL_MODULES[1])


@pytest.mark.skipif(_cores() < 2, reason="the process is started with two cores or more only")
def test_a_process_that_dies_leaves_the_compiling_to_the_study(tmp_path):
    result = _run(tmp_path, "killed")
    assert result["started"]
    assert result["after"] == []  # no import waits for a line that will not come
    hits_and_misses = result["stats"]
    assert all(hits + misses == 1 for hits, misses in hits_and_misses)  # each compiled or loaded once
    assert not list((tmp_path / "grids").glob("compiled-*.stamp"))


def test_nothing_is_started_when_switched_off_or_not_wanted(tmp_path, monkeypatch):
    monkeypatch.setenv("PUU_PIN_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv(compile_ahead.ENV, "0")
    assert Ahead("2R1T").pid is None
    monkeypatch.delenv(compile_ahead.ENV)
    assert Ahead("2R1T", wanted=False).pid is None
    monkeypatch.setenv("PUU_PIN_CACHE_DIR", "off")  # no disk cache: no stamp, nothing started
    assert Ahead("2R1T").pid is None
    monkeypatch.setenv("PUU_PIN_CACHE_DIR", str(tmp_path))
    for module in KERNEL_MODULES:  # a process that has the kernels already: nothing to compile
        __import__(module)
    ahead = Ahead("2R1T")
    assert ahead.pid is None and not ahead.pending
    ahead.close()


def test_the_process_compiles_in_the_studys_order_without_the_layers(tmp_path):
    """What the process runs: each module's line in :data:`KERNEL_MODULES`' order, no layer's ``__init__``."""
    code = (
        "import sys, importlib.util as u\n"
        f"spec = u.spec_from_file_location('puu_pin_compile_ahead', {compile_ahead.__file__!r})\n"
        "module = u.module_from_spec(spec)\n"
        "spec.loader.exec_module(module)\n"
        f"module.prepare('2R1T', {str(tmp_path)!r})\n"
        "print(' '.join(sorted(sys.modules)))\n"
    )
    environ = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    command = [sys.executable, "-P", "-c", code]
    out = subprocess.run(command, env=environ, capture_output=True, text=True, check=True, timeout=300)
    out = out.stdout.splitlines()
    assert out[:-1] == [f"ready {m}" for m in KERNEL_MODULES]
    modules = set(out[-1].split())
    assert set(KERNEL_MODULES) <= modules
    for heavy in ("puu_pin.robot", "puu_pin.dynamics", "trimesh", "scipy.ndimage", "matplotlib"):
        assert heavy not in modules, heavy
