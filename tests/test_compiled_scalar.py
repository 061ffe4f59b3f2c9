"""The compiled one-pose FK and configuration against the Python route they replace (the reference)."""

from __future__ import annotations

import numpy as np
import pytest

import puu_pin
from puu_pin.exceptions import KinematicsError, UnreachablePoseError
from puu_pin.kinematics import forward, manifold, unlimited
from puu_pin.kinematics.pose import POSE_FIELDS


def _outcome(call):
    """(value, None) or (None, (type, message)) of a call."""
    try:
        return call(), None
    except (UnreachablePoseError, KinematicsError, ValueError) as error:
        return None, (type(error), str(error))


@pytest.fixture(scope="module", params=["2R1T", "3T"])
def robot(request):
    return puu_pin.load(mobility=request.param)


@pytest.mark.parametrize("spread", [0.5, 1.3])
def test_fk_and_configuration_are_the_python_route(robot, spread):
    """Random displacements (within the stroke, and beyond it: every kind of failure)."""
    design, mechanism = robot.design, robot.mechanism
    rng = np.random.default_rng(7)
    failures = successes = 0
    for d in rng.uniform(-spread * design.stroke, spread * design.stroke, (300, 3)):
        pose, error = _outcome(lambda: robot.fk(d))  # noqa: B023
        ref, ref_error = _outcome(lambda: forward._fk_single(design, d, None, "raise", True))  # noqa: B023
        assert error == ref_error
        q, q_error = _outcome(lambda: robot.configuration(d))  # noqa: B023
        q_ref, q_ref_error = _outcome(
            lambda: manifold._configuration_single(mechanism, d, None, True, "raise")  # noqa: B023
        )
        assert q_error == q_ref_error
        if error is not None:
            failures += 1
            assert np.isnan(robot.configuration(d, on_failure="nan")).all()
            assert not robot.fk(d, on_failure="nan").mask
            continue
        successes += 1
        for field in POSE_FIELDS:
            assert abs(float(getattr(pose, field)) - float(getattr(ref, field))) <= 1e-15, field
            assert np.ndim(getattr(pose, field)) == 0
        assert pose.mask and type(pose.mask) is np.bool_
        np.testing.assert_allclose(q, q_ref, rtol=0, atol=1e-14)
        assert manifold.closure_error(mechanism, q) < 1e-12
        np.testing.assert_allclose(
            robot.ik(**dict(zip(robot.coordinates, pose.coordinates(robot.coordinates), strict=True))),
            d,
            atol=1e-12,
        )
    assert successes > 20 and (spread < 1 or failures > 20)


def test_u_joint_failures_take_the_python_route():
    """With a tight U-joint limit some in-stroke poses fail on the passive angles."""
    robot = puu_pin.load(proximal_u_limit=0.35, distal_u_limit=0.35)
    rng = np.random.default_rng(4)
    reasons = set()
    for d in rng.uniform(-robot.design.stroke, robot.design.stroke, (200, 3)):
        fast = _outcome(lambda: robot.fk(d))  # noqa: B023
        ref = _outcome(lambda: forward._fk_single(robot.design, d, None, "raise", True))  # noqa: B023
        assert fast[1] == ref[1]
        if ref[1] is not None:
            reasons.add(ref[1][1])
    assert any("U-joint" in r for r in reasons), reasons


def test_unlimited_design_and_the_closure_check():
    robot = puu_pin.load(unlimited(puu_pin.Design()))
    d = np.array([0.01, -0.02, 0.015])
    q = robot.configuration(d)
    np.testing.assert_allclose(
        q, manifold._configuration_single(robot.mechanism, d, None, True, "raise"), atol=1e-14
    )
    q_bad = q.copy()
    q_bad[3] += 1e-6
    with pytest.raises(KinematicsError, match="does not close"):
        manifold._verify_closed(robot.mechanism, q_bad, d)
    q_bad[3] = np.nan
    assert np.isnan(manifold.closure_error(robot.mechanism, q_bad))


@pytest.mark.parametrize(
    "d, match",
    [
        (np.array([0.0, np.nan, 0.0]), "must be finite"),
        (np.array([0.0, np.inf, 0.0]), "must be finite"),
        (np.zeros(4), "shape"),
    ],
)
def test_bad_input_keeps_its_typed_errors(d, match):
    robot = puu_pin.load()
    with pytest.raises(ValueError, match=match):
        robot.fk(d)
    with pytest.raises(ValueError, match=match):
        robot.configuration(d)


def test_other_inputs_take_the_general_route():
    """Lists, integers, float32 and a seed give the general route's answers."""
    robot = puu_pin.load()
    d = np.array([0.01, -0.005, 0.003])
    q = robot.configuration(d)
    for other in (d.tolist(), d.astype(np.float32).astype(float), np.asarray(d, order="F")):
        np.testing.assert_allclose(robot.configuration(other), q, atol=1e-14)
    np.testing.assert_allclose(robot.configuration(np.zeros(3, dtype=int)), robot.neutral(), atol=1e-14)
    seeded = robot.fk(d, seed=robot.fk(d))
    assert abs(float(seeded.z) - float(robot.fk(d).z)) < 1e-15
    with pytest.raises(ValueError, match="on_failure"):
        robot.fk(d, on_failure="ignore")
    with pytest.raises(ValueError, match="on_failure"):
        robot.configuration(d, on_failure="ignore")


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
def test_clearly_closed_only_accepts_what_closure_error_accepts(mobility):
    """The isIdentity test against the log6 residual: closed, slightly open and open q, NaN."""
    robot = puu_pin.load(mobility=mobility)
    mech = robot.mechanism
    rng = np.random.default_rng(11)
    accepted = refused = 0
    for _ in range(150):
        d = rng.uniform(-0.5, 0.5, 3) * robot.design.stroke
        q = robot.configuration(d, verify=False, on_failure="nan")
        if np.isnan(q).any():
            continue
        # perturbations from 1e-13 to 1e-8 rad: the residual straddles the tolerance 1e-10
        q = q + rng.normal(0.0, 1.0, q.size) * 10.0 ** rng.uniform(-13.0, -8.0)
        fast = manifold.clearly_closed(mech, q)
        residual = manifold.closure_error(mech, q)
        if fast:
            accepted += 1
            assert residual < manifold.CLOSURE_TOLERANCE
        else:
            refused += 1
            assert not residual < 0.3 * manifold.CLOSURE_TOLERANCE  # it refuses only near or above
    assert accepted > 20 and refused > 20
    q[0] = np.nan
    assert not manifold.clearly_closed(mech, q)
