"""The one-pose FK kernel's copy in Python floats: the kernel's bits, and when a process uses which.

``scalar.solve_pose`` answers the first one-pose calls of a process whose numba cache lacks the
kernel (``forward.compiled_pose``), so it must give what ``compiled_scalar.solve_pose`` gives:
the same status, the same pose and configuration bits, on every kind of pose.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import puu_pin
from puu_pin.design import Design
from puu_pin.exceptions import KinematicsError, UnreachablePoseError
from puu_pin.kinematics import compiled_scalar, forward, scalar
from puu_pin.kinematics.legs import BRANCH, REACH

SETTINGS = (forward.TOLERANCE, forward.MAX_ITERATIONS, forward.MAX_ANGLE_STEP)
LEG_Q = np.arange(15, dtype=np.int64).reshape(3, 5)


def _both(design: Design, d: np.ndarray, settings=SETTINGS, nq: int = 15):
    """(status, pose, q) of the kernel and of the copy, from the same sentinel-filled outputs."""
    p = compiled_scalar.fk_parameters(design, forward._home_inverse_jacobian(design))
    out = []
    for solve in (compiled_scalar.solve_pose, lambda *a: scalar.solve_pose(design, *a)):
        pose, q = np.full(6, -7.0), np.full(nq, -7.0)
        status = solve(p, d, LEG_Q, pose, q, *settings)
        out.append((status, pose, q))
    return out


def _failure(design: Design, d: np.ndarray) -> str:
    """What the Python route says of a pose the kernel leaves to it."""
    try:
        forward._fk_single(design, d, None, "raise", True)
    except UnreachablePoseError as error:
        return "U-joint" if "U-joint" in str(error) else "stroke" if "stroke" in str(error) else str(error)
    except KinematicsError:
        return "no convergence"
    return "solved by the continuation"


@pytest.fixture
def leg_codes(monkeypatch):
    """The codes of every leg solve of the Newton iterates (scalar.legs_2r1t / legs_3t), as a set."""
    seen: set[int] = set()
    for name in ("legs_2r1t", "legs_3t"):
        original = getattr(scalar, name)

        def recording(*args, _original=original, **kwargs):
            out = _original(*args, **kwargs)
            seen.add(out[1])
            return out

        monkeypatch.setattr(scalar, name, recording)
    return seen


DESIGNS = {
    "2R1T": Design(),
    "3T": Design(mobility="3T"),
    "2R1T tight joints": Design(proximal_u_limit=0.35, distal_u_limit=0.35),
    "3T tight joints": Design(mobility="3T", proximal_u_limit=0.3, distal_u_limit=0.3),
    "2R1T long stroke": Design(stroke=0.12),
    "3T long stroke": Design(mobility="3T", stroke=0.12),
}


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_the_copy_gives_the_kernels_bits(name, leg_codes):
    """Thousands of random displacements inside and beyond the stroke: the same status and bits."""
    design = DESIGNS[name]
    rng = np.random.default_rng(sum(map(ord, name)))
    d_all = np.concatenate(
        [rng.uniform(-0.6, 0.6, (2000, 3)), rng.uniform(-1.2, 1.2, (1000, 3))]
    ) * design.stroke
    statuses = {scalar.SOLVED: 0, scalar.FALLBACK: 0, scalar.UNDECIDED: 0}
    reasons: set[str] = set()
    for k, d in enumerate(d_all):
        (ks, kpose, kq), (ps, ppose, pq) = _both(design, d)
        statuses[ps] += 1
        if ps == scalar.UNDECIDED:  # the kernel decides these
            continue
        assert ps == ks, d
        assert ppose.tobytes() == kpose.tobytes(), d  # bit for bit, the sign of zeros included
        assert pq.tobytes() == kq.tobytes(), d
        if ps == scalar.FALLBACK and k % 5 == 0:  # a sample (the Python route takes milliseconds)
            reasons.add(_failure(design, d))
    assert statuses[scalar.SOLVED] > 200 and statuses[scalar.FALLBACK] > 200, statuses
    assert statuses[scalar.UNDECIDED] == 0, statuses
    assert {"stroke", "no convergence"} <= reasons, reasons
    if name.startswith("3T") or "long" in name:
        assert REACH in leg_codes  # Newton iterates where a leg misses its rail
    if "tight" in name:
        assert "U-joint" in reasons, reasons


def test_edges_and_newton_settings():
    """Limits met exactly, one bit beyond, non-finite input, signed zeros; unconverged settings."""
    design = DESIGNS["2R1T long stroke"]
    stroke = design.stroke
    rng = np.random.default_rng(3)
    cases = [
        np.zeros(3),
        np.array([-0.0, -0.0, -0.0]),
        np.full(3, stroke),  # at the stroke exactly (the platform raised): allowed
        np.array([stroke, stroke, np.nextafter(stroke, 1.0)]),  # one bit beyond
        np.array([np.nan, 0.0, 0.0]),
        np.array([0.0, np.inf, 0.0]),
        np.array([0.0, 0.0, -np.inf]),
    ]
    kinds = []
    for d in cases:
        (ks, kpose, kq), (ps, ppose, pq) = _both(design, d)
        assert ps == ks and ppose.tobytes() == kpose.tobytes() and pq.tobytes() == kq.tobytes(), d
        kinds.append(ks)
    assert kinds[:4] == [scalar.SOLVED] * 3 + [scalar.FALLBACK] and set(kinds[4:]) == {scalar.FALLBACK}
    # Newton settings that leave it unconverged, and the configuration left empty
    for settings in ((0.0, 40, 0.25), (1e-13, 1, 0.25), (1e-13, 0, 0.25), (1e-13, 3, 0.01), (1e-9, 2, 0.25)):
        for d in rng.uniform(-0.3 * stroke, 0.3 * stroke, (50, 3)):
            for nq in (0, 15):
                (ks, kpose, kq), (ps, ppose, pq) = _both(design, d, settings, nq)
                assert ps == ks and ppose.tobytes() == kpose.tobytes() and pq.tobytes() == kq.tobytes()


def test_iterates_off_the_home_branch(leg_codes):
    """Angle steps capped at 3 rad instead of 0.25 take Newton past cos(alpha) + cos(beta) = 0."""
    design = Design()
    rng = np.random.default_rng(5)
    seen = {scalar.SOLVED: 0, scalar.FALLBACK: 0, scalar.UNDECIDED: 0}
    for d in rng.uniform(-design.stroke, design.stroke, (800, 3)):
        (ks, kpose, kq), (ps, ppose, pq) = _both(design, d, (1e-13, 40, 3.0))
        seen[ps] += 1
        if ps == scalar.UNDECIDED:
            continue
        assert ps == ks and ppose.tobytes() == kpose.tobytes() and pq.tobytes() == kq.tobytes(), d
    assert seen[scalar.SOLVED] > 200 and seen[scalar.FALLBACK] > 200, seen
    assert BRANCH in leg_codes and REACH in leg_codes


def test_an_undecided_pose_is_given_to_the_kernel(monkeypatch):
    """Where Python floats raise (a zero division, cos of an infinity) the kernel answers, and stays."""
    design = Design()
    p = compiled_scalar.fk_parameters(design, forward._home_inverse_jacobian(design))
    pose = np.empty(6)
    nan_seed = p.copy()
    nan_seed[8] = np.inf  # a home at an infinite angle: math.cos raises where numba gives NaN
    status = scalar.solve_pose(design, nan_seed, np.zeros(3), LEG_Q, pose, np.empty(0), *SETTINGS)
    assert status == scalar.UNDECIDED
    assert compiled_scalar.solve_pose(nan_seed, np.zeros(3), LEG_Q, pose, np.empty(0), *SETTINGS) == 1
    route = forward._Route()
    monkeypatch.setattr(forward, "_ROUTE", route)
    monkeypatch.setattr(compiled_scalar, "in_disk_cache", lambda *args: False)
    d = np.array([0.004, -0.002, 0.001])
    first = forward.compiled_pose(design, d, forward.NO_LEGS, forward.NO_Q)
    assert route.kernel is None and route.python_calls == 1  # answered in Python
    monkeypatch.setattr(scalar, "solve_pose", lambda *args: scalar.UNDECIDED)
    again = forward.compiled_pose(design, d, forward.NO_LEGS, forward.NO_Q)
    assert route.kernel is compiled_scalar.solve_pose
    assert again.tobytes() == first.tobytes()


def test_a_process_compiles_the_kernel_after_enough_python_answers(monkeypatch):
    route = forward._Route()
    monkeypatch.setattr(forward, "_ROUTE", route)
    monkeypatch.setattr(forward, "COMPILE_AFTER", 5)
    monkeypatch.setattr(compiled_scalar, "in_disk_cache", lambda *args: False)
    robot = puu_pin.load()
    d = np.array([0.003, 0.001, -0.002])
    poses = [robot.fk(d) for _ in range(5)]
    assert route.kernel is None and route.python_calls == 5
    last = robot.fk(d)
    assert route.kernel is compiled_scalar.solve_pose
    fields = ("x", "y", "z", "alpha", "beta", "gamma")
    assert all(float(getattr(p, f)) == float(getattr(last, f)) for p in poses for f in fields)


# In a fresh process with the numba cache given: one Robot.fk, one configuration; what was compiled.
PROBE = """
import json, sys
import numpy as np
import puu_pin
from puu_pin.kinematics import compiled_scalar, forward
robot = puu_pin.load(mobility=sys.argv[1])
d = np.array([0.004, -0.003, 0.002])
pose = robot.fk(d)
q = robot.configuration(d)
fk = compiled_scalar.solve_pose
out = {"overloads": len(fk.overloads), "python_calls": forward._ROUTE.python_calls,
       "pose": [float(getattr(pose, f)).hex() for f in ("x", "y", "z", "alpha", "beta", "gamma")],
       "q": [v.hex() for v in q.tolist()]}
