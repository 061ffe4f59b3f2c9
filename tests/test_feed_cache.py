"""The feed cache of :func:`~puu_pin.collision.evaluate_minima` (the moving parts' placements and
the robot pairs' distances, kept by feed across bone placements) against computing them afresh.

The key is complete when every call of a drilling plan or direction map, replayed with the
uncached route, gives the bits the cached run gave, although most of those calls were hits from
another placement of the same feed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import puu_pin
from puu_pin.analysis import SHAFT_TOP, STUDY_HOLE
from puu_pin.analysis import drilling_plan as planning
from puu_pin.analysis.drill_directions import direction_map
from puu_pin.collision import default_scene, minima, place_bone
from puu_pin.collision.moving_parts import placements
from puu_pin.collision.robot_pairs import robot_distances
from puu_pin.design import Design
from puu_pin.kinematics import inverse as ik


def _uncached(scene, coords, d, exact):
    """The route the cache replaces: both computed at every call."""
    pl = placements(scene.design, coords, d)
    with np.errstate(invalid="ignore"):
        return pl, robot_distances(scene, pl, exact)


def _same(a, b):
    (ra, da), (rb, db) = a, b
    assert ra.pairs == rb.pairs
    for name in ("colliding", "drilling", "valid"):
        np.testing.assert_array_equal(getattr(ra, name), getattr(rb, name))
    np.testing.assert_array_equal(ra.distances.distance, rb.distances.distance)
    np.testing.assert_array_equal(ra.distances.exact, rb.distances.exact)
    assert (da is None) == (db is None)
    if da is not None:
        np.testing.assert_array_equal(da, db)  # bit for bit (NaN and inf included)


@pytest.fixture(scope="module")
def robot():
    return puu_pin.load()


@pytest.mark.parametrize("which", ["plan", "map"])
def test_every_call_replayed_uncached_gives_the_same_bits(monkeypatch, robot, which):
    calls = []

    def evaluate(*args, **kwargs):
        result = minima.evaluate_minima(*args, **kwargs)
        calls.append((args, kwargs, result))
        return result

    minima._robot_cache.clear()
    monkeypatch.setattr(planning, "evaluate_minima", evaluate)
    if which == "plan":
        planning.plan_drilling(robot, *STUDY_HOLE)
    else:
        direction_map(robot, SHAFT_TOP, 0.010, (0.0, 30.0), (0.0, 180.0))
    feeds = {(a[1].tobytes(), a[2].tobytes()) for a, _, _ in calls}
    assert len(calls) > len(feeds) >= 1  # placements sharing a feed: the cache was used
    monkeypatch.setattr(minima, "_robot_part", _uncached)
    for args, kwargs, result in calls:
        _same(minima.evaluate_minima(*args, **kwargs), result)


def test_two_bone_placements_of_one_feed(monkeypatch):
    """The second placement's hit against its own uncached result, and the first's."""
    scene = default_scene(Design())
    bone = scene.bone.bone
    z = np.linspace(0.05, 0.08, 16)
    coords = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    d = ik.solve(scene.design, alpha=coords[:, 0], beta=coords[:, 1], z=z).d
    # Two placements clear of the robot (with minima) and one where the bit meets the bone.
    shifts = ([0.0, 0.0, -0.04], [0.002, 0.0, -0.04], [0.0, 0.0, 0.0])
    scenes = [
        place_bone(scene, bone.rotation, bone.translation + np.array(dx), tabulate=False) for dx in shifts
    ]
    sets = [list(range(len(scene.pairs)))]
    minima._robot_cache.clear()
    cached = [minima.evaluate_minima(s, coords, d, sets) for s in scenes]
    assert len(minima._robot_cache) == 1
    assert np.isfinite(d).all() and [dist is None for _, dist in cached] == [False, False, True]
    monkeypatch.setattr(minima, "_robot_part", _uncached)
    for s, result in zip(scenes, cached, strict=True):
        _same(minima.evaluate_minima(s, coords, d, sets), result)


def test_key_and_bounds():
    scene = default_scene(Design())
    z = np.linspace(0.05, 0.08, 5)
    coords = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    d = ik.solve(scene.design, alpha=coords[:, 0], beta=coords[:, 1], z=z).d
    minima._robot_cache.clear()
    assert np.isfinite(d).all()
    pl, robot = minima._robot_part(scene, coords, d, True)
    assert minima._robot_part(scene, coords, d, True)[1] is robot  # a hit
    assert not pl.a.flags.writeable and not next(iter(robot.values())).flags.writeable
    assert d.flags.writeable and coords.flags.writeable  # the caller's arrays are not frozen
    # Every input the results read is in the key: exactness, clearance, design, dimensions, feed.
    others = [
        (scene, coords, d, False),
        (dataclasses.replace(scene, clearance=0.001), coords, d, True),
        (default_scene(Design(leg_length=0.06)), coords, d, True),
        (dataclasses.replace(scene, dims=dataclasses.replace(scene.dims)), coords, d, True),
        (scene, coords + np.array([0.0, 0.0, 1e-12]), d, True),
        (scene, coords, d + 1e-12, True),
    ]
    for args in others:
        assert minima._robot_part(*args)[1] is not robot
    for k in range(minima.ROBOT_CACHE_SIZE + 3):
        minima._robot_part(scene, coords, d + k * 1e-9, True)
    assert len(minima._robot_cache) == minima.ROBOT_CACHE_SIZE


def test_feed_poses_against_computing_them():
    """The plan's IK and 1/kappa, kept by feed, against the calls they replace."""
    from puu_pin.analysis import feed_poses as fp
    from puu_pin.analysis.conditioning import condition_number
    from puu_pin.kinematics import velocity_maps

    fp._cache.clear()
    for design in (Design(), Design(leg_length=0.06), Design(mobility="3T")):
        for z in (np.linspace(0.05, 0.08, 9), np.linspace(0.05, 0.3, 9)):  # reachable, and not all
            coords = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
            sol, inv_kappa = fp.feed_poses(design, coords)
            again = fp.feed_poses(design, coords.copy())
            assert again[0] is sol  # a hit
            ref = ik.solve(design, **{n: coords[:, k] for k, n in enumerate(design.coordinates)})
            for name in ("d", "reason", "leg", "margin"):
                np.testing.assert_array_equal(getattr(sol, name), getattr(ref, name))
            if ref.ok.all():
                expected = 1.0 / condition_number(design, velocity_maps(design, coords, ref.d).J)
                np.testing.assert_array_equal(inv_kappa, expected)
                assert not inv_kappa.flags.writeable
            else:
                assert inv_kappa is None
    assert len(fp._cache) == 6
    for k in range(fp.FEED_CACHE_SIZE + 2):
        fp.feed_poses(Design(), np.array([[0.0, 0.0, 0.05 + 1e-4 * k]]))
    assert len(fp._cache) == fp.FEED_CACHE_SIZE
