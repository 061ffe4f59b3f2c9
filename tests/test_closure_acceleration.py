"""The closure acceleration's fast route (one Jacobian time variation) against the checked route.

``kinematics.acceleration`` takes :func:`~puu_pin.kinematics.manifold.fast_acceleration` where a
pose is clearly closed and clearly far from Type II, and the checked route (the SVD rank test,
the drift from the joint motions: ``checked_acceleration``) otherwise. Held here: the two
routes to 1e-10 of the largest entry on closed poses with random rates, on and off the
velocity manifold (the drift's last term is exact off it); finite differences of the closed
velocity; the fallback at a Type II pose and at an open configuration.
"""

import numpy as np
import pytest
from conftest import coords_kw, random_coordinates

import puu_pin
from puu_pin.kinematics import manifold
from puu_pin.kinematics.manifold import (
    TYPE_II_RATIO,
    acceleration,
    checked_acceleration,
    fast_acceleration,
    velocity,
)

TOL = 1e-10


def _closed_poses(robot, n, seed):
    coords = random_coordinates(robot, n, seed=seed, span=0.8)
    d = robot.ik(**coords_kw(robot, coords))
    return [manifold.configuration(robot.mechanism, dk) for dk in d]


@pytest.mark.parametrize("on_manifold", [True, False])
def test_fast_route_equals_the_checked_route(robot, on_manifold):
    mech = robot.mechanism
    rng = np.random.default_rng(7)
    worst = 0.0
    for q in _closed_poses(robot, 25, seed=11):
        d_dot, d_ddot = rng.normal(size=3) * 0.05, rng.normal(size=3)
        q_dot = velocity(mech, q, d_dot) if on_manifold else rng.normal(size=mech.model.nv)
        fast = fast_acceleration(mech, q, q_dot, d_ddot)
        assert fast is not None  # closed and far from Type II: the fast route answers
        ref = checked_acceleration(mech, q, q_dot, d_ddot)
        worst = max(worst, float(np.abs(fast - ref).max() / np.abs(ref).max()))
        assert np.array_equal(fast[mech.actuated_v], d_ddot)
    assert worst < TOL


def test_fast_route_against_finite_differences_of_the_closed_velocity(robot):
    # q(t) = configuration(d + d_dot t + d_ddot t^2 / 2), q_dot(t) = velocity(q(t), d_dot + d_ddot t)
    mech = robot.mechanism
    coords = random_coordinates(robot, 4, seed=5, span=0.6)
    rng = np.random.default_rng(6)
    h = 1e-4
    for d in robot.ik(**coords_kw(robot, coords)):
        d_dot, d_ddot = rng.normal(size=3) * 0.02, rng.normal(size=3) * 0.5

        def q_dot_at(t, d=d, d_dot=d_dot, d_ddot=d_ddot):
            q = manifold.configuration(mech, d + d_dot * t + 0.5 * d_ddot * t**2)
            return velocity(mech, q, d_dot + d_ddot * t)

        q = manifold.configuration(mech, d)
        fast = fast_acceleration(mech, q, velocity(mech, q, d_dot), d_ddot)
        fd = (q_dot_at(h) - q_dot_at(-h)) / (2 * h)
        assert np.abs(fast - fd).max() < 1e-6 * np.abs(fd).max()


def _near_type_two(robot, offset):
    from scipy.optimize import brentq

    z = robot.design.home_height
    a_star = brentq(lambda a: robot.singularity([a, 0.0, z]).det_B[0], 0.5, 1.4, xtol=1e-15)
    a = a_star + offset
    return manifold.configuration_from_pose(
        robot.mechanism,
        robot.platform_pose(alpha=np.array([a]), beta=np.array([0.0]), z=np.array([z]))[0],
        robot.ik(alpha=a, beta=0.0, z=z, check_limits=False)[None],
    )[0]


def test_type_two_goes_to_the_checked_route_which_refuses_it(robot_2r1t):
    mech = robot_2r1t.mechanism
    q = _near_type_two(robot_2r1t, 0.0)
    q_dot, d_ddot = np.zeros(mech.model.nv), np.array([0.1, 0.0, 0.0])
    assert fast_acceleration(mech, q, q_dot, d_ddot) is None
    with pytest.raises(puu_pin.SingularPoseError, match="Type II"):
        acceleration(mech, q, q_dot, d_ddot)


def test_fast_route_answers_only_where_the_checked_route_accepts(robot_2r1t):
    # approaching Type II: wherever the fast route answers, the SVD test passes by a factor 2
    mech = robot_2r1t.mechanism
    answered = refused = 0
    for offset in (1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, -1e-12, -1e-9, -1e-6):
        q = _near_type_two(robot_2r1t, offset)
        fast = fast_acceleration(mech, q, np.zeros(mech.model.nv), np.ones(3))
        if fast is None:
            refused += 1
            continue
        answered += 1
        sigma = np.linalg.svd(_matrix(mech, q), compute_uv=False)
        assert sigma[-1] > 2 * TYPE_II_RATIO * sigma[0]
    assert answered and refused


def _matrix(mech, q):
    from puu_pin.description import constraint_jacobian

    return np.vstack([constraint_jacobian(mech, q), manifold._selection(mech)])


def test_an_open_configuration_takes_the_checked_route(robot_2r1t):
    mech = robot_2r1t.mechanism
    q = _closed_poses(robot_2r1t, 1, seed=3)[0].copy()
    passive = np.setdiff1d(np.arange(mech.model.nq), mech.actuated_q)[0]
    q[passive] += 1e-9  # a passive joint off its closed value: a weld opens by about 1e-10 m
    q_dot, d_ddot = np.zeros(mech.model.nv), np.array([0.0, 0.2, -0.1])
    assert fast_acceleration(mech, q, q_dot, d_ddot) is None
    np.testing.assert_array_equal(
        acceleration(mech, q, q_dot, d_ddot), checked_acceleration(mech, q, q_dot, d_ddot)
    )


def test_other_argument_types_take_the_checked_route(robot_2r1t):
    mech = robot_2r1t.mechanism
    q = _closed_poses(robot_2r1t, 1, seed=4)[0]
    q_dot = velocity(mech, q, np.array([0.01, -0.02, 0.0]))
    for d_ddot in ([0.1, 0.0, -0.2], np.array([1, 0, 2]), np.zeros(4)):
        assert fast_acceleration(mech, q, q_dot, d_ddot) is None
    np.testing.assert_array_equal(
        acceleration(mech, q, q_dot, [0.1, 0.0, -0.2]), checked_acceleration(mech, q, q_dot, [0.1, 0.0, -0.2])
    )
    with pytest.raises(ValueError):
        acceleration(mech, q, q_dot, np.zeros(4))
