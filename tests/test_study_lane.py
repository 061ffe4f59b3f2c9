"""The study's second lane (report/lane.py): same files as serial, failures, interrupts, --only, one core."""

import base64
import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from puu_pin.cli.main import main
from puu_pin.report import lane as lane_module
from puu_pin.report import study as study_module
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.lane import DEPENDS, LANE, lane_wanted
from puu_pin.report.sections import SCENE_SERVER

NAMES = [n for n, _ in study_module.SECTIONS]
_UUID = re.compile(rb"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")
_B64 = re.compile(rb"base64,([A-Za-z0-9+/=]+)")
_WHEN = re.compile(rb"\d{4}-\d\d-\d\d \d\d:\d\d UTC|\(serial, [0-9.]+ s\)")  # the date, the sweep's time


def _masked(data: bytes) -> bytes:
    """A file's bytes with what differs from run to run masked: meshcat's object ids (uuid1:
    time-based), the report's date and the sweep's measured time; nested base64 decoded first."""

    def decoded(match: re.Match) -> bytes:
        return b"base64," + _masked(base64.b64decode(match.group(1)))

    return _B64.sub(decoded, _WHEN.sub(b"WHEN", _UUID.sub(b"U" * 36, data)))


class _RecordingCache(dict):
    """``ctx.cache`` that notes which section reads and writes which key."""

    def __init__(self, ctx, log):
        super().__init__()
        self._ctx, self._log = ctx, log

    def get(self, key, default=None):
        self._log.append((self._ctx.section, "read", key))
        return super().get(key, default)

    def __getitem__(self, key):
        self._log.append((self._ctx.section, "read", key))
        return super().__getitem__(key)

    def pop(self, key, *default):
        self._log.append((self._ctx.section, "read", key))
        return super().pop(key, *default)

    def __setitem__(self, key, value):
        self._log.append((self._ctx.section, "write", key))
        super().__setitem__(key, value)


def _pid_noting(log: Path):
    """SECTIONS with each builder noting the process it ran in."""

    def wrap(name, build):
        def noted(ctx):
            with open(log, "a") as handle:
                handle.write(f"{name} {os.getpid()}\n")
            return build(ctx)

        return noted

    return [(n, wrap(n, f)) for n, f in study_module.SECTIONS]


@pytest.fixture(scope="module")
def serial_and_laned(tmp_path_factory):
    """The quick study serial (its cache reads and writes recorded) and with the lane."""
    mp = pytest.MonkeyPatch()
    root = tmp_path_factory.mktemp("lane")
    log: list[tuple[str, str, str]] = []
    original = study_module.StudyContext

    def recording(*args, **kwargs):
        ctx = original(*args, **kwargs)
        ctx.cache = _RecordingCache(ctx, log)
        return ctx

    try:
        mp.setenv(lane_module.ENV, "0")
        mp.setattr(study_module, "StudyContext", recording)
        study_module.run_study(study_module.Design(), root / "serial", quick=True, progress=False)
        mp.undo()
        mp.setenv(lane_module.ENV, "1")
        mp.setattr(study_module, "SECTIONS", _pid_noting(root / "pids.txt"))
        study_module.run_study(study_module.Design(), root / "laned", quick=True, progress=False)
    finally:
        mp.undo()
    pids = dict(line.split() for line in (root / "pids.txt").read_text().splitlines())
    return root / "serial", root / "laned", log, pids


def test_the_dependency_table_names_every_section_whose_cache_entry_another_reads(serial_and_laned):
    *_, log, _pids = serial_and_laned
    writer = {}
    for section, op, key in log:
        if op == "write":
            writer.setdefault(key, section)
        elif key in writer and writer[key] != section and key != SCENE_SERVER:  # the study's own entry
            assert writer[key] in DEPENDS.get(section, ()), (section, key, writer[key])
    # the run saw the entries the table is about (scan_plan is written with --ct only)
    assert "plan" in writer and {"plan", "scan_plan"} <= {key for _s, op, key in log if op == "read"}
    # Every dependency comes earlier in the report, and the lane needs nothing the other lane makes.
    for section, needs in DEPENDS.items():
        assert all(NAMES.index(n) < NAMES.index(section) for n in needs), section
        if section in LANE:
            assert set(needs) <= set(LANE), section
    assert list(LANE) == [n for n in NAMES if n in LANE]


