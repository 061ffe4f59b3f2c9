import json
from importlib import metadata

import pinocchio as pin
import pytest

import puu_pin
from puu_pin.analysis.holes import STUDY_HOLE, STUDY_HOLE_TILT_DEG
from puu_pin.cli.main import main
from puu_pin.report import study
from puu_pin.report.context import StudyContext
from puu_pin.report.sections import design_section, kinematics_section, scene_section
from puu_pin.version import dependency_versions


def test_study_writes_report_files_and_checked_numbers(tmp_path):
    report, sections = study.run_study(
        puu_pin.Design(), tmp_path, quick=True, progress=False, only=["design", "kinematics"]
    )
    assert [s.title for s in sections] == ["Design", "Kinematics"] and not any(s.error for s in sections)
    summary = json.loads((tmp_path / "results.json").read_text())["summary"]
    assert summary["fk_round_trip_error"] < 1e-10
    assert summary["closure_residual"] < 1e-10
    model = puu_pin.load().model
    assert summary["moving_mass_kg"] == pytest.approx(pin.computeTotalMass(model), rel=1e-12)
    for name in ("3puu.urdf", "3puu.yaml", "3puu.xml", "design.json"):
        assert (tmp_path / name).stat().st_size > 0
    text = report.read_text()
    assert text.count("data:image/png;base64,") == 2  # actuator curves, singularity maps


def test_a_failing_section_keeps_the_others(tmp_path, monkeypatch, capsys):
    def broken(ctx):
        raise RuntimeError("late failure")

    monkeypatch.setattr(study, "SECTIONS", [("design", design_section), ("broken", broken)])
    status = main(["study", "--out", str(tmp_path), "--quick", "--no-progress"])
    assert status == 1
    text = (tmp_path / "report.html").read_text()
    assert "<h2>Design</h2>" in text and "This section failed: RuntimeError: late failure" in text
    assert "1 section(s) failed" in capsys.readouterr().err


def test_unknown_section_is_a_usage_error(tmp_path, capsys):
    assert main(["study", "--out", str(tmp_path), "--only", "nope"]) == 2
    assert "unknown study sections ['nope']" in capsys.readouterr().err


def test_paper_section_tabulates_printed_and_read_equations(tmp_path):
    import csv

    _report, sections = study.run_study(
        puu_pin.Design(), tmp_path, quick=True, progress=False, only=["paper"]
    )
    (section,) = sections
    assert section.error is None
    assert "printed" in section.body and "reading" in section.body
    rows = list(csv.DictReader((tmp_path / "paper_check.csv").open()))
    assert rows and any(k.endswith("_mm") for k in rows[0])
    _report, (other,) = study.run_study(
        puu_pin.Design(mobility="3T"), tmp_path / "3t", quick=True, progress=False, only=["paper"]
    )
    assert other.error is None and "2R1T layout only" in other.body


def test_dynamics_section_forces_balance_weight_and_thrust_while_feeding(tmp_path):
    import csv

    import numpy as np

    from puu_pin.process import forces

    _report, (section,) = study.run_study(
        puu_pin.Design(), tmp_path, quick=True, progress=False, only=["dynamics"]
    )
    assert section.error is None and "max |f| [N]" in section.body
    rows = list(csv.DictReader((tmp_path / "dynamics.csv").open()))
    weight = pin.computeTotalMass(puu_pin.load().model) * 9.81
    # the default load: the process model in human cortical bone at the 3 mm/s feed, 1000 rpm, the bit
    thrust = float(forces(3e-3, 1000.0, 2 * puu_pin.Design().bit_radius, "human_cortical")[0])
    feeding = [r for r in rows if r["phase"] == "drill" and float(r["thrust_N"]) == pytest.approx(thrust)]
    assert feeding, "the feed reaches full thrust"
    # Constant feed, no acceleration: the rails take no vertical load, so the actuators carry the
    # weight and the bone's push on the bit.
    totals = np.array([sum(float(r[f"f{i}_N"]) for i in (1, 2, 3)) for r in feeding])
    np.testing.assert_allclose(totals, weight - thrust, rtol=1e-9)


