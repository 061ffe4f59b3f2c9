"""The rendering with xacro's parsing work reused is plain xacro's, byte for byte."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import xacro
from support import random_design

from puu_pin.description import render_urdf, xacro_arguments, xacro_path
from puu_pin.description.urdf import XACRO_RELATIVE
from puu_pin.description.xacro_eval import reused_parsing
from puu_pin.design import Design, Deviations
from puu_pin.design.deviations import MAX_OFFSET, MAX_TILT


def _plain_xacro(design: Design) -> str:
    """The reference: xacro's own processing, nothing swapped, as urdf.py calls it."""
    saved = xacro.root_dir
    xacro.root_dir = str(xacro_path().parent.parent)
    try:
        document = xacro.process_file(XACRO_RELATIVE, mappings=xacro_arguments(design))
    finally:
        xacro.root_dir = saved
    return document.toprettyxml(indent="  ")


def _random_deviations(rng: np.random.Generator) -> Deviations:
    return Deviations(
        base=rng.uniform(-MAX_OFFSET, MAX_OFFSET, (3, 3)),
        rail=rng.uniform(-MAX_TILT, MAX_TILT, (3, 2)),
        platform=rng.uniform(-MAX_OFFSET, MAX_OFFSET, (3, 3)),
        length=rng.uniform(-MAX_OFFSET, MAX_OFFSET, 3),
        zero=rng.uniform(-MAX_OFFSET, MAX_OFFSET, 3),
    )


def _designs() -> list[Design]:
    rng = np.random.default_rng(14)
    designs = [Design(), Design(mobility="3T")]
    for i in range(20):
        design = random_design(rng, mobility=("2R1T", "3T")[i % 2])
        if i % 4 >= 2:  # half of each mobility as built
            design = dataclasses.replace(design, deviations=_random_deviations(rng))
        designs.append(design)
    # a few deviations on one component only (arguments present for some legs and kinds)
    designs.append(dataclasses.replace(Design(), deviations={"leg_2.rail": (0.0, 0.01)}))
    designs.append(dataclasses.replace(Design(mobility="3T"), deviations={"leg_3.zero": -0.002}))
    return designs


def test_reused_parsing_renders_plain_xacros_bytes_for_many_designs():
    designs = _designs()
    assert any(not d.deviations.is_zero for d in designs)
    assert {d.mobility for d in designs} == {"2R1T", "3T"}
    for design in designs:
        expected = _plain_xacro(design)
        assert render_urdf(design) == expected
        with reused_parsing():  # and the swapped functions alone, called directly
            document = xacro.process_file(str(xacro_path()), mappings=xacro_arguments(design))
        assert "${" not in expected
        assert document.toprettyxml(indent="  ").count("<joint ") == expected.count("<joint ")


def test_xacro_is_restored_after_the_block_even_on_error():
    original = (xacro.eval_text, xacro.safe_eval)
    with pytest.raises(RuntimeError), reused_parsing():
        assert (xacro.eval_text, xacro.safe_eval) != original
        raise RuntimeError("inside")
    assert (xacro.eval_text, xacro.safe_eval) == original


@pytest.mark.parametrize(
    "text",
    ["${1 +}", "${__import__('os')}", "${undefined_name * 2}", "a ${1/0} b", "$(bad_extension x)"],
)
def test_errors_are_plain_xacros(text):
    def message(run):
        symbols = xacro.Table(xacro._global_symbols)
        with pytest.raises(Exception) as caught:
            run(text, symbols)
        return type(caught.value), str(caught.value)

    expected = message(xacro.eval_text)
    with reused_parsing():
        assert message(xacro.eval_text) == expected


def test_values_and_types_are_plain_xacros():
    texts = ["${1 + 2}", "${pi / 2}", "x ${1} y ${2.5}", "plain", "$${escaped}", "${'a' + 'b'}", "${[1, 2]}"]
    for text in texts:
        expected = xacro.eval_text(text, xacro.Table(xacro._global_symbols))
        with reused_parsing():
            got = xacro.eval_text(text, xacro.Table(xacro._global_symbols))
        assert type(got) is type(expected)
        assert got == expected
