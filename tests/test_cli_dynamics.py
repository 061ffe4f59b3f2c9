import csv
import json

import pytest
from support import assert_drawn_png

from puu_pin.cli.main import main


def _process_thrust(bone: str) -> float:
    from puu_pin import Design
    from puu_pin.process import forces

    return float(forces(3e-3, 1000.0, 2 * Design().bit_radius, bone)[0])


def test_dynamics_json_and_files(tmp_path, capsys):
    assert main(["dynamics", "--rate-hz", "200", "--json", "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    env = out["envelope"]
    assert len(env["max_abs_force_N"]) == 3
    # The default load: the process model in human cortical bone at the 3 mm/s feed, 1000 rpm and the
    # design's bit; its thrust shared by three symmetric legs, less the ~2 N weight share of each.
    thrust = _process_thrust("human_cortical")
    assert out["load"]["thrust_N"] == pytest.approx(thrust, rel=1e-12)
    assert out["load"]["source"] == "process model" and out["load"]["bone"] == "human_cortical"
    assert env["max_abs_force_N"][0] == pytest.approx(thrust / 3 - 2.06, abs=0.05)
    rows = list(csv.DictReader((tmp_path / "dynamics.csv").open()))
    assert len(rows) == 401 and "f1_N" in rows[0] and rows[0]["phase"] == "approach"
    assert_drawn_png(tmp_path / "dynamics.png")


def test_dynamics_text_without_load(capsys):
    assert main(["dynamics", "--rate-hz", "100", "--no-load"]) == 0
    text = capsys.readouterr().out
    assert "max |f| [N]" in text and "not applied" in text


def test_dynamics_bad_input_exits_2(capsys):
    assert main(["dynamics", "--feed-mm-s", "0"]) == 2
    assert "feed_rate" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("options", "bone"),
    [(["--bone", "cancellous"], "cancellous"), (["--constant-load"], None), (["--thrust-n", "30"], None)],
)
def test_dynamics_load_options(options, bone, capsys):
    assert main(["dynamics", "--rate-hz", "100", "--json", *options]) == 0
    out = json.loads(capsys.readouterr().out)
    thrust = 30.0 if bone is None else _process_thrust(bone)
    assert out["load"]["thrust_N"] == pytest.approx(thrust, rel=1e-12)
    assert out["load"]["source"] == ("constant" if bone is None else "process model")
    assert out["envelope"]["max_abs_force_N"][0] == pytest.approx(thrust / 3 - 2.06, abs=0.05)
    # cancellous bone pushes back far less than the default human cortical bone
    assert thrust < 0.2 * _process_thrust("human_cortical")


@pytest.mark.parametrize(
    "options",
    [
        ["--constant-load", "--bone", "cancellous"],
        ["--rpm", "1500", "--torque-nm", "0.1"],
        ["--bone", "granite"],
    ],
)
def test_dynamics_load_options_that_do_not_fit_exit_2(options, capsys):
    assert main(["dynamics", "--rate-hz", "100", *options]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and (options[0] in err or "granite" in err)