def test_workspace_claims_and_drilling_sections(tmp_path):
    import numpy as np

    from puu_pin.analysis.workspace_result import WorkspaceResult
    from puu_pin.paper import PAPER

    _report, sections = study.run_study(
        puu_pin.Design(), tmp_path, quick=True, progress=False, only=["workspace", "claims", "drilling"]
    )
    assert [s.error for s in sections] == [None, None, None]
    result = WorkspaceResult.load(tmp_path / "workspace.npz")
    # Outcomes partition the grid; "collision <pair>" entries break the collisions down by pair.
    counts = result.counts()
    by_pair = {k: v for k, v in counts.items() if k.startswith("collision ")}
    assert sum(v for k, v in counts.items() if k not in by_pair) == result.status.size == 21 * 21 * 11
    assert sum(by_pair.values()) == counts.get("collision", 0)
    summary = json.loads((tmp_path / "results.json").read_text())["summary"]
    assert summary["workspace_gci"] == pytest.approx(result.gci(), rel=1e-12)
    assert 0.0 < summary["workspace_gci"] <= 1.0
    assert summary["workspace_reachable_fraction"] == pytest.approx(result.reachable.mean(), rel=1e-12)
    claims_text = (tmp_path / "paper_claims.csv").read_text()
    assert str(PAPER["max_tilt_x_deg"]) in claims_text
    plan = json.loads((tmp_path / "drilling_plan.json").read_text())
    assert plan["feasible"] is True and plan["feed_samples"] > 10
    # The plan's actuator positions are the IK of its own feed poses in the robot's base frame.
    assert np.all(np.abs(np.array(plan["d_start_m"])) <= puu_pin.Design().stroke)


# ---------------------------------------------------------------------------------------------
# The whole quick study: results.json, figures, plots' data, the page in a browser
# ---------------------------------------------------------------------------------------------
import base64  # noqa: E402
import html as html_module  # noqa: E402
import math  # noqa: E402
from html.parser import HTMLParser  # noqa: E402

import numpy as np  # noqa: E402
from browser import needs_chromium, render  # noqa: E402


class _Tables(HTMLParser):
    """Every top-level <table> of a page (outside the scene iframe) as rows of cell texts."""

    def __init__(self):
        super().__init__()
        self.tables, self._row, self._cell = [], None, None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = ""

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._row is not None:
            self._row.append(self._cell)
            self._cell = None
        elif tag == "tr":
            self.tables[-1].append(self._row)
            self._row = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    report, sections = study.run_study(puu_pin.Design(), out, quick=True, progress=False)
    return out, report, sections


def test_results_json_holds_every_number_of_every_table(quick_study):
    out, report, sections = quick_study
    assert [s.error for s in sections] == [None] * len(study.SECTIONS)
    results = json.loads((out / "results.json").read_text())
    assert results["design"] == puu_pin.Design().to_dict()
    recorded = [t for name, _ in study.SECTIONS for t in results["sections"][name]["tables"].values()]
    parser = _Tables()
    parser.feed(report.read_text())
    assert len(parser.tables) == len(recorded) >= 15
    cells = 0
    for shown, table in zip(parser.tables, recorded, strict=True):
        assert shown[0] == table["columns"]
        assert len(shown) - 1 == len(table["rows"])
        for shown_row, row in zip(shown[1:], table["rows"], strict=True):
            for text, value in zip(shown_row, row, strict=True):
                cells += 1
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    assert float(text) == pytest.approx(value, rel=5e-4, abs=1e-300), (table["columns"], row)
                else:
                    assert text == html_module.unescape(str(value)) or text == str(value)
    assert cells > 300
    assert all(results["sections"][name]["status"] == "ok" for name, _ in study.SECTIONS)
    # The environment that produced the numbers, as `puu-pin info --versions` prints it.
    assert results["versions"] == dependency_versions()
    assert results["versions"]["manifold3d"] == metadata.version("manifold3d")


def test_every_figure_is_a_png_file_embedded_and_not_blank(quick_study):
    import matplotlib.image as mpimg

    out, report, _ = quick_study
    results = json.loads((out / "results.json").read_text())
    text = report.read_text()
    figures = [f for name, _ in study.SECTIONS for f in results["sections"][name]["figures"]]
    assert len(figures) >= 8  # the direction map is left out of --quick
    for figure in figures:
        path = out / figure["file"]
        assert path.suffix == ".png" and path.parent.name == "figures"
        assert base64.b64encode(path.read_bytes()).decode() in text, f"{path.name} is not embedded"
        image = mpimg.imread(path)[..., :3]
        assert image.shape[0] > 200 and image.shape[1] > 300
        assert image.std() > 0.05, f"{path.name} looks blank"
        assert (image.min(axis=-1) < 0.5).mean() > 0.005, f"{path.name} has almost nothing drawn"
    assert text.count("<figure><img ") == len(figures)