if sys.argv[2] == "compile":
    p = compiled_scalar.fk_parameters(robot.design, forward._home_inverse_jacobian(robot.design))
    kpose, kq = np.empty(6), np.empty(robot.model.nq)
    assert fk(p, d, robot.mechanism.leg_q, kpose, kq, *forward.compiled_pose_kernel(robot.design)[2:]) == 0
    out["kernel_q"] = [v.hex() for v in kq.tolist()]
out.update(hits=sum(fk.stats.cache_hits.values()), misses=sum(fk.stats.cache_misses.values()))
print(json.dumps(out))
"""


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
def test_an_empty_cache_answers_in_python_and_a_filled_one_loads_the_kernel(tmp_path, mobility):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}

    def run(mode: str) -> dict:
        command = [sys.executable, "-c", PROBE, mobility, mode]
        out = subprocess.run(command, env=env, capture_output=True, text=True, check=True, timeout=300)
        return json.loads(out.stdout.strip().splitlines()[-1])

    fresh = run("compile")  # Python answers, then the kernel compiled (into the cache) to compare
    assert fresh["python_calls"] == 2 and fresh["overloads"] == 0  # nothing compiled for them
    assert fresh["hits"] == 0 and fresh["misses"] == 1  # then compiled once, here
    assert fresh["q"] == fresh["kernel_q"]
    cached = run("plain")  # the kernel is in the cache now: used from the first call, loaded
    assert cached["python_calls"] == 0 and cached["overloads"] == 1
    assert cached["hits"] == 1 and cached["misses"] == 0
    assert cached["pose"] == fresh["pose"] and cached["q"] == fresh["q"]
