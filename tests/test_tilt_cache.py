"""The kept :func:`~puu_pin.kinematics.max_tilt` against computing it (the route it replaces)."""

from __future__ import annotations

import pytest

from puu_pin.design import Design
from puu_pin.kinematics import max_tilt
from puu_pin.kinematics import tilt_ranges as tr


@pytest.mark.parametrize("changes", [{}, {"leg_length": 0.05}, {"theta0": 1.0}, {"stroke": 0.03}])
@pytest.mark.parametrize("u_joints", [True, False])
def test_kept_result_is_the_computed_one(changes, u_joints):
    design = Design(**changes)
    tr._max_tilt_cached.cache_clear()
    first = max_tilt(design, u_joints)
    reference = tr._max_tilt(design, u_joints)
    assert first == reference  # the same floats (== on every value; none is NaN here)
    first["x_deg"] = -1.0  # a caller's dict is its own: the kept one is not changed
    again = max_tilt(Design(**changes), u_joints)  # an equal design: a hit
    assert again == reference and tr._max_tilt_cached.cache_info().hits == 1


def test_key_tells_designs_and_options_apart():
    tr._max_tilt_cached.cache_clear()
    base = Design()
    results = [max_tilt(base, True), max_tilt(base, False), max_tilt(base.replace(leg_length=0.06), True)]
    assert tr._max_tilt_cached.cache_info().misses == 3
    assert results[0] != results[2]
    assert max_tilt(Design(theta0=base.theta0), True) == results[0]  # equal numbers: a hit
    assert tr._max_tilt_cached.cache_info().misses == 3


def test_bounded():
    assert tr._max_tilt_cached.cache_info().maxsize == tr.TILT_CACHE_SIZE
