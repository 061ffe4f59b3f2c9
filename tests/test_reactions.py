"""The joint reactions' batched route against the per-sample Pinocchio route it replaced."""

from __future__ import annotations

import numpy as np
import pytest
from reactions_reference import reference_reactions

import puu_pin
from puu_pin import dynamics as dy
from puu_pin.description import GRAVITY
from puu_pin.dynamics.reactions import joint_reactions

# Relative to the largest reaction: the same spatial products, summed in another order.
TOLERANCE = 1e-13


def _states(robot, n, seed):
    rng = np.random.default_rng(seed)
    d = rng.uniform(-0.15, 0.15, (n, 3)) * robot.design.stroke
    return d, rng.normal(0, 0.05, (n, 3)), rng.normal(0, 1.0, (n, 3)), rng.normal(0, 10.0, (n, 6))


def _both(mechanism, res):
    ws = dy.solver_cache(mechanism)
    lam = res.closure_wrench.reshape(len(res), -1)
    W = res.tool_wrench if np.any(res.tool_wrench) else None
    fast = joint_reactions(ws, res.q, res.q_dot, res.q_ddot, lam, W)
    slow = reference_reactions(ws, res.q, res.q_dot, res.q_ddot, lam, W)
    return fast, slow


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
@pytest.mark.parametrize("wrench", [True, False])
def test_reactions_match_the_reference(mobility, wrench):
    robot = puu_pin.load(mobility=mobility)
    d, dd, ddd, w = _states(robot, 40, seed=11)
    res = robot.inverse_dynamics(d, dd, ddd, tool_wrench=w if wrench else None, reactions=True)
    fast, slow = _both(robot.mechanism, res)
    assert fast.shape == slow.shape == (40, robot.model.nv, 6)
    scale = np.abs(slow).max()
    assert scale > 1.0  # a real load, not a vacuous comparison
    assert np.abs(fast - slow).max() <= TOLERANCE * scale
    # What the result carries is the batched route's.
    assert np.array_equal(res.joint_reactions, fast)


def test_reactions_of_a_tilted_feed_match_the_reference():
    """The study's case: a drilling feed under its load, gravity tilted with the placed base."""
    robot = puu_pin.load()
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.3), -np.sin(0.3)], [0.0, np.sin(0.3), np.cos(0.3)]])
    feed = dy.feed_dynamics(robot.mechanism, rate_hz=250.0, gravity=tilt.T @ GRAVITY, reactions=True)
    res = feed.result
    # feed_dynamics builds its own model for the tilted gravity: the reference needs that one.
    mechanism = puu_pin.description.build_mechanism(robot.design)
    mechanism.model.gravity.linear = tilt.T @ GRAVITY
    fast, slow = _both(mechanism, res)
    scale = np.abs(slow).max()
    assert np.abs(fast - slow).max() <= TOLERANCE * scale
    assert np.abs(res.joint_reactions - slow).max() <= TOLERANCE * scale
    # The slider transmits its actuator force along its rail (z of its LOCAL frame).
    assert np.allclose(res.reaction("actuator_1")[:, 2], res.force[:, 0], rtol=1e-9, atol=1e-9)
