"""Bad input gets a typed error naming the value and what is valid (items 5, 10-13, 16, 18-20)."""

import pytest

import puu_pin
from puu_pin.cli.main import main
from puu_pin.exceptions import DesignError


def _one_line(argv, capsys):
    status = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1, err
    return err[0]


def test_a_binary_design_file_is_named(tmp_path, capsys):
    path = tmp_path / "bin.toml"
    path.write_bytes(bytes(range(256)) * 4)
    line = _one_line(["info", "--design", str(path)], capsys)
    assert str(path) in line and "not a text file" in line


def test_an_endless_design_file_is_refused_without_reading_it_all(capsys):
    line = _one_line(["info", "--design", "/dev/zero"], capsys)  # would read until memory runs out
    assert "/dev/zero" in line and "bytes" in line


def test_a_huge_design_file_is_refused_by_its_size(tmp_path, capsys):
    path = tmp_path / "big.toml"
    path.write_text("# padding\n" * 200_000)
    line = _one_line(["info", "--design", str(path)], capsys)
    assert "2000000 bytes" in line


@pytest.mark.parametrize("design", ["foo", {"r": 0.05}, 3.0])
def test_load_of_something_that_is_not_a_design_is_a_design_error(design):
    with pytest.raises(DesignError, match="a Design, or keyword parameters") as caught:
        puu_pin.load(design)
    assert caught.value.parameter == "design"
