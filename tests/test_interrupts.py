"""Ctrl-C and SIGTERM end every command with one line and 128 + signal; the study keeps its work."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from puu_pin.cli.main import main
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


def test_ctrl_c_during_a_workspace_run_is_130_with_the_finished_part_kept(tmp_path):
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "puu_pin.cli.main",
            "workspace",
            "--grid",
            "200,200,100",
            "--no-progress",
            "--no-plots",
            "--out",
            str(tmp_path / "w"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(4.0)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert process.returncode == 130, err
    assert len(lines) == 1 and "interrupted" in lines[0] and "finished part is kept" in lines[0]
    assert json.loads((tmp_path / "w" / "summary.json").read_text())["evaluated"] > 0