def test_no_figure_is_cut_at_its_edges(quick_study):
    # The constrained-layout figures are saved without the tight box: their layout must keep
    # every label, legend and colorbar inside the figure, so the outermost pixel rows and
    # columns of every PNG are background only (a cut label would touch them).
    import matplotlib.image as mpimg

    out, _, _ = quick_study
    results = json.loads((out / "results.json").read_text())
    for name, _ in study.SECTIONS:
        for figure in results["sections"][name]["figures"]:
            image = mpimg.imread(out / figure["file"])[..., :3]
            border = np.concatenate(
                [
                    image[:2].reshape(-1, 3),
                    image[-2:].reshape(-1, 3),
                    image[:, :2].reshape(-1, 3),
                    image[:, -2:].reshape(-1, 3),
                ]
            )
            assert border.min() > 0.9, f"{figure['file']} has something drawn at its edge"


def test_the_plots_carry_the_computed_curves(tmp_path):
    robot = puu_pin.load()
    design = robot.design
    ctx = StudyContext(robot=robot, out=tmp_path, quick=True, kept_figures={})
    ctx.section = "kinematics"
    kinematics_section(ctx)
    curves = ctx.kept_figures["actuator_curves"].axes[0]
    lines = curves.get_lines()
    assert len(lines) == 3
    alpha = np.radians(np.linspace(-45, 45, 61))
    d, _ok = robot.ik(on_unreachable="nan", alpha=alpha, beta=0.0, z=design.home_height)
    for leg, line in enumerate(lines):
        x, y = line.get_data()
        assert len(x) == 61 and x[0] == pytest.approx(-45) and x[-1] == pytest.approx(45)
        np.testing.assert_allclose(y, 1e3 * d[:, leg], rtol=1e-12)
    assert np.nanmax(np.abs(lines[0].get_data()[1])) <= 1e3 * design.stroke  # NaN beyond the limits
    maps = ctx.kept_figures["singularity_maps"].axes
    mesh = maps[0].collections[0]
    values = np.asarray(mesh.get_array()).reshape(61, 61)
    from puu_pin.kinematics.singularities import singularity

    corner = singularity(design, np.array([[math.radians(-60), math.radians(60), design.home_height]]))
    assert values[0, -1] == pytest.approx(math.log10(float(corner.condition[0])), rel=1e-12)
    assert np.isfinite(values).all() and values.min() >= 0.0  # cond >= 1
    import matplotlib.pyplot as plt

    plt.close("all")


def test_the_plan_dynamics_balance_tilted_gravity_and_the_thrust(quick_study):
    import csv

    from puu_pin.process import forces

    out, _report, _ = quick_study
    plan = json.loads((out / "drilling_plan.json").read_text())
    rotation = np.array(plan["base"]["rotation"])
    assert abs(math.degrees(math.acos(rotation[2, 2])) - STUDY_HOLE_TILT_DEG) < 1e-6  # base on the hole
    g_base = rotation.T @ np.array([0.0, 0.0, -9.81])
    rows = list(csv.DictReader((out / "drilling_dynamics.csv").open()))
    # the default load: the process model in human cortical bone at the 3 mm/s feed, 1000 rpm, the bit
    thrust = float(forces(3e-3, 1000.0, 2 * puu_pin.Design().bit_radius, "human_cortical")[0])
    feeding = [r for r in rows if r["phase"] == "drill" and float(r["thrust_N"]) == pytest.approx(thrust)]
    assert len(feeding) > 100
    # At constant feed the rails carry nothing along their axis (base z): the sliders hold the
    # weight's component along it and the bone's push on the bit.
    mass = pin.computeTotalMass(puu_pin.load().model)
    totals = np.array([sum(float(r[f"f{i}_N"]) for i in (1, 2, 3)) for r in feeding])
    np.testing.assert_allclose(totals, -mass * g_base[2] - thrust, rtol=1e-9)
    results = json.loads((out / "results.json").read_text())
    assert results["summary"]["drilling_plan_max_actuator_force_N"] == pytest.approx(
        max(abs(float(r[f"f{i}_N"])) for r in rows for i in (1, 2, 3)), rel=1e-9
    )


