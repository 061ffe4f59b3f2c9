"""``write_feed_csv`` formatted in one pass (issue 22, fourth round) against ``csv.writer`` row by row.

The reference below is the route it replaced (``csv.writer``, each value formatted alone). The
files must be the same bytes: on a feed's dynamics, and on the same with NaN, infinities,
negative zero, tiny and huge values written into its arrays.
"""

import copy
import csv
import dataclasses

import numpy as np
import pytest

from puu_pin.dynamics import feed_dynamics, write_feed_csv
from puu_pin.dynamics.trajectory import PHASES


def reference_csv(path, feed):
    """The file as first written: csv.writer, one formatted value at a time."""
    traj, res, tool = feed.trajectory, feed.result, feed.tool
    power = res.force * res.d_dot
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["t_s", "phase"]
            + [f"d{i}_m" for i in (1, 2, 3)]
            + [f"f{i}_N" for i in (1, 2, 3)]
            + [f"power{i}_W" for i in (1, 2, 3)]
            + ["depth_m", "thrust_N", "torque_Nm"]
        )
        for k in range(len(traj)):
            writer.writerow(
                [f"{traj.t[k]:.6f}", PHASES[traj.phase[k]]]
                + [f"{x:.9e}" for x in res.d[k]]
                + [f"{x:.9e}" for x in res.force[k]]
                + [f"{x:.9e}" for x in power[k]]
                + [f"{tool.depth[k]:.9e}", f"{tool.wrench[k, 2]:.9e}", f"{tool.wrench[k, 5]:.9e}"]
            )


@pytest.fixture(scope="module")
def feed(robot_2r1t):
    return feed_dynamics(robot_2r1t.mechanism, rate_hz=500.0)


def _same_bytes(feed, tmp_path):
    fast = write_feed_csv(tmp_path / "fast.csv", feed)
    reference_csv(tmp_path / "reference.csv", feed)
    assert fast.read_bytes() == (tmp_path / "reference.csv").read_bytes()
    return fast


def test_feed_csv_equals_the_csv_writer_route(feed, tmp_path):
    path = _same_bytes(feed, tmp_path)
    assert len(path.read_bytes().splitlines()) == len(feed.trajectory) + 1
    assert set(feed.trajectory.phase.tolist()) == set(range(len(PHASES)))  # every phase's name


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # 1.7e308 times a rate
def test_feed_csv_special_values_equal_the_csv_writer_route(feed, tmp_path):
    special = [np.nan, np.inf, -np.inf, -0.0, 5e-324, 1.7e308, -123456.789e-30]

    def odd(a):
        a = np.array(a, dtype=float, copy=True)
        flat = a.reshape(a.shape[0], -1)
        for k, value in enumerate(special):
            flat[3 + k, k % flat.shape[1]] = value
        return a

    res = dataclasses.replace(feed.result, d=odd(feed.result.d), force=odd(feed.result.force))
    res.d_dot = odd(res.d_dot[:, ::-1])[:, ::-1]  # NaN and inf in the power, other columns
    tool = dataclasses.replace(
        feed.tool, depth=odd(feed.tool.depth), wrench=odd(feed.tool.wrench[:, ::-1])[:, ::-1]
    )
    t = feed.trajectory.t.copy()
    t[1], t[2] = -0.0, 1e-7  # the time's %.6f: a negative zero and a value that rounds to 0
    traj = copy.copy(feed.trajectory)
    object.__setattr__(traj, "t", t)  # past the trajectory's checks: only the text is tested
    _same_bytes(dataclasses.replace(feed, result=res, tool=tool, trajectory=traj), tmp_path)
