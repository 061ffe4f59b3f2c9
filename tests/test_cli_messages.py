"""Bad command lines get one line on stderr naming the option and what is valid, and exit 2."""

import pytest

from puu_pin.cli.main import join_negative_values, main


def _one_line(argv, capsys):
    status = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1, err
    return err[0]


@pytest.mark.parametrize("grid", ["-5,5,5", "0,5,5", "5,5", "a,b,c"])
def test_a_bad_grid_names_the_option_and_what_is_valid(grid, capsys):
    line = _one_line(["workspace", "--grid", grid], capsys)
    assert "grid" in line and ("positive integer" in line or "three integers" in line)


def test_argparse_usage_errors_are_one_line(capsys):
    line = _one_line(["urdf"], capsys)
    assert "--out" in line and "--help" in line
    line = _one_line(["workspace", "--no-such-option"], capsys)
    assert "--no-such-option" in line


def test_negative_values_join_their_option_and_nothing_else():
    assert join_negative_values(["workspace", "--grid", "-5,5,5"]) == ["workspace", "--grid=-5,5,5"]
    assert join_negative_values(["x", "--z-mm", "-.5,3"]) == ["x", "--z-mm=-.5,3"]
    assert join_negative_values(["x", "--json", "--grid", "3,3,3"]) == ["x", "--json", "--grid", "3,3,3"]
    assert join_negative_values(["x", "--a=-1", "-h"]) == ["x", "--a=-1", "-h"]


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--polar-deg", "1e308"),
        ("--polar-deg", "-1"),
        ("--polar-deg", "nan"),
        ("--azimuth-deg", "720"),
        ("--polar-deg", ""),
    ],
)
def test_plan_angles_outside_their_range_are_one_line(option, value, capsys):
    line = _one_line(["plan", "--entry-mm", "0,0,10", "--target-mm", "0,0,-2", option, value], capsys)
    assert option in line and "deg" in line