def test_the_lane_gives_the_serial_studys_files_in_the_same_order(serial_and_laned):
    serial, laned, _log, pids = serial_and_laned
    assert {pids[n] for n in LANE} != {pids["design"]} and len({pids[n] for n in LANE}) == 1
    assert all(pids[n] == pids["design"] for n in NAMES if n not in LANE)
    old, new = (json.loads((d / "results.json").read_text()) for d in (serial, laned))
    assert old == new and old["status"] == "complete"
    assert (
        list(old["summary"]) == list(new["summary"])
        and list(old["sections"]) == list(new["sections"]) == NAMES
    )
    files = sorted(str(p.relative_to(serial)) for p in serial.rglob("*") if p.is_file())
    assert files == sorted(str(p.relative_to(laned)) for p in laned.rglob("*") if p.is_file())
    for name in files:
        assert _masked((serial / name).read_bytes()) == _masked((laned / name).read_bytes()), name


def test_the_study_forks_with_what_both_lanes_load_and_without_the_scenes_meshcat(tmp_path):
    # A fresh process: what the study's imports bring before the fork, then load_shared.
    code = textwrap.dedent(
        f"""
        import sys
        from pathlib import Path
        from puu_pin.report import study
        from puu_pin.report.context import StudyContext
        from puu_pin.report.lane import load_shared
        print("meshcat" in sys.modules, "numba" in sys.modules)
        ctx = StudyContext(robot=study.Robot(study.Design()), out=Path({str(tmp_path)!r}), quick=True)
        load_shared(ctx)
        from puu_pin.kinematics import compiled_inverse as k
        loaded = bool(k.solve_2r1t.overloads or k.solve_3t.overloads)
        print("numba" in sys.modules, "meshcat" in sys.modules, loaded)
        """
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    # meshcat is the scene's alone (imported there, in the study's process); numba and the batch
    # IK kernel are loaded once for both lanes
    assert run.stdout.split() == ["False", "False", "True", "False", "True"], run.stdout


def _fake(title: str, value: float = 1.0):
    def build(ctx: StudyContext) -> Section:
        ctx.results[f"{ctx.section}_value"] = value
        return Section(title, ctx.table("t", ["a"], [[value]]))

    return build


def _failing(ctx):
    raise RuntimeError("late failure in the lane")


def test_lane_wanted_needs_two_cores_fork_both_lanes_and_no_switch_off(monkeypatch):
    assert lane_wanted(NAMES) and lane_wanted(["design", "accuracy"])
    assert not lane_wanted(["accuracy"]) and not lane_wanted(["design", "kinematics"])
    monkeypatch.setattr(lane_module.os, "sched_getaffinity", lambda pid: {0})
    assert not lane_wanted(NAMES)  # one core: serial
    monkeypatch.undo()
    monkeypatch.setenv(lane_module.ENV, "0")
    assert not lane_wanted(NAMES)
    monkeypatch.delenv(lane_module.ENV)
    monkeypatch.setattr(lane_module.multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    assert not lane_wanted(NAMES)  # no fork (macOS, Windows): serial


def test_a_failed_section_in_either_lane_is_reported_and_the_others_run(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(
        study_module,
        "SECTIONS",
        [
            ("design", _fake("Design")),
            ("assumptions", _failing),
            ("scan", _fake("Scan")),
            ("drilling", _failing),
            ("drilling_hole", _fake("Hole", 2.0)),
        ],
    )
    assert main(["study", "--out", str(tmp_path), "--quick", "--no-progress"]) == 1
    assert "2 section(s) failed" in capsys.readouterr().err
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["status"] == "complete"
    assert list(results["sections"]) == ["design", "assumptions", "scan", "drilling", "drilling_hole"]
    status = {n: r["status"] for n, r in results["sections"].items()}
    assert status == {
        "design": "ok",
        "assumptions": "failed",
        "scan": "ok",
        "drilling": "failed",
        "drilling_hole": "ok",
    }
    assert "late failure in the lane" in results["sections"]["drilling"]["error"]
    assert results["summary"] == {"design_value": 1.0, "scan_value": 1.0, "drilling_hole_value": 2.0}
    page = (tmp_path / "report.html").read_text()
    assert page.index("<h2>Design</h2>") < page.index("<h2>Scan</h2>") < page.index("<h2>Hole</h2>")


def test_only_runs_the_chosen_sections_in_both_lanes_and_shows_progress(tmp_path, monkeypatch, capsys):
    sections = [(n, _fake(n.title())) for n in NAMES]
    monkeypatch.setattr(study_module, "SECTIONS", sections)
    chosen = ["design", "drilling_hole", "scan", "accuracy"]
    only = [word for name in chosen for word in ("--only", name)]
    assert main(["study", "--out", str(tmp_path), "--quick", *only]) == 0
    assert "4/4" in capsys.readouterr().err  # one bar over both lanes
    results = json.loads((tmp_path / "results.json").read_text())
    assert list(results["sections"]) == ["design", "scan", "drilling_hole", "accuracy"]


def test_one_core_or_no_fork_runs_serial(tmp_path, monkeypatch):
    monkeypatch.setattr(lane_module.os, "sched_getaffinity", lambda pid: {0})
    log = tmp_path / "pids.txt"
    monkeypatch.setattr(study_module, "SECTIONS", _pid_noting(log))
    monkeypatch.setattr(
        study_module, "SECTIONS", [(n, b) for n, b in study_module.SECTIONS if n in ("design", "scan")]
    )
    study_module.run_study(study_module.Design(), tmp_path / "out", quick=True, progress=False)
    assert {line.split()[1] for line in log.read_text().splitlines()} == {str(os.getpid())}


class _CompilingAhead:
    """A compile-ahead process still compiling when the study starts; its end says ``ends``."""

    running, pid = True, 12345

    def __init__(self, ends: bool) -> None:
        self.ends, self.finished = ends, 0

    def finish(self) -> bool:
        self.finished += 1
        return self.ends


@pytest.mark.parametrize("ends", [True, False])
def test_a_fresh_environment_forks_the_lane_once_the_compile_ahead_process_ended(tmp_path, monkeypatch, ends):
    log = tmp_path / "pids.txt"
    monkeypatch.setattr(study_module, "SECTIONS", [("design", _fake("Design")), ("scan", _fake("Scan"))])
    monkeypatch.setattr(study_module, "SECTIONS", _pid_noting(log))
    ahead = _CompilingAhead(ends)
    study_module.run_study(study_module.Design(), tmp_path / "out", quick=True, progress=False, ahead=ahead)
    pids = dict(line.split() for line in log.read_text().splitlines())
    assert ahead.finished == 1  # waited for once, before the fork
    assert pids["design"] == str(os.getpid())
    assert (pids["scan"] != str(os.getpid())) is ends  # the lane when it ended well, else serial


def test_a_lane_that_dies_has_its_sections_built_by_the_study(tmp_path, monkeypatch):
    study_pid = os.getpid()

    def dies_in_the_lane(ctx):
        if os.getpid() != study_pid:
            os._exit(3)
        return _fake("Scan")(ctx)

    monkeypatch.setattr(
        study_module,
        "SECTIONS",
        [("design", _fake("Design")), ("scan", dies_in_the_lane), ("drilling", _fake("Drilling"))],
    )
    study_module.run_study(study_module.Design(), tmp_path, quick=True, progress=False)
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["status"] == "complete"
    assert {n: r["status"] for n, r in results["sections"].items()} == {
        "design": "ok",
        "scan": "ok",
        "drilling": "ok",
    }


def test_an_interrupt_inside_the_lane_stops_the_study_and_keeps_both_lanes_work(
    tmp_path, monkeypatch, capsys
):
    def assumptions(ctx):
        (tmp_path / "main-done").touch()
        return _fake("Assumptions")(ctx)

    def interrupted(ctx):  # once the study's own sections are done: then it waits for this one
        deadline = time.monotonic() + 60
        while not (tmp_path / "main-done").exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        raise KeyboardInterrupt

    monkeypatch.setattr(
        study_module,
        "SECTIONS",
        [
            ("design", _fake("Design")),
            ("scan", _fake("Scan")),
            ("assumptions", assumptions),
            ("drilling", interrupted),
        ],
    )
    assert main(["study", "--out", str(tmp_path), "--quick", "--no-progress"]) == 130
    assert capsys.readouterr().err.strip().splitlines() == ["puu-pin study: interrupted"]
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["status"] == "interrupted"
    assert results["interrupted"]["finished_sections"] == ["design", "scan", "assumptions"]
    assert "interrupted during the 'drilling' section; not run: drilling" in results["interrupted"]["reason"]
    assert results["sections"]["drilling"]["status"] == "interrupted"
    assert list(results["sections"]) == ["design", "scan", "assumptions", "drilling"]


def test_results_json_is_rewritten_with_the_lanes_sections_while_the_study_runs(tmp_path, monkeypatch):
    seen = {}

    def waits_for_the_lane(ctx):
        # drilling starts in the lane only once scan's section is sent: then it is in the pipe
        deadline = time.monotonic() + 60
        while not (tmp_path / "drilling-started").exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        return _fake("Assumptions")(ctx)

    def reads_the_results(ctx):
        seen.update(json.loads((tmp_path / "results.json").read_text()))
        return _fake("Kinematics")(ctx)

    def drilling(ctx):
        (tmp_path / "drilling-started").touch()
        return _fake("Drilling")(ctx)

    monkeypatch.setattr(
        study_module,
        "SECTIONS",
        [
            ("design", _fake("Design")),
            ("assumptions", waits_for_the_lane),
            ("kinematics", reads_the_results),
            ("scan", _fake("Scan")),
            ("drilling", drilling),
        ],
    )
    study_module.run_study(study_module.Design(), tmp_path, quick=True, progress=False)
    assert seen["status"] == "running"
    order = ["design", "assumptions", "kinematics", "scan", "drilling"]
    assert {"design", "assumptions", "scan"} <= set(seen["sections"]) and "kinematics" not in seen["sections"]
    assert list(seen["sections"]) == [n for n in order if n in seen["sections"]]  # report order
    assert list(seen["summary"])[:3] == ["design_value", "assumptions_value", "scan_value"]


_SCRIPT = """
import os, sys, time
from pathlib import Path
from puu_pin.cli.main import main
from puu_pin.report import study
from puu_pin.report.html import Section

out = Path(sys.argv[1])

def fast(ctx):
    return Section(ctx.section, ctx.table("t", ["a"], [[1.0]]))

def blocks(ctx):
    (out / f"{ctx.section}-{os.getpid()}.waiting").touch()
    while True:
        time.sleep(0.05)

study.SECTIONS = [
    ("design", fast), ("scan", fast), ("assumptions", blocks), ("drilling", blocks), ("drilling_hole", fast)
]
sys.exit(main(["study", "--out", str(out), "--quick", "--no-progress"]))
"""


def _gone(pid: int, timeout: float = 30.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with open(f"/proc/{pid}/stat") as stat:
                if stat.read().rsplit(")", 1)[1].split()[0] == "Z":
                    return True
        except OSError:
            return True
        time.sleep(0.02)
    return False


def _both_lanes_waiting(tmp_path, process) -> dict[str, int]:
    """Wait (on states, not a sleep) until both lanes block in their section: {section: pid}.

    The lane's scan is sent before its drilling, so the drilling section's marker means the
    lane has finished one section."""
    deadline = time.monotonic() + 120
    while len(list(tmp_path.glob("*.waiting"))) < 2 and process.poll() is None:
        if time.monotonic() > deadline:
            break
        time.sleep(0.02)
    return {p.name.split("-")[0]: int(p.stem.split("-")[1]) for p in tmp_path.glob("*.waiting")}


@pytest.mark.parametrize(
    ("signum", "status", "group"),
    [(signal.SIGINT, 130, True), (signal.SIGTERM, 143, False)],
    ids=["ctrl-c to the group", "SIGTERM to the study"],
)
def test_a_signal_stops_both_lanes_keeps_their_finished_sections_and_leaves_no_process(
    tmp_path, signum, status, group
):
    process = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(_SCRIPT), str(tmp_path)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        waiting = _both_lanes_waiting(tmp_path, process)
        assert set(waiting) == {"assumptions", "drilling"}, waiting
        assert waiting["drilling"] != process.pid == waiting["assumptions"]
        if group:
            os.killpg(process.pid, signum)  # as a terminal's Ctrl-C: every process of the group
        else:
            os.kill(process.pid, signum)
        err = process.communicate(timeout=60)[1]
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == status, err
    assert err.strip().splitlines() == ["puu-pin study: interrupted"], err
    assert _gone(waiting["drilling"]), "the lane's process outlived the study"
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["status"] == "interrupted"
    assert results["interrupted"]["finished_sections"] == ["design", "scan"]
    reason = results["interrupted"]["reason"]
    assert reason.startswith(
        "interrupted during the 'assumptions' section (and the 'drilling' section beside it)"
    )
    assert reason.endswith("not run: assumptions, drilling, drilling_hole")
    assert {n: r["status"] for n, r in results["sections"].items()} == {
        "design": "ok",
        "scan": "ok",
        "assumptions": "interrupted",
        "drilling": "interrupted",
    }
    page = (tmp_path / "report.html").read_text()
    assert "INTERRUPTED" in page and "<h2>scan</h2>" in page and "<h2>design</h2>" in page


def test_kill_9_of_the_study_ends_its_lane_too(tmp_path):
    process = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(_SCRIPT), str(tmp_path)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        lane = _both_lanes_waiting(tmp_path, process).get("drilling")
        assert len(list(tmp_path.glob("drilling-*.waiting"))) == 1 and lane != process.pid
        process.kill()
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert _gone(lane), "the lane's process outlived a killed study"
