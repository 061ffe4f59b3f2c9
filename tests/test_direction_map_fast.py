"""The direction map's fast route (one plan per line, best-only clearances) against planning
every direction in full, one plan at a time (the reference)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import puu_pin
from puu_pin.analysis import SHAFT_TOP, STUDY_HOLE, hole
from puu_pin.analysis.drill_directions import direction_map
from puu_pin.analysis.drilling_plan import DrillingError, bone_surface, line_frame, plan_drilling
from puu_pin.collision import default_scene, evaluate_minima


@pytest.fixture(scope="module")
def robot():
    return puu_pin.load()


def reference_map(robot, entry, depth, polar_deg, azimuth_deg, **options):
    """Every direction planned in full with plan_drilling's defaults: (feasible, clearance, reason)."""
    scene = default_scene(robot.design)
    entry = np.asarray(entry, dtype=float)
    _, normal = bone_surface(scene, entry)
    frame = line_frame(normal, 0.0)
    out = {}
    for i, p in enumerate(np.radians(polar_deg)):
        for j, a in enumerate(np.radians(azimuth_deg)):
            u = frame @ np.array([math.sin(p) * math.cos(a), math.sin(p) * math.sin(a), math.cos(p)])
            try:
                plan = plan_drilling(robot, entry, entry + depth * u, scene=scene, **options)
            except DrillingError as error:
                out[i, j] = (False, math.nan, str(error))
                continue
            clearance = plan.margins["bone_clearance_m"] if plan.feasible else math.nan
            out[i, j] = (plan.feasible, clearance, plan.reason)
    return out


@pytest.mark.parametrize(
    ("entry", "depth", "polar", "azimuth", "options"),
    [
        # the study's map (polar 0 repeated over the azimuths), coarser
        (SHAFT_TOP, 0.010, (0.0, 30.0, 45.0), (0.0, 135.0, 270.0), {}),
        # steep directions: infeasible ones, and one past the largest incidence (a DrillingError)
        (SHAFT_TOP, 0.012, (0.0, 70.0, 80.0), (0.0, 90.0), {"yaws": 4, "heights": 2}),
    ],
)
def test_map_matches_planning_each_direction(robot, entry, depth, polar, azimuth, options):
    fast = direction_map(robot, entry, depth, polar, azimuth, **options)
    slow = reference_map(robot, entry, depth, polar, azimuth, **options)
    for (i, j), (feasible, clearance, reason) in slow.items():
        assert fast.feasible[i, j] == feasible
        assert fast.reason[i, j] == reason
        np.testing.assert_array_equal(fast.clearance[i, j], clearance)  # the same bits, NaN or not
    if depth == 0.012:  # the cases the second grid is there for
        assert not fast.feasible.all() and fast.feasible.any()
        assert any("from the inward surface normal" in r for r in fast.reason.ravel())


@pytest.mark.parametrize(
    "hole_args",
    [STUDY_HOLE, hole(0.0), hole(25.0), hole(40.0, across=True), hole(10.0, depth=0.004)],
)
def test_best_only_plans_the_same_placement(robot, hole_args):
    """(Three of these five holes leave placements unfinished: hole(0), hole(40, across), the short one.)"""
    full = plan_drilling(robot, *hole_args)
    best = plan_drilling(robot, *hole_args, best_only=True)
    assert best.feasible == full.feasible and best.reason == full.reason
    assert best.margins == full.margins
    # Every placement's verdict and reason as in full; a clearance only where it was finished.
    assert [(c.yaw, c.height, c.feasible, c.reason) for c in best.candidates] == [
        (c.yaw, c.height, c.feasible, c.reason) for c in full.candidates
    ]
    for b, f in zip(best.candidates, full.candidates, strict=True):
        assert (math.isnan(b.min_clearance) and f.feasible) or b.min_clearance == f.min_clearance or (
            math.isnan(b.min_clearance) and math.isnan(f.min_clearance)
        )
    if full.feasible:
        np.testing.assert_array_equal(best.d, full.d)
        assert best.base.isApprox(full.base, 0.0)
        clear = [c.min_clearance for c in full.candidates if c.feasible]
        # Every unfinished placement was no clearer than the chosen one.
        assert all(
            f.min_clearance <= full.margins["bone_clearance_m"]
            for b, f in zip(best.candidates, full.candidates, strict=True)
            if f.feasible and math.isnan(b.min_clearance)
        )
        assert max(clear) == full.margins["bone_clearance_m"]


def test_best_only_leaves_losers_unfinished(robot):
    best = plan_drilling(robot, *hole(0.0), best_only=True)
    assert sum(c.feasible and math.isnan(c.min_clearance) for c in best.candidates) >= 2


def test_minima_stop_at(robot):
    """A set's search stopped at a value: its minimum exact above it, proven at or below it else."""
    plan = plan_drilling(robot, *STUDY_HOLE)
    scene = plan.scene
    before = plan.tip_depth < -1e-3  # the bit still out of the bone: no drilling line needed
    coords, d = plan.coords[before], plan.d[before]
    ignore = (scene.index(("drill_bit", "bone")),)
    bone = [k for k, (_, b) in enumerate(scene.pairs) if b == "bone" and k not in ignore]
    _, exact = evaluate_minima(scene, coords, d, [bone], ignore=ignore)
    m = exact[:, bone].min()
    assert 0.0 < m < np.inf
    for stop in (0.5 * m, m - 1e-12, m, m + 1e-12, 1.5 * m):
        report, dist = evaluate_minima(scene, coords, d, [bone], ignore=ignore, stop_at=stop)
        assert not report.colliding.any()
        if stop < m:
            assert dist[:, bone].min() == m  # exact, as without a stop
        else:
            assert dist[:, bone].min() <= stop
