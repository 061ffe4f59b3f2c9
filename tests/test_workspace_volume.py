"""One definition of the workspace volume, used everywhere, converging as the grid is refined."""

import numpy as np
import pytest

import puu_pin
from puu_pin.analysis import workspace
from puu_pin.studies.criteria import workspace_volume


def _fraction_times_box(result):
    return result.reachable.sum() / result.n_done * result.sample_volume()


def test_the_volume_converges_to_the_same_value_on_two_grids():
    robot = puu_pin.load()
    coarse = workspace(robot, grid=(41, 41, 21), collisions=False, progress=False)
    fine = workspace(robot, grid=(61, 61, 31), collisions=False, progress=False)
    # The workspace lies inside the box (no reachable sample on a face): samples x cell.
    for result, shape in ((coarse, (41, 41, 21)), (fine, (61, 61, 31))):
        cube = result.reachable.reshape(shape)
        assert not (cube[[0, -1]].any() or cube[:, [0, -1]].any() or cube[:, :, [0, -1]].any())
        ranges = np.asarray(result.settings["ranges"])
        cell = np.prod((ranges[:, 1] - ranges[:, 0]) / (np.array(shape) - 1))
        assert result.volume() == pytest.approx(result.reachable.sum() * cell, rel=1e-12)
    assert coarse.volume() == pytest.approx(fine.volume(), rel=0.015)  # measured 0.67 %
    # The old reading (fraction x box) was low by prod((N - 1)/N) and moved with the grid.
    assert _fraction_times_box(coarse) / coarse.volume() == pytest.approx(
        np.prod([40 / 41, 40 / 41, 20 / 21])
    )
    assert abs(_fraction_times_box(coarse) / _fraction_times_box(fine) - 1) > 0.03


def test_a_fully_reachable_box_is_its_own_volume_on_any_grid():
    robot = puu_pin.load()
    z0 = robot.design.home_height
    small = ((-0.05, 0.05), (-0.05, 0.05), (z0 - 0.004, z0 + 0.004))
    for grid in ((3, 3, 2), (7, 5, 4)):
        result = workspace(robot, grid=grid, ranges=small, collisions=False, progress=False)
        assert result.reachable.all()
        assert result.volume() == pytest.approx(0.1 * 0.1 * 0.008, rel=1e-12)


def test_the_sweep_criterion_and_the_random_sample_use_the_same_definition():
    robot = puu_pin.load()
    grid = workspace(robot, grid=(15, 15, 7), collisions=False, progress=False)

    class Case:
        workspace = grid

    assert workspace_volume(Case()) == grid.volume()
    sample = workspace(robot, samples=4000, seed=1, collisions=False, progress=False)
    assert sample.volume() == pytest.approx(_fraction_times_box(sample), rel=1e-12)
    # Monte Carlo against the grid: within 4 standard errors of the fraction
    p = sample.reachable.mean()
    error = 4 * np.sqrt(p * (1 - p) / 4000) * sample.sample_volume()
    fine = workspace(robot, grid=(61, 61, 31), collisions=False, progress=False)
    assert abs(sample.volume() - fine.volume()) < error
