"""The simulator's per-step stroke check against the numpy check it replaces: the same verdicts
and the same error (leg, margin, sample, text), at and around the stroke's ends."""

from __future__ import annotations

import numpy as np
import pytest

import puu_pin
from puu_pin.dynamics import simulation
from puu_pin.exceptions import UnreachablePoseError


def _reference(mechanism, d, t, k):
    """The check before: numpy over the three legs."""
    over = np.abs(d) - mechanism.design.stroke
    if over.max() > 0:
        leg = int(np.argmax(over))
        detail = f"the motion left the stroke at t = {t:.6g} s, d = {d[leg]:.6g} m"
        raise UnreachablePoseError(leg + 1, "stroke exceeded", -float(over[leg]), k, detail)


def _outcome(check, mechanism, d):
    try:
        check(mechanism, d, 0.123456789, 17)
    except UnreachablePoseError as error:
        return type(error), str(error), error.args
    return None


@pytest.fixture(scope="module")
def mechanism():
    return puu_pin.load().mechanism


def test_same_verdicts_and_errors(mechanism):
    s = mechanism.design.stroke
    up, down = np.nextafter(s, np.inf), np.nextafter(s, 0.0)
    special = [s, -s, up, -up, down, -down, 0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, 2 * s]
    rng = np.random.default_rng(22)
    cases = [rng.choice(special, 3) for _ in range(400)]
    cases += list(rng.uniform(-1.2 * s, 1.2 * s, (400, 3)))
    cases += [np.array([up, up, 0.0]), np.array([0.0, -up, up]), np.array([np.nan, up, 0.0])]
    raised = 0
    for d in cases:
        d = np.asarray(d, dtype=float)
        expected = _outcome(_reference, mechanism, d)
        assert _outcome(simulation._check_stroke, mechanism, d) == expected, d
        raised += expected is not None
    assert 0 < raised < len(cases)  # both verdicts were tested
