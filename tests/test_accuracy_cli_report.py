"""``puu-pin accuracy`` and the study's accuracy section."""

import json

import numpy as np
import pytest
from support import assert_drawn_png

import puu_pin
from puu_pin.cli.main import main
from puu_pin.report.context import StudyContext
from puu_pin.report.sections.accuracy import accuracy_section


def _default_thrust() -> float:
    from puu_pin.process import forces

    return float(forces(3e-3, 1000.0, 2 * puu_pin.Design().bit_radius, "human_cortical")[0])


def test_accuracy_command_writes_the_budget(tmp_path, capsys):
    assert main(["accuracy", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "from the process model" in text
    report = json.loads((tmp_path / "accuracy_budget.json").read_text())
    # the default thrust (process model, human cortical, 3 mm/s, 1000 rpm, the design's bit) on three
    # 1e7 N/m actuators in parallel at home: dz = F / 3k
    thrust = _default_thrust()
    assert (
        report["thrust_N"] == pytest.approx(thrust, rel=1e-12) and report["load"]["bone"] == "human_cortical"
    )
    assert report["home_deflection_m"]["rigid"][2] == pytest.approx(thrust / 3e7, rel=1e-9)
    assert report["largest_term"]["source"].endswith(".length")
    assert_drawn_png(tmp_path / "accuracy_budget.png")
    assert_drawn_png(tmp_path / "accuracy_deflection.png")


def test_accuracy_command_thrust_and_stiffness_scale_the_deflection(capsys):
    # rigid legs at home: the thrust is shared by three actuators in parallel, dz = F / 3k
    assert main(["accuracy", "--thrust-n", "60", "--actuator-stiffness", "2e7"]) == 0
    assert "rigid legs: tip moves 1.000 um" in capsys.readouterr().out
    assert main(["accuracy", "--constant-load"]) == 0  # the former 30 N on 1e7 N/m actuators
    assert "30 N thrust, rigid legs: tip moves 1.000 um" in capsys.readouterr().out
    assert main(["accuracy", "--bone", "cancellous", "--feed-mm-s", "2"]) == 0
    from puu_pin.process import forces

    thrust = float(forces(2e-3, 1000.0, 2 * puu_pin.Design().bit_radius, "cancellous")[0])
    assert f"tip moves {thrust / 3e7 * 1e6:.3f} um" in capsys.readouterr().out
    assert main(["accuracy", "--constant-load", "--feed-mm-s", "2"]) == 2


@pytest.mark.parametrize(
    "bad",
    [["--thrust-n", "nan"], ["--thrust-n", "1e30"], ["--actuator-stiffness", "0"], ["--tolerance-mm", "-1"]],
)
def test_accuracy_command_bad_input_exits_2(bad, capsys):
    assert main(["accuracy", *bad]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and bad[0] in err


def test_accuracy_section(tmp_path):
    ctx = StudyContext(puu_pin.load(), tmp_path, quick=True)
    ctx.section = "accuracy"
    section = accuracy_section(ctx)
    assert section.error is None and "Drill-tip accuracy" in section.title
    r = ctx.results
    assert r["tip_deflection_thrust_N"] == pytest.approx(_default_thrust(), rel=1e-12)
    assert r["tip_deflection_home_rigid_m"] == pytest.approx(r["tip_deflection_thrust_N"] / 3e7, rel=1e-9)
    # tilted, the elastic legs leave the small-deflection model under the process thrust
    assert 0.0 < r["tip_deflection_elastic_max_tilt_rad"] < 0.5
    assert r["calibration_validation_rms_m"] < 2 * 10e-6 < r["calibration_rms_before_m"]
    assert r["error_budget_largest_term_m"] <= r["error_budget_rms_along_plan_m"]
    assert {f.name for f in (tmp_path / "figures").iterdir()} == {
        "accuracy_deflection.png",
        "accuracy_budget.png",
        "accuracy_calibration.png",
    }
    assert np.isfinite(list(r.values())).all()


def test_the_assumptions_say_the_load_is_the_process_models(tmp_path):
    from puu_pin.report.sections.assumptions import assumptions_section

    ctx = StudyContext(puu_pin.load(), tmp_path, quick=True)
    ctx.section = "assumptions"
    section = assumptions_section(ctx)
    rows = {r[0]: r[1:] for r in ctx.sections["assumptions"]["tables"]["assumptions"]["rows"]}
    assert rows["drilling load"][0] == "process model" and "macavelia2012" in rows["drilling load"][1]
    assert rows["drilling load: bone"][0] == "human_cortical"
    assert rows["drilling load: spindle speed [rpm]"][0] == 1000.0
    assert rows["drilling load: drill diameter [m]"][0] == pytest.approx(2 * puu_pin.Design().bit_radius)
    assert rows["drilling thrust [N]"][0] == pytest.approx(_default_thrust(), rel=1e-12)
    assert "ASSUMPTION: order of magnitude" not in section.body
