"""The workspace: classification against the IK, singularity and collision layers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import puu_pin
from puu_pin.analysis import workspace_grid as ws
from puu_pin.analysis.conditioning import MIN_INVERSE_CONDITION
from puu_pin.analysis.workspace_result import COLLISION, NOT_EVALUATED, REACHABLE, SINGULAR, WorkspaceResult
from puu_pin.collision.queries import default_scene, evaluate
from puu_pin.kinematics import inverse as ik
from puu_pin.kinematics.singularities import singularity
from puu_pin.report.plots.workspace import plot_cloud, plot_slices
from puu_pin.stop_signals import Terminated


@pytest.fixture(scope="module")
def robot():
    return puu_pin.load()


@pytest.fixture(scope="module")
def result(robot):
    return ws.workspace(robot, grid=(25, 25, 9), progress=False)


def test_statuses_agree_with_ik_singularity_and_collisions(robot, result):
    design = robot.design
    c = result.coords
    sol = ik.solve(design, alpha=c[:, 0], beta=c[:, 1], z=c[:, 2])
    failed = ~sol.ok
    np.testing.assert_array_equal(result.status[failed], sol.reason[failed])
    np.testing.assert_array_equal(result.leg[failed], sol.leg[failed])
    ok = np.flatnonzero(sol.ok)
    kappa = singularity(design, c[ok]).condition
    np.testing.assert_allclose(result.inverse_condition[ok], 1 / kappa, rtol=1e-12)
    singular = result.status[ok] == SINGULAR
    np.testing.assert_array_equal(singular, 1 / kappa < MIN_INVERSE_CONDITION)
    rest = ok[~singular]
    report = evaluate(default_scene(robot.design), c[rest], sol.d[rest], exact=True)
    np.testing.assert_array_equal(result.status[rest] == COLLISION, report.any)
    hit = report.any
    np.testing.assert_array_equal(result.pair[rest[hit]], report.first[hit])
    assert {REACHABLE, COLLISION, ik.REACH, ik.STROKE, ik.U_JOINT} <= set(np.unique(result.status))
    assert result.complete and result.n_done == len(c)
    counts = result.counts()
    assert sum(v for k, v in counts.items() if not k.startswith("collision ")) == len(c)
    assert counts.get("collision", 0) == sum(v for k, v in counts.items() if k.startswith("collision "))


def test_tip_positions(robot, result):
    ok = np.flatnonzero(result.reachable)[:20]
    c = result.coords[ok]
    pose = robot.platform_pose(alpha=c[:, 0], beta=c[:, 1], z=c[:, 2])[1]
    for k, placement in zip(ok, pose, strict=True):
        tip = placement.translation - robot.design.drill_offset * placement.rotation[:, 2]
        np.testing.assert_allclose(result.tip[k], tip, atol=1e-14)


def test_singularity_margin_and_collision_switch(robot):
    loose = ws.workspace(robot, grid=(15, 15, 5), collisions=False, min_inverse_condition=0.0, progress=False)
    strict = ws.workspace(
        robot, grid=(15, 15, 5), collisions=False, min_inverse_condition=0.45, progress=False
    )
    assert not np.any(loose.status == COLLISION) and not np.any(loose.status == SINGULAR)
    became = (loose.status == REACHABLE) & (strict.status == SINGULAR)
    assert became.sum() > 10
    assert np.all(strict.inverse_condition[became] < 0.45)
    assert np.all(strict.inverse_condition[strict.reachable] >= 0.45)
    with_bone = ws.workspace(robot, grid=(15, 15, 5), min_inverse_condition=0.0, progress=False)
    np.testing.assert_array_equal(with_bone.reachable | (with_bone.status == COLLISION), loose.reachable)


def test_volume_gci_and_boundary_inside_the_reachable_set(robot):
    z0 = robot.design.home_height
    small = ((-0.1, 0.1), (-0.1, 0.1), (z0 - 0.005, z0 + 0.005))
    result = ws.workspace(robot, grid=(5, 5, 3), ranges=small, progress=False)
    assert result.reachable.all()
    assert result.volume() == pytest.approx(0.2 * 0.2 * 0.01, rel=1e-12)
    assert result.gci() == pytest.approx(np.mean(result.inverse_condition))
    edge = result.boundary().reshape(5, 5, 3)
    expected = np.ones((5, 5, 3), dtype=bool)
    expected[1:-1, 1:-1, 1:-1] = False
    np.testing.assert_array_equal(edge, expected)
    assert result.tip_volume()["hull_m3"] > 0


def test_boundary_of_a_grid_separates_reachable_from_not(result):
    edge = result.boundary().reshape(result.grid_shape)
    ok = result.reachable.reshape(result.grid_shape)
    assert np.all(ok[edge])
    interior = ok & ~edge
    for axis in range(3):
        for shift in (-1, 1):
            neighbour = np.roll(ok, shift, axis=axis)
            idx = np.argwhere(interior)
            inside = (idx[:, axis] + shift >= 0) & (idx[:, axis] + shift < ok.shape[axis])
            assert np.all(neighbour[tuple(idx[inside].T)])


def test_tilt_extremes_match_the_samples(robot, result):
    tilt = result.tilt()
    ok = result.reachable
    alpha, beta = result.coords[:, 0], result.coords[:, 1]
    assert tilt["all_z"]["alpha_max_rad"] == pytest.approx(alpha[ok].max())
    assert tilt["all_z"]["beta_min_rad"] == pytest.approx(beta[ok].min())
    line = ok & (beta == 0.0)
    assert tilt["all_z"]["alpha_max_at_beta0_rad"] == pytest.approx(alpha[line].max())
    assert tilt["all_z"]["beta_min_at_alpha0_rad"] == pytest.approx(beta[ok & (alpha == 0.0)].min())
    z_axis = result.axes[2]
    assert [lvl["z_m"] for lvl in tilt["levels"]] == pytest.approx(list(z_axis))
    for lvl in tilt["levels"]:
        sel = ok & np.isclose(result.coords[:, 2], lvl["z_m"])
        if sel.any():
            assert lvl["alpha_min_rad"] == pytest.approx(alpha[sel].min())
        else:
            assert math.isnan(lvl["alpha_min_rad"])


def test_random_sample_is_seeded_and_has_a_boundary(robot):
    a = ws.workspace(robot, samples=3000, seed=3, progress=False)
    b = ws.workspace(robot, samples=3000, seed=3, progress=False)
    np.testing.assert_array_equal(a.coords, b.coords)
    np.testing.assert_array_equal(a.status, b.status)
    ranges = np.asarray(a.settings["ranges"])
    assert np.all(a.coords >= ranges[:, 0]) and np.all(a.coords <= ranges[:, 1])
    edge = a.boundary()
    assert 0 < edge.sum() < a.reachable.sum()
    assert a.grid_shape is None and a.summary()["samples"] == 3000


def test_save_and_load_round_trip(tmp_path, result):
    path = result.save(tmp_path / "ws")
    assert path.suffix == ".npz"
    back = WorkspaceResult.load(path)
    assert back.design == result.design
    assert back.settings == result.settings
    assert back.pair_names == result.pair_names
    for name in ("coords", "status", "leg", "pair", "inverse_condition", "tip"):
        np.testing.assert_array_equal(getattr(back, name), getattr(result, name))
    assert back.summary()["gci"] == pytest.approx(result.summary()["gci"])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"grid": (0, 5, 5)}, r"grid \(0, 5, 5\): three positive integer"),
        ({"grid": (5, 5)}, r"grid \(5, 5\)"),
        ({"samples": 0}, r"samples 0: a positive integer"),
        ({}, r"exactly one of grid"),
        ({"grid": (3, 3, 3), "samples": 5}, r"exactly one of grid"),
        ({"grid": (3, 3, 3), "ranges": ((1, 0), (0, 1), (0, 1))}, r"ranges\[0\] = \(1.0, 0.0\)"),
        ({"grid": (3, 3, 3), "min_inverse_condition": 1.5}, r"min_inverse_condition must be in \[0, 1\)"),
    ],
)
def test_bad_input(robot, kwargs, message):
    with pytest.raises(ValueError, match=message):
        ws.workspace(robot, progress=False, **kwargs)


@pytest.mark.parametrize("interrupt", [KeyboardInterrupt, Terminated])
def test_interruption_goes_on_with_the_finished_blocks(robot, monkeypatch, tmp_path, interrupt):
    # The interrupt is raised on, not turned into a partial return: a study calling the
    # workspace must stop too (it ran on to "complete" and exit 0 when the run swallowed it).
    original = ws._classify
    calls = {"n": 0}

    def flaky(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise interrupt()
        return original(*args, **kwargs)

    monkeypatch.setattr(ws, "_classify", flaky)
    with pytest.raises(interrupt) as raised:
        ws.workspace(robot, grid=(10, 10, 10), chunk=300, progress=False, out=tmp_path / "w.npz")
    result = raised.value.partial
    assert not result.complete and result.error == "interrupted"
    assert (tmp_path / "w.npz").is_file()
    assert result.n_done == 600
    assert np.all(result.status[600:] == NOT_EVALUATED) and np.all(result.status[:600] >= 0)
    assert result.summary()["evaluated"] == 600


def test_failure_half_way_raises_with_the_partial_result_saved(robot, monkeypatch, tmp_path):
    original = ws._classify
    calls = {"n": 0}

    def broken(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 2:
            raise RuntimeError("disk on fire")
        return original(*args, **kwargs)

    monkeypatch.setattr(ws, "_classify", broken)
    out = tmp_path / "partial.npz"
    message = r"after 400 of 1000 samples \(RuntimeError: disk on fire\)"
    with pytest.raises(ws.WorkspaceError, match=message) as info:
        ws.workspace(robot, grid=(10, 10, 10), chunk=400, progress=False, out=out)
    assert info.value.partial.n_done == 400
    saved = WorkspaceResult.load(out)
    assert not saved.complete and saved.n_done == 400 and "disk on fire" in saved.error


def test_plots_are_written(tmp_path, result):
    import matplotlib.image as mpimg

    for color in ("condition", "reason"):
        for fn in (plot_slices, plot_cloud):
            path = fn(result, tmp_path / f"{fn.__name__}_{color}.png", color=color)
            image = mpimg.imread(path)
            assert image.shape[0] > 300 and image.shape[1] > 300
            # Not blank: several distinct colours.
            assert len(np.unique(image.reshape(-1, image.shape[2])[:, :3].round(2), axis=0)) > 5
    with pytest.raises(ValueError, match=r"color must be 'condition' or 'reason'"):
        plot_slices(result, tmp_path / "x.png", color="rainbow")


# Design sweeps (one workspace per design, on Dask) are puu_pin.studies.sweep's: tests/test_sweep.py.


def test_cli_workspace(tmp_path, capsys):
    from puu_pin.cli.main import main

    out = tmp_path / "ws"
    assert main(["workspace", "--grid", "9,9,5", "--no-progress", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "GCI (mean 1/kappa)" in text and "tilt over all z [deg]" in text
    for name in (
        "workspace.npz",
        "summary.json",
        "slices_condition.png",
        "slices_reason.png",
        "cloud_reason.png",
    ):
        assert (out / name).stat().st_size > 0
    saved = WorkspaceResult.load(out / "workspace.npz")
    assert saved.grid_shape == (9, 9, 5) and saved.settings["bone"] == "procedural"
    assert main(["workspace", "--grid", "0,3,3", "--no-progress"]) == 2
    assert "grid (0, 3, 3)" in capsys.readouterr().err
    assert main(["workspace", "--grid", "3,3,3", "--bone-units", "cm"]) == 2
    assert "bone units 'cm'" in capsys.readouterr().err
    assert main(["workspace", "--grid", "3,3,3", "--bone-pose", "0,0,-75mm,0,0,0"]) == 2
    assert "through the base" in capsys.readouterr().err
    assert main(["workspace", "--grid", "5,5,3", "--no-collisions", "--sweep", "leg_length=50mm,100mm",
                 "--workers", "0", "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "leg_length" in text and text.count(" ok ") == 2
