"""Fast paths against the slow, obviously correct routes they replace (issue: speed)."""

from __future__ import annotations

import numpy as np
import pytest

from puu_pin import Design
from puu_pin.kinematics import angle_range, feasible, solve, unlimited


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
@pytest.mark.parametrize("limited", [True, False])
@pytest.mark.parametrize("check_limits", [True, False])
def test_feasible_is_solve_ok(mobility, limited, check_limits):
    design = Design(mobility=mobility)
    design = design if limited else unlimited(design)
    rng = np.random.default_rng(3)
    n = 50_000
    if mobility == "2R1T":
        c = (rng.uniform(-2.5, 2.5, n), rng.uniform(-2.5, 2.5, n), rng.uniform(0.0, 0.15, n))
    else:
        c = (rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n), rng.uniform(0.0, 0.15, n))
    ok = solve(design, check_limits=check_limits, **dict(zip(design.coordinates, c, strict=True))).ok
    fast = feasible(design, *c, check_limits=check_limits)
    assert 0.005 < ok.mean() < 0.995  # both outcomes are exercised
    np.testing.assert_array_equal(fast, ok)


@pytest.mark.parametrize("axis", ["alpha", "beta"])
def test_feasible_at_the_tilt_boundary(axis):
    """Within 1e-12 rad of a range end, where rounding decides, both routes still agree."""
    design = Design()
    for d in (design, unlimited(design)):
        rng = angle_range(d, axis, "home")
        angles = np.concatenate([e + np.linspace(-1e-12, 1e-12, 201) for e in (rng.low, rng.high)])
        zero = np.zeros_like(angles)
        alpha, beta = (angles, zero) if axis == "alpha" else (zero, angles)
        z = np.full_like(angles, design.home_height)
        result = solve(d, alpha=alpha, beta=beta, z=z)
        ok = result.ok
        np.testing.assert_array_equal(ok, np.isfinite(result.d).all(axis=1))  # no OK with NaN d
        np.testing.assert_array_equal(feasible(d, alpha, beta, z), ok)
        assert ok.any() and not ok.all()


def _full_scan_first_failures(design, axis, grid, centre, z):
    """The reference: every scan angle at every height, then the first False each side."""
    angle, height = np.meshgrid(grid, z, indexing="xy")
    zero = np.zeros(angle.size)
    alpha, beta = (angle.ravel(), zero) if axis == "alpha" else (zero, angle.ravel())
    ok = solve(design, alpha=alpha, beta=beta, z=height.ravel()).ok.reshape(angle.shape)
    right, left = ok[:, centre:], ok[:, : centre + 1][:, ::-1]
    first = [np.where(side.all(axis=1), side.shape[1], np.argmin(side, axis=1)) for side in (right, left)]
    return first[0], first[1]


@pytest.mark.parametrize("axis", ["alpha", "beta"])
@pytest.mark.parametrize("changes", [{}, {"theta0": 1.05, "leg_length": 0.06}, {"stroke": 0.03}])
def test_outward_scan_is_the_full_scan(axis, changes):
    from puu_pin.kinematics import tilt_ranges as tr

    base = Design(**changes)
    grid = np.radians(np.arange(-tr.SPAN_DEG, tr.SPAN_DEG + tr.SCAN_DEG / 2, tr.SCAN_DEG))
    centre = int(np.argmin(np.abs(grid)))
    for design in (base, unlimited(base)):
        z0, span = design.home_height, 1.2 * design.stroke
        z = np.linspace(z0 - span, z0 + span, 23)
        fast = tr._first_failures(design, axis, grid, centre, z, "exact")
        reference = _full_scan_first_failures(design, axis, grid, centre, z)
        np.testing.assert_array_equal(fast[0], reference[0])
        np.testing.assert_array_equal(fast[1], reference[1])
        assert (reference[0] == 0).any() and (reference[0] > 1).any()  # both kinds of height


def test_slider_table_is_signed_bone_distance_entry_by_entry():
    """The table's batched inside test against one signed_bone_distance per entry."""
    import coal

    from puu_pin.collision import build_scene, load_bone
    from puu_pin.collision.bone_model import signed_bone_distance
    from puu_pin.collision.sliders import slider_pose, slider_table

    scene = build_scene(Design(), load_bone())
    box = coal.Box(*(2 * scene.dims.slider_half_extents))
    table = slider_table(scene.design, scene.dims, scene.bone, step=0.005)
    step, stroke = 0.005, scene.design.stroke
    d = np.arange(-stroke - step, stroke + 1.5 * step, step)  # the table's displacements, bit for bit
    for leg in range(3):
        reference = [signed_bone_distance(scene.bone, box, *slider_pose(scene.dims, leg, x)) for x in d]
        np.testing.assert_array_equal(table.distance[leg], reference)


