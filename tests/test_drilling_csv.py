"""``drill.csv`` formatted in one pass (issue 22, fourth round) against ``csv.writer`` row by row.

:func:`puu_pin.drilling.write_run` formats every row with one ``%`` over Python floats; the
reference below is the route it replaced (``csv.writer``, each value formatted alone). The
files must be the same bytes: on a drilling run, and on the same run with NaN, infinities,
negative zero, tiny and huge values written into its arrays.
"""

import csv
import dataclasses

import numpy as np
import pytest

from puu_pin.drilling import default_hole, simulate, write_run


def reference_csv(run, path):
    """``drill.csv`` as first written: csv.writer, one formatted value at a time."""
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["t_s", "depth_m", "thrust_N", "thrust_measured_N", "torque_Nm", "feed_command_m_s"]
            + [f"tip_{a}_m" for a in "xyz"]
            + [f"f{i}_N" for i in (1, 2, 3)]
            + [f"d{i}_m" for i in (1, 2, 3)]
        )
        for k in range(run.t.size):
            writer.writerow(
                [f"{run.t[k]:.6f}"]
                + [f"{x:.9e}" for x in (run.depth[k], run.thrust[k], run.thrust_measured[k], run.torque[k])]
                + [f"{run.feed_command[k]:.9e}"]
                + [f"{x:.9e}" for x in run.tip[k]]
                + [f"{x:.9e}" for x in run.actuator_forces[k]]
                + [f"{x:.9e}" for x in run.d[k]]
            )


@pytest.fixture(scope="module")
def run(robot_2r1t):
    entry, target = default_hole(robot_2r1t.design)
    return simulate(robot_2r1t, entry, target, rate_hz=500.0, heat=False)


def _same_bytes(run, tmp_path):
    folder = tmp_path / "fast"
    folder.mkdir()
    csv_path, json_path = write_run(run, folder)
    reference_csv(run, tmp_path / "reference.csv")
    assert csv_path.read_bytes() == (tmp_path / "reference.csv").read_bytes()
    assert json_path.exists()
    return csv_path


def test_drill_csv_equals_the_csv_writer_route(run, tmp_path):
    path = _same_bytes(run, tmp_path)
    assert len(path.read_bytes().splitlines()) == run.t.size + 1


def test_drill_csv_special_values_equal_the_csv_writer_route(run, tmp_path):
    special = [np.nan, np.inf, -np.inf, -0.0, 5e-324, 1.7e308, -123456.789e-30]
    odd = {}
    names = ("depth", "thrust", "thrust_measured", "torque", "feed_command", "tip", "actuator_forces", "d")
    for name in names:
        a = np.array(getattr(run, name), dtype=float, copy=True)
        flat = a.reshape(a.shape[0], -1)
        for k, value in enumerate(special):
            flat[3 + k, k % flat.shape[1]] = value
        odd[name] = a
    t = run.t.copy()
    t[1], t[2] = -0.0, 1e-7  # the time's %.6f: a negative zero and a value that rounds to 0
    _same_bytes(dataclasses.replace(run, t=t, **odd), tmp_path)
