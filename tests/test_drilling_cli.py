import json

import pytest

from puu_pin.cli.main import main


def test_drill_writes_the_run_and_prints_one_line(tmp_path, capsys):
    out = tmp_path / "run"
    argv = [
        "drill",
        "--feed-mm-s",
        "6",
        "--rpm",
        "1500",
        "--bone",
        "bovine_cortical",
        "--cool-s",
        "2",
        "--out",
        str(out),
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert text.startswith("drill: peak thrust") and "overdrill" in text
    summary = json.loads((out / "drill.json").read_text())
    assert summary["detected_time_s"] >= summary["breakthrough_time_s"]
    assert summary["heat_in_J"] == pytest.approx(summary["heat_stored_J"] + summary["heat_lost_J"], rel=0.01)
    header = (out / "drill.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,depth_m,thrust_N")
    for name in ("forces", "tip", "temperature", "dose"):
        assert (out / f"drill_{name}.png").stat().st_size > 1000


@pytest.mark.parametrize(
    "argv",
    [
        ["drill", "--bone", "oak"],
        ["drill", "--feed-mm-s", "0"],
        ["drill", "--entry-mm", "0,0,-30"],
        ["drill", "--entry-mm", "0,0,-30", "--target-mm", "5,0,-33"],
        ["drill", "--latency-ms", "1e308"],
        ["drill", "--cool-s", "-1"],
        ["drill", "--feed-mm-s", "0.01"],
    ],
)
def test_drill_bad_input_exits_2_with_one_line(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("puu-pin drill"), err


def test_dynamics_takes_the_process_forces(capsys):
    from puu_pin import Design
    from puu_pin.dynamics import DrillingLoad
    from puu_pin.process import forces

    assert main(["dynamics", "--rate-hz", "100", "--bone", "human_cortical", "--rpm", "1250", "--json"]) == 0
    load = json.loads(capsys.readouterr().out)["load"]
    thrust, torque = forces(3e-3, 1250, 2 * Design().bit_radius, "human_cortical")
    assert load["thrust_N"] == pytest.approx(float(thrust)) and load["torque_Nm"] == pytest.approx(
        float(torque)
    )
    assert DrillingLoad.from_process(3e-3, 1250, 3.5e-3).thrust == pytest.approx(float(thrust))
    assert DrillingLoad.constant().thrust == 30.0  # the former constant stays available
    assert DrillingLoad.default(Design()).thrust == pytest.approx(float(forces(3e-3, 1000, 3.5e-3)[0]))
    assert main(["dynamics", "--bone", "human_cortical", "--thrust-n", "20"]) == 2
    assert main(["dynamics", "--bone", "granite"]) == 2