@needs_chromium
def test_the_report_opens_in_a_browser_with_its_figures_and_3d_scene(quick_study, tmp_path):
    out, report, _ = quick_study
    page = render(report, tmp_path / "report.png", size=(1100, 900), settle_ms=4000)
    assert page.errors == []
    results = json.loads((out / "results.json").read_text())
    n_figures = sum(len(results["sections"][name]["figures"]) for name, _ in study.SECTIONS)
    assert len(page.images) == n_figures
    assert all(i["complete"] and i["width"] > 300 and i["height"] > 150 for i in page.images)
    assert page.frame_canvases and all(c["webgl"] and c["width"] > 300 for c in page.frame_canvases)
    assert page.screenshot.std() > 0.05
    scene = render(out / "scene.html", tmp_path / "scene.png")
    assert scene.errors == [] and scene.canvases[0]["webgl"]
    assert scene.screenshot.std() > 0.05


def test_bad_design_names_and_values_are_usage_errors(tmp_path, capsys):
    assert main(["study", "--out", str(tmp_path), "--set", "leg_lenght=0.07"]) == 2
    err = capsys.readouterr().err
    assert "design parameter 'leg_lenght'" in err and "leg_length" in err
    assert main(["study", "--out", str(tmp_path), "--set", "theta0=95deg"]) == 2
    assert "theta0" in capsys.readouterr().err
    assert not any(tmp_path.iterdir()), "nothing is written for a bad design"


def test_an_unwritable_output_directory_fails_before_any_work(tmp_path, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(study, "SECTIONS", [("design", lambda ctx: calls.append(1))])
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    assert main(["study", "--out", str(blocker / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "cannot write to the output directory" in err and str(blocker / "out") in err
    assert calls == []


def test_design_files_give_the_same_design_as_set(tmp_path):
    from puu_pin.cli.args import read_design_file

    path = tmp_path / "design.toml"
    path.write_text(
        '# the paper with longer legs\nmobility = "3T"\nr = "50mm"\ntheta0 = "60deg"\nleg_length = 0.09\n'
    )
    expected = puu_pin.Design.from_params(mobility="3T", r=0.05, theta0=math.radians(60), leg_length=0.09)
    assert puu_pin.Design.from_params(**read_design_file(path)) == expected
    tabled = tmp_path / "tabled.toml"
    tabled.write_text('[design]\nmobility = "3T"\nr = 0.05\ntheta0 = "60deg"\nleg_length = "90mm"\n')
    assert puu_pin.Design.from_params(**read_design_file(tabled)) == expected
    from puu_pin.cli.args import design_from_args
    from puu_pin.cli.main import build_parser

    args = build_parser().parse_args(["info", "--design", str(path), "--set", "L=80mm"])
    assert design_from_args(args).leg_length == pytest.approx(0.08)


def test_bad_design_files_are_named_in_the_error(tmp_path, capsys):
    broken = tmp_path / "broken.toml"
    broken.write_text("r = = 5\n")
    assert main(["info", "--design", str(broken)]) == 2
    assert "broken.toml' is not valid TOML" in capsys.readouterr().err
    assert main(["info", "--design", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml" in capsys.readouterr().err
    odd = tmp_path / "odd.toml"
    odd.write_text("r = true\n")
    assert main(["info", "--design", str(odd)]) == 2
    assert "design parameter 'r' = True" in capsys.readouterr().err
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("radius = 0.05\n")
    assert main(["info", "--design", str(unknown)]) == 2
    assert "'radius'" in capsys.readouterr().err


def test_the_scene_falls_back_to_a_tilt_sweep_when_the_plan_is_infeasible(tmp_path):
    robot = puu_pin.load()
    ctx = StudyContext(robot=robot, out=tmp_path, quick=True)
    ctx.section = "scene"
    plan = puu_pin.plan_drilling(robot, *STUDY_HOLE)
    plan.feasible, plan.reason = False, "made infeasible by the test"
    ctx.cache["plan"] = plan
    section = scene_section(ctx)
    assert "A tilt sweep (the drilling plan is infeasible: made infeasible by the test)" in section.body
    assert ctx.results["scene_frames"] == 40
    # The page: self-contained, the scene's commands embedded with the animation (its size is
    # meshcat's bundle, not ours).
    import re

    page = (tmp_path / "scene.html").read_text()
    assert page.lstrip().startswith("<!DOCTYPE html>") and not re.search(r"<script[^>]+src=", page)
    blobs = re.findall(r'"data:application/octet-binary;base64,([^"]+)"', page)
    commands = b"".join(base64.b64decode(b) for b in blobs)
    first_visual = robot.mechanism.visual_model.geometryObjects[0].name
    assert b"set_animation" in commands and first_visual.encode() in commands