@pytest.mark.parametrize(
    "changes", [{}, {"leg_length": 0.06, "theta0": 1.35}, {"stroke": 0.03, "platform_radius": 0.06}]
)
def test_coverage_stops_at_the_first_feasible_placement(changes):
    """The coverage criterion against planning every placement of every hole (the reference)."""
    from puu_pin.analysis import plan_drilling
    from puu_pin.studies.criteria import Case, drilling_coverage

    case = Case(Design(**changes))
    o = case.options
    feasible = []
    for entry, target in o.holes:
        if np.linalg.norm(np.subtract(entry, target)) >= case.design.bit_length:
            feasible.append(False)
            continue
        args = dict(scene=case.scene, yaws=o.plan_yaws, heights=o.plan_heights, step=o.plan_step)
        full = plan_drilling(case.robot, entry, target, **args)
        first = plan_drilling(case.robot, entry, target, first_feasible=True, **args)
        assert first.feasible == full.feasible
        assert len(first.candidates) <= len(full.candidates)
        # verdicts only: the same placements tried, with the same outcomes and reasons, the same
        # plan's feed, and no clearance claimed (none was computed)
        bare = plan_drilling(case.robot, entry, target, margins=False, **args)
        assert bare.feasible == first.feasible
        assert [(c.yaw, c.height, c.feasible, c.reason) for c in bare.candidates] == [
            (c.yaw, c.height, c.feasible, c.reason) for c in first.candidates
        ]
        if bare.feasible:
            np.testing.assert_array_equal(bare.d, first.d)
            assert set(bare.margins) == {"stroke_m", "inverse_condition"}
            assert all(bare.margins[k] == first.margins[k] for k in bare.margins)
            assert np.isnan(bare.candidates[-1].min_clearance)
        feasible.append(full.feasible)
    assert drilling_coverage(case) == sum(feasible) / len(o.holes)


def _minima_against_exact(scene, coords, d, ignore=()):
    from puu_pin.collision import evaluate, evaluate_minima

    bone_cols = [k for k, (_, b) in enumerate(scene.pairs) if b == "bone"]
    sets = [list(range(len(scene.pairs))), bone_cols]
    report, dist = evaluate_minima(scene, coords, d, sets, ignore=ignore)
    exact = evaluate(scene, coords, d, exact=True)
    np.testing.assert_array_equal(report.colliding, exact.colliding)
    if dist is None:
        assert exact.colliding.any()
        return None
    reference = exact.distances.distance.copy()
    reference[:, list(ignore)] = np.inf
    for cols in sets:
        fast, slow = dist[:, cols], reference[:, cols]
        assert fast.min() == slow.min()
        assert np.argmin(fast) == np.argmin(slow)
        assert np.all(fast <= slow)  # the rest are lower bounds (or exact)
    return dist


def test_evaluate_minima_is_the_exact_minimum():
    """Along a planned feed (before the bit enters) and on random poses, against exact=True."""
    from puu_pin.analysis import STUDY_HOLE, plan_drilling
    from puu_pin.collision import default_scene

    robot = __import__("puu_pin").load()
    plan = plan_drilling(robot, *STUDY_HOLE)
    assert plan.feasible
    before = plan.tip_depth < -0.002  # the bit still 2 mm or more above the entry
    bit = plan.scene.index(("drill_bit", "bone"))
    dist = _minima_against_exact(plan.scene, plan.coords[before], plan.d[before], ignore=(bit,))
    assert dist is not None and np.isfinite(dist[:, [k for k in range(dist.shape[1]) if k != bit]]).all()

    scene = default_scene(robot.design)
    rng = np.random.default_rng(5)
    n = 400
    coords = np.column_stack(
        [
            rng.uniform(-0.3, 0.3, n),
            rng.uniform(-0.3, 0.3, n),
            robot.design.home_height + rng.uniform(-0.03, 0.03, n),
        ]
    )
    ok = solve(robot.design, alpha=coords[:, 0], beta=coords[:, 1], z=coords[:, 2]).ok
    coords = coords[ok]
    d = solve(robot.design, alpha=coords[:, 0], beta=coords[:, 1], z=coords[:, 2]).d
    from puu_pin.collision import evaluate

    clear = ~evaluate(scene, coords, d, exact=False).colliding.any(axis=1)
    assert clear.sum() > 50 and (~clear).sum() > 0
    assert _minima_against_exact(scene, coords, d) is None  # some collide: verdicts only
    assert _minima_against_exact(scene, coords[clear], d[clear]) is not None


def test_default_scenes_share_the_bone_grid():
    """One distance grid for every design's default scene, with the distances of a fresh one."""
    from puu_pin.collision import build_scene, default_scene, evaluate, load_bone

    a, b = Design(), Design(leg_length=0.08)
    assert default_scene(a).bone.grid is default_scene(b).bone.grid
    fresh = build_scene(b, load_bone())
    assert fresh.bone.grid is not default_scene(b).bone.grid
    coords = np.column_stack(
        [np.linspace(-0.2, 0.2, 9), np.linspace(0.1, -0.1, 9), np.full(9, b.home_height)]
    )
    shared = evaluate(default_scene(b), coords, exact=True).distances.distance
    np.testing.assert_array_equal(shared, evaluate(fresh, coords, exact=True).distances.distance)
    np.testing.assert_array_equal(default_scene(b).bone.grid.sdf, fresh.bone.grid.sdf)
