"""Ctrl-C and SIGTERM end every command with one line and 128 + signal; the study keeps its work."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from cli_fuzz_table import BASE
from support import child_processes

from puu_pin.cli.command import Command
from puu_pin.cli.main import COMMANDS, main
from puu_pin.report import study as study_module


def _interrupting_sections(monkeypatch):
    def stop(ctx):
        raise KeyboardInterrupt

    sections = dict(study_module.SECTIONS)
    monkeypatch.setattr(
        study_module,
        "SECTIONS",
        [("design", sections["design"]), ("kinematics", stop), ("assumptions", sections["assumptions"])],
    )


def test_an_interrupted_study_marks_report_and_results_and_keeps_the_finished_sections(
    tmp_path, monkeypatch, capsys
):
    _interrupting_sections(monkeypatch)
    status = main(["study", "--out", str(tmp_path), "--quick", "--no-progress"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 130 and err == ["puu-pin study: interrupted"]
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["status"] == "interrupted"
    assert results["interrupted"]["finished_sections"] == ["design"]
    assert "not run: kinematics, assumptions" in results["interrupted"]["reason"]
    assert results["sections"]["kinematics"]["status"] == "interrupted"
    page = (tmp_path / "report.html").read_text()
    assert "INTERRUPTED" in page and "interrupted during the &#x27;kinematics&#x27; section" in page
    assert "Design" in page  # the finished section is kept


def test_a_complete_study_says_so(tmp_path):
    design = study_module.Robot(study_module.Design()).design
    study_module.run_study(design, tmp_path, quick=True, progress=False, only=["design"])
    assert json.loads((tmp_path / "results.json").read_text())["status"] == "complete"


def _title(page: str) -> str:
    return page.split("<title>", 1)[1].split("</title>", 1)[0]


def test_a_report_written_while_the_study_runs_says_so_in_its_title(tmp_path, monkeypatch):
    """Only the final report has the plain title; a report left by kill -9 says it is unfinished."""
    seen = []
    sections = dict(study_module.SECTIONS)

    def probe(ctx):
        seen.append(_title((ctx.out / "report.html").read_text()))
        return sections["assumptions"](ctx)

    monkeypatch.setattr(study_module, "SECTIONS", [("design", sections["design"]), ("assumptions", probe)])
    study_module.run_study(study_module.Design(), tmp_path, quick=True, progress=False)
    assert seen == ["3-PUU study (2R1T) (INCOMPLETE: still running, 1 of 2 sections done)"]
    assert _title((tmp_path / "report.html").read_text()) == "3-PUU study (2R1T)"


def test_kill_9_during_a_study_leaves_a_report_marked_incomplete(tmp_path):
    argv = ["study", "--quick", "--no-progress", "--out", str(tmp_path)]
    process = subprocess.Popen(
        [sys.executable, "-m", "puu_pin.cli.main", *argv],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while not (tmp_path / "results.json").exists() and time.monotonic() < deadline:  # after the report
            time.sleep(0.05)
    finally:
        process.kill()
        process.wait(timeout=30)
    assert process.returncode == -signal.SIGKILL, "the study ended before it was killed"
    page = (tmp_path / "report.html").read_text()
    assert "INCOMPLETE: still running" in _title(page) and page.rstrip().endswith("</html>")
    assert json.loads((tmp_path / "results.json").read_text())["status"] == "running"


@pytest.mark.parametrize(
    ("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"]
)
def test_a_signal_during_a_sweep_is_one_line_without_worker_tracebacks(tmp_path, signum, status):
    process = subprocess.Popen(
        [
            *(sys.executable, "-m", "puu_pin.cli.main", "sweep", "--grid", "leg_length=50mm:100mm:40"),
            *("--grid", "platform_radius=40mm:60mm:5", "--workers", "2", "--no-progress"),
            *("--out", str(tmp_path / "s")),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # the signal goes to the whole group, as a terminal's Ctrl-C does
    )
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / "s" / "chunks").exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(1.0)
        assert process.poll() is None, process.communicate()
        os.killpg(process.pid, signum)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert process.returncode == status, err
    assert len(lines) == 1 and "interrupted" in lines[0], err
    assert "Traceback" not in err


def _group_alive(pgid: int) -> bool:
    """Whether a process of the group ``pgid`` still runs (a zombie does not count)."""
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    fields = stat.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == pgid and fields[0] != "Z":
                return True
    return False


@pytest.mark.parametrize("after_children", [0, 1], ids=["as the cluster starts", "workers spawning"])
def test_ctrl_c_while_the_cluster_starts_is_130_within_two_seconds(tmp_path, after_children):
    """Before: SIGINT was ignored for the whole 1-3 s start of the local cluster (exit 0 at the end).

    The signal goes to the whole group (a terminal's Ctrl-C) once the sweep folder exists (the
    cluster's start begins) or 0.3 s after the first worker process has appeared.
    """
    process = subprocess.Popen(
        [
            *(sys.executable, "-m", "puu_pin.cli.main", "sweep", "--grid", "leg_length=50mm:100mm:40"),
            *("--workers", "2", "--no-progress", "--out", str(tmp_path / "s")),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and process.poll() is None:
            # The nannies run in the command's process, their workers are its children.
            if (child_processes(process.pid) if after_children else (tmp_path / "s").exists()):
                break
            time.sleep(0.02)
        time.sleep(0.3 * after_children)  # well inside the start, which takes 1-4 s
        assert process.poll() is None, process.communicate()
        assert not (tmp_path / "s" / "results.csv").exists()
        os.killpg(process.pid, signal.SIGINT)
        sent = time.monotonic()
        _, err = process.communicate(timeout=30)
        took = time.monotonic() - sent
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert process.returncode == 130, err
    assert took < 2.5, f"exit {took:.1f} s after Ctrl-C"
    assert len(lines) == 1 and "interrupted" in lines[0] and "Traceback" not in err, err
    deadline = time.monotonic() + 10
    while _group_alive(process.pid) and time.monotonic() < deadline:  # no worker left behind
        time.sleep(0.1)
    assert not _group_alive(process.pid)


def _cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process [s] (/proc/PID/stat), 0 once it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            fields = stat.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _first_progress(stream, total: int, deadline: float) -> tuple[bytes, bool]:
    """Read ``stream`` until a progress bar shows a count between 0 and ``total``: (read, seen)."""
    read = b""
    counts = re.compile(rb"\| *(\d+)/" + str(total).encode())
    while time.monotonic() < deadline:
        chunk = os.read(stream.fileno(), 4096)
        if not chunk:
            break
        read += chunk
        if any(0 < int(n) < total for n in counts.findall(read)):
            return read, True
    return read, False


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_a_workspace_run_is_128_plus_it_with_the_finished_part_kept(tmp_path, signum, status):
    # The signal is sent once the progress bar shows a first block done and the grid unfinished,
    # whatever the machine's speed and the compile state of numba's cache (a clock or CPU delay
    # was either before the first block on a slow machine with an empty cache, or after the last
    # on a fast one with a warm cache: 8 s of CPU was both, on two machines).
    total = 200 * 200 * 100
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "puu_pin.cli.main",
            "workspace",
            "--grid",
            "200,200,100",
            "--no-plots",
            "--out",
            str(tmp_path / "w"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    before, seen = _first_progress(process.stderr, total, time.monotonic() + 120)
    process.send_signal(signum)
    _, after = process.communicate(timeout=60)
    err = (before + after).decode()
    assert seen, f"no progress between 0 and {total} poses before the run ended: {err[-400:]}"
    lines = [line for line in re.split(r"[\r\n]", err) if line.strip() and "%|" not in line]
    assert process.returncode == status, err
    assert len(lines) == 1 and "interrupted" in lines[0] and "finished part is kept" in lines[0], lines
    assert json.loads((tmp_path / "w" / "summary.json").read_text())["evaluated"] > 0


def test_an_interrupt_inside_the_workspace_section_stops_the_study(tmp_path, monkeypatch, capsys):
    # The workspace run keeps its finished blocks but must not swallow the signal: the study
    # stops there, marks both files interrupted, and the command exits 143.
    from puu_pin.analysis import workspace_grid
    from puu_pin.stop_signals import Terminated

    def terminated(*args, **kwargs):
        raise Terminated()

    sections = dict(study_module.SECTIONS)
    chosen = [(name, sections[name]) for name in ("design", "workspace", "assumptions")]
    monkeypatch.setattr(study_module, "SECTIONS", chosen)
    monkeypatch.setattr(workspace_grid, "_classify", terminated)
    status = main(["study", "--out", str(tmp_path), "--quick", "--no-progress"])
    assert status == 143 and capsys.readouterr().err.strip().splitlines() == ["puu-pin study: interrupted"]
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["status"] == "interrupted"
    assert results["interrupted"]["finished_sections"] == ["design"]
    assert results["sections"]["workspace"]["status"] == "interrupted"


def _raised_inside_c(interrupt):
    # What Python raises when a signal's handler raised inside a C function (numba's dispatcher
    # typing its arguments) that then returned a value: a SystemError caused by the interrupt.
    error = SystemError("CPUDispatcher(<function part>) returned a result with an exception set")
    error.__cause__ = interrupt
    return error


def test_the_interrupt_behind_an_error_is_found_along_its_causes_and_contexts():
    from puu_pin.stop_signals import Terminated, interrupt_behind, unwrapped_interrupts

    interrupt = Terminated()
    assert interrupt_behind(interrupt) is interrupt
    assert interrupt_behind(_raised_inside_c(interrupt)) is interrupt
    outer = ValueError("while handling it")
    outer.__context__ = _raised_inside_c(interrupt)
    assert interrupt_behind(outer) is interrupt
    looped = ValueError("a cycle")
    looped.__context__ = RuntimeError("back")
    looped.__context__.__context__ = looped
    assert interrupt_behind(looped) is None and interrupt_behind(ValueError("plain")) is None
    with pytest.raises(Terminated) as raised, unwrapped_interrupts():
        raise _raised_inside_c(interrupt)
    assert raised.value is interrupt
    with pytest.raises(ValueError, match="plain"), unwrapped_interrupts():
        raise ValueError("plain")


def test_a_signal_met_inside_a_compiled_kernel_is_an_interrupt_of_the_workspace_run(tmp_path, monkeypatch):
    # The landing CI at 65b1616 met this: SIGINT inside a numba call came back as a SystemError,
    # and the run reported a failed block beside the interrupt (two lines instead of one).
    from puu_pin.analysis import workspace_grid
    from puu_pin.robot import load

    classify, calls = workspace_grid._classify, []

    def second_block_interrupted(*args):
        calls.append(1)
        if len(calls) == 2:
            raise _raised_inside_c(KeyboardInterrupt())
        return classify(*args)

    monkeypatch.setattr(workspace_grid, "_classify", second_block_interrupted)
    with pytest.raises(KeyboardInterrupt) as raised:
        workspace_grid.workspace(
            load(), samples=40, chunk=10, collisions=False, out=tmp_path / "w.npz", progress=False
        )
    partial = raised.value.partial
    assert partial.error == "interrupted" and not partial.complete and partial.n_done == 10
    assert (tmp_path / "w.npz").is_file()


def test_a_signal_met_inside_a_compiled_kernel_stops_the_study_as_an_interrupt(tmp_path, monkeypatch, capsys):
    from puu_pin.stop_signals import Terminated

    def kernel_interrupted(ctx):
        raise _raised_inside_c(Terminated())

    sections = dict(study_module.SECTIONS)
    chosen = [
        ("design", sections["design"]),
        ("kinematics", kernel_interrupted),
        ("assumptions", sections["assumptions"]),
    ]
    monkeypatch.setattr(study_module, "SECTIONS", chosen)
    status = main(["study", "--out", str(tmp_path), "--quick", "--no-progress"])
    assert status == 143 and capsys.readouterr().err.strip().splitlines() == ["puu-pin study: interrupted"]
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["interrupted"]["finished_sections"] == ["design"]
    assert results["sections"]["kinematics"]["status"] == "interrupted"


def test_a_signal_met_inside_a_compiled_kernel_ends_any_command_with_130_and_one_line(monkeypatch, capsys):

    def run_interrupted(self, args):
        raise _raised_inside_c(KeyboardInterrupt())

    monkeypatch.setattr(Command, "execute", run_interrupted)
    assert main(["info"]) == 130
    assert capsys.readouterr().err.strip().splitlines() == ["puu-pin info: interrupted"]


def _alarm(signum, frame):
    # A real Ctrl-C: SIGINT to this process, so the command's own handler (which notes the signal
    # before it raises, cli/interrupts.py) takes it as it takes a user's. Raising here instead
    # would bypass that note, and an interrupt Python drops in a finalizer would let the command
    # run on: not what a user's Ctrl-C does.
    os.kill(os.getpid(), signal.SIGINT)


@pytest.mark.parametrize("command", COMMANDS)
def test_ctrl_c_in_the_middle_of_any_command_is_130_and_one_line(command, tmp_path, monkeypatch, capsys):
    # Every registered command, on its fuzz test's quick arguments: run twice (its lazy imports
    # done, its time measured), then Ctrl-C part-way through, earlier and earlier until one run
    # is caught in the act. It must then end with 130 and one line, whatever it was doing.
    monkeypatch.chdir(tmp_path)
    base = [a.replace("{tmp}", str(tmp_path)) for a in [command, *BASE[command]]]
    if command == "optimize":  # serial and small: the cluster is the sweep tests' business
        base += ["--workers", "0", "--generations", "1", "--population", "5", "--no-collisions"]
    for _ in range(2):  # the second run is the one timed: the first one also imports
        start = time.perf_counter()
        assert main(base) in (0, 1), capsys.readouterr().err  # plan may report "not feasible"
        took = time.perf_counter() - start
    capsys.readouterr()
    execute = Command.execute
    delay = {"s": 0.0}

    def execute_then_interrupt(self, args):
        signal.setitimer(signal.ITIMER_REAL, delay["s"])
        return execute(self, args)

    previous = signal.signal(signal.SIGALRM, _alarm)
    try:
        monkeypatch.setattr(Command, "execute", execute_then_interrupt)
        for fraction in (0.5, 0.2, 0.05, 0.01, 0.002):
            delay["s"] = max(took * fraction, 1e-4)
            status = main(base)
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            err = capsys.readouterr().err
            if status != 130 and status in (0, 1):  # finished before the interrupt: earlier
                continue
            lines = [line for line in err.strip().splitlines() if line.strip() and "%|" not in line]
            # "interrupted", or a command's own line (the sweep says where its chunks are)
            assert status == 130 and len(lines) == 1, (status, err)
            assert lines[0].startswith(f"puu-pin {command}: interrupted"), lines
            assert "Traceback" not in err and "Exception ignored" not in err, err
            return
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    pytest.fail(f"{command} finished before every interrupt ({took:.3f} s): nothing was tested")


def test_sigterm_during_an_optimization_on_a_cluster_is_one_line(tmp_path):
    # Before: ten and more "Task exception was never retrieved ... AllExit" tracebacks from
    # dask's gather came before the one line.
    process = subprocess.Popen(
        [
            *(sys.executable, "-m", "puu_pin.cli.main", "optimize", "--param", "leg_length=60mm:80mm"),
            *("--param", "stroke=30mm:60mm", "--objective", "workspace_volume", "--workers", "2"),
            *("--generations", "200", "--population", "80", "--no-progress", "--out", str(tmp_path / "o")),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and process.poll() is None:
            workers = [p for p in child_processes(process.pid) if _cpu_seconds(p) > 2.0]
            if len(workers) >= 2:  # both workers have been busy for a while: generations run
                break
            time.sleep(0.2)
        assert process.poll() is None, process.communicate()
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert process.returncode == 143, err
    assert lines == ["puu-pin optimize: interrupted"], err


def test_a_spawned_worker_has_sigint_blocked_and_stderr_on_dev_null_and_this_process_keeps_both():
    # What the cluster's worker processes inherit (studies/execution.py): a Ctrl-C is this
    # process's to handle, and nothing they or the resource tracker write lands after the
    # command's one line (a Ctrl-C in the cluster's start printed a worker's traceback and the
    # tracker's warnings in 1 of 24 CI-like runs, 4 of 25 at the worst moment).
    from puu_pin.studies.execution import _spawn_blocking_ctrl_c

    seen = {}

    def spawn(path, args, passfds):
        seen["stderr"] = os.readlink("/proc/self/fd/2")
        seen["blocked"] = signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, set())
        return 4321

    before = os.readlink("/proc/self/fd/2")
    assert _spawn_blocking_ctrl_c(spawn)("python", ["python"], ()) == 4321
    assert seen == {"stderr": os.devnull, "blocked": True}
    assert os.readlink("/proc/self/fd/2") == before
    assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())

    def failing(path, args, passfds):
        raise OSError("no such file")

    with pytest.raises(OSError, match="no such file"):
        _spawn_blocking_ctrl_c(failing)("python", ["python"], ())
    assert os.readlink("/proc/self/fd/2") == before
