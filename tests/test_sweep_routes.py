"""The sweep's fast collision routes against the routes they replace (issue 22, third round)."""

from __future__ import annotations

import dataclasses

import coal
import numpy as np
import pinocchio as pin
import pytest

from puu_pin import Design
from puu_pin.analysis import drilling_plan as drill_plan
from puu_pin.collision import BoneError, drill_line, minima, place_bone, queries
from puu_pin.collision.bone_model import coal_distance, distance_request
from puu_pin.collision.scene import base_shapes
from puu_pin.collision.segments import frame_z_along
from puu_pin.kinematics import solve


def _bit_in_hole_reference(scene, pl, line, rows):
    """The route before the spanning cylinder: one coal query for each row's exposed part."""
    geom = scene.bone
    top, tip, radius = pl.segments(scene)["drill_bit"]
    u, e = np.asarray(line.direction, dtype=float), np.asarray(line.entry, dtype=float)
    ok = np.zeros(pl.p.shape[0], dtype=bool)

    def off_line(x):
        rel = x - e
        along = rel @ u
        return np.linalg.norm(rel - along[:, None] * u, axis=1), along

    off_tip, depth_tip = off_line(tip)
    off_top, depth_top = off_line(top)
    aligned = (off_tip <= line.tolerance) & (off_top <= line.tolerance)
    aligned &= depth_tip <= line.depth + line.tolerance
    request, result = distance_request(), coal.DistanceResult()
    Rb, tb = geom.bone.rotation, geom.bone.translation
    for i in rows[aligned[rows]]:
        stop = -line.mouth
        if depth_top[i] >= stop:
            ok[i] = True
            continue
        s_b, e_b = (e + depth_top[i] * u - tb) @ Rb, (e + min(depth_tip[i], stop) * u - tb) @ Rb
        exposed = coal.Cylinder(radius, float(np.linalg.norm(e_b - s_b)))
        rot = frame_z_along((e_b - s_b)[None])[0]
        ok[i] = coal_distance(exposed, rot, 0.5 * (s_b + e_b), geom.bvh, request, result) > scene.clearance
    return ok


def _recorded_bit_calls(monkeypatch, designs):
    """Every ``bit_in_hole`` call of the coverage criterion on ``designs``: (scene, pl, line, rows)."""
    from puu_pin.studies.criteria import Case, drilling_coverage

    calls = []
    fast = queries.bit_in_hole

    def record(scene, pl, line, rows):
        calls.append((scene, pl, line, rows.copy()))
        return fast(scene, pl, line, rows)

    monkeypatch.setattr(queries, "bit_in_hole", record)
    for design in designs:
        drilling_coverage(Case(design))
    monkeypatch.setattr(queries, "bit_in_hole", fast)
    return calls


def test_bit_in_hole_is_the_row_by_row_reference(monkeypatch):
    """Same verdicts as one query a row, on the coverage's feeds, the spanning cylinder's
    shortcut and the row-by-row fallback both exercised (clearances set at and around the
    exposed parts' distances)."""
    calls = _recorded_bit_calls(monkeypatch, [Design(), Design(leg_length=0.08, theta0=1.3)])
    assert len(calls) >= 5
    fallbacks = []
    row_by_row = drill_line._exposed_clear

    def counted(*args):
        fallbacks.append(1)
        return row_by_row(*args)

    monkeypatch.setattr(drill_line, "_exposed_clear", counted)
    exposed_rows = 0
    for scene, pl, line, rows in calls:
        reference = _bit_in_hole_reference(scene, pl, line, rows)
        np.testing.assert_array_equal(drill_line.bit_in_hole(scene, pl, line, rows), reference)
        exposed_rows += int(reference.sum())
        # Clearances near and past this feed's exposed-part distance: verdicts flip, the same ones.
        for clearance in (5e-5, 1e-4, 2e-4, 3e-4):
            moved = dataclasses.replace(scene, clearance=clearance)
            np.testing.assert_array_equal(
                drill_line.bit_in_hole(moved, pl, line, rows), _bit_in_hole_reference(moved, pl, line, rows)
            )
    assert exposed_rows > 20
    assert fallbacks  # some clearance left the spanning cylinder within the margin or colliding
    assert len(fallbacks) < 5 * len(calls)  # and the shortcut decided the others


def test_verdicts_only_minima_are_the_exact_verdicts():
    """evaluate_minima with no column set (robot pairs by their bounds) against exact=True."""
    from puu_pin.collision import default_scene, evaluate, evaluate_minima

    design = Design()
    scene = default_scene(design)
    rng = np.random.default_rng(11)
    n = 400
    coords = np.column_stack(
        [
            rng.uniform(-0.3, 0.3, n),
            rng.uniform(-0.3, 0.3, n),
            design.home_height + rng.uniform(-0.03, 0.03, n),
        ]
    )
    sol = solve(design, alpha=coords[:, 0], beta=coords[:, 1], z=coords[:, 2])
    coords, d = coords[sol.ok], sol.d[sol.ok]
    exact = evaluate(scene, coords, d, exact=True)
    clear = ~exact.colliding.any(axis=1)
    assert clear.sum() > 50 and (~clear).sum() > 0
    for rows in (np.arange(len(coords)), np.flatnonzero(clear)):
        report, dist = evaluate_minima(scene, coords[rows], d[rows], [])
        np.testing.assert_array_equal(report.colliding, exact.colliding[rows])
        if dist is None:
            assert exact.colliding[rows].any()
            continue
        reference = exact.distances.distance[rows]
        assert np.all(dist <= reference)  # lower bounds where not exact
        # the robot pairs the broad phase kept as bounds are all beyond the clearance
        robot = [k for k, (_, b) in enumerate(scene.pairs) if b != "bone"]
        bounded = dist[:, robot] != reference[:, robot]
        assert np.all(dist[:, robot][bounded] > scene.clearance)
        assert bounded.any()


@pytest.mark.parametrize("changes", [{}, {"leg_length": 0.06, "theta0": 1.35}, {"stroke": 0.03}])
def test_sweep_rows_are_those_of_the_reference_routes(monkeypatch, changes):
    """Every default criterion of a design, fast routes against the ones they replace."""
    from puu_pin.studies import CRITERIA, DEFAULT_CRITERIA
    from puu_pin.studies.criteria import Case

    def values():
        case = Case(Design(**changes))
        return [CRITERIA[n].function(case) for n in DEFAULT_CRITERIA]

    fast = values()
    assemble = minima.assemble
    monkeypatch.setattr(queries, "bit_in_hole", _bit_in_hole_reference)
    # The reference computes the robot pairs exactly, itself (not the cached ones of the feed).
    monkeypatch.setattr(
        minima, "assemble", lambda scene, pl, _exact, *a, **_k: assemble(scene, pl, True, *a[:3])
    )
    assert values() == fast


def _base_check_reference(scene):
    """The bone check before the sampled bounds: the centre bound, then coal and the inside test."""
    geometry = scene.bone
    bone_tf = coal.Transform3s(geometry.placement.rotation, geometry.placement.translation)
    shapes = base_shapes(scene.dims)
    Rb, tb = geometry.placement.rotation, geometry.placement.translation
    at_centres, _ = geometry.grid.bounds(np.array([(p.translation - tb) @ Rb for _, p in shapes.values()]))
    for (name, (shape, placement)), lower in zip(shapes.items(), at_centres, strict=True):
        shape.computeLocalAABB()
        if lower - shape.aabb_radius > 1e-9:
            continue
        distance = coal.distance(
            shape,
            coal.Transform3s(placement.rotation, placement.translation),
            geometry.bvh,
            bone_tf,
            coal.DistanceRequest(),
            coal.DistanceResult(),
        )
        inside = lower <= 0.0 and geometry.bone.contains(placement.translation[None, :])[0]
        if distance <= 0.0 or inside:
            return f"{name} {'lies inside the bone' if inside and distance > 0 else 'intersects the bone'}"
    return ""


def _base_check_message(scene, rotation, translation):
    try:
        place_bone(scene, rotation, translation, tabulate=False)
    except BoneError as error:
        return str(error).split("base: ", 1)[1].split(";")[0]
    return ""


@pytest.mark.parametrize("changes", [{}, {"leg_length": 0.06, "theta0": 1.35}])
def test_base_check_sampled_bounds_name_the_same_shape(monkeypatch, changes):
    """The coverage's placements and random ones near and through the base: the same verdict and
    the same shape and wording as the check without the sampled bounds."""
    from puu_pin.studies.criteria import Case, drilling_coverage

    case = Case(Design(**changes))
    placed = []
    fast = drill_plan.place_bone

    def record(scene, rotation, translation, tabulate=True):
        placed.append((scene, rotation, translation))
        return fast(scene, rotation, translation, tabulate)

    monkeypatch.setattr(drill_plan, "place_bone", record)
    drilling_coverage(case)
    monkeypatch.setattr(drill_plan, "place_bone", fast)
    scene = case.scene
    bone = scene.bone.bone
    rng = np.random.default_rng(21)
    for _ in range(150):
        rotation = pin.exp3(rng.normal(size=3) * 0.3) @ bone.rotation
        translation = bone.translation + rng.uniform([-0.06, -0.06, -0.09], [0.06, 0.06, 0.04])
        placed.append((scene, rotation, translation))
    # and the bone lowered through the beams, on and off the base's centre
    for dz in np.linspace(-0.12, 0.0, 25):
        for dx in (0.0, 0.03, scene.dims.base_radius):
            placed.append((scene, bone.rotation, bone.translation + np.array([dx, 0.0, dz])))
    words: dict[str, int] = {}
    queries_fast = []
    distance = coal.distance

    def counted(*args):
        queries_fast.append(1)
        return distance(*args)

    for base_scene, rotation, translation in placed:
        monkeypatch.setattr(coal, "distance", counted)
        got = _base_check_message(base_scene, rotation, translation)
        monkeypatch.setattr(coal, "distance", distance)
        moved = dataclasses.replace(
            base_scene.bone,
            bone=dataclasses.replace(base_scene.bone.bone, rotation=rotation, translation=translation),
            placement=pin.SE3(rotation, translation),
        )
        assert got == _base_check_reference(dataclasses.replace(base_scene, bone=moved))
        word = got.split(" ", 1)[-1] if got else "clear"
        words[word] = words.get(word, 0) + 1
    assert words["clear"] > 20 and words["intersects the bone"] > 20
    # the sampled bounds decided most shapes: far fewer coal queries than placements
    assert len(queries_fast) < len(placed)


def _classify_failures_reference(design, idx, branch, gap2, d, angles, check_limits, reason, leg, margin):
    """The classification before the lazy passive angles: every failing pose's angles at once."""
    from puu_pin.kinematics.legs import BRANCH, REACH, STROKE, U_JOINT

    limits = np.array([design.proximal_u_limit] * 2 + [design.distal_u_limit] * 2)[None, :, None]
    checks = [(REACH, design.leg_length - np.sqrt(gap2[:, idx]))]
    if check_limits:
        checks.append((STROKE, design.stroke - np.abs(d[:, idx])))
        checks.append((U_JOINT, np.min(limits - np.abs(angles), axis=1)))
    pending = np.ones(idx.size, dtype=bool)
    if branch is not None:
        bad = branch[idx] <= 0.0
        reason[idx[bad]] = BRANCH
        margin[idx[bad]] = branch[idx[bad]]
        pending &= ~bad
    for code, margins in checks:
        margins = np.where(np.isnan(margins), -np.inf, margins)
        worst_leg = np.argmin(margins, axis=0)
        worst = margins[worst_leg, np.arange(idx.size)]
        hit = pending & ((worst <= 0.0) if code == REACH else (worst < 0.0))
        reason[idx[hit]] = code
        leg[idx[hit]] = worst_leg[hit]
        margin[idx[hit]] = worst[hit]
        pending &= ~hit
    if check_limits and pending.any():
        reason[idx[pending]] = U_JOINT
        leg[idx[pending]] = worst_leg[pending]
        margin[idx[pending]] = np.minimum(worst[pending], 0.0)


@pytest.mark.parametrize("mobility", ["2R1T", "3T"])
@pytest.mark.parametrize("check_limits", [True, False])
def test_ik_failures_classified_with_lazy_angles_as_before(monkeypatch, mobility, check_limits):
    """The numpy IK's failure classes, legs and margins (the workspace's statuses) with the
    passive angles computed only for the poses left to the U-joint check: the same bits as
    with every failing pose's angles, on a wide grid where every failure kind occurs."""
    from puu_pin.kinematics import inverse
    from puu_pin.kinematics.legs import BRANCH, REACH, STROKE, U_JOINT

    design = Design(mobility=mobility)
    rng = np.random.default_rng(3)
    n = 60_000
    wide = 1.6 if mobility == "2R1T" else design.leg_length * 1.2
    c0, c1 = rng.uniform(-wide, wide, n), rng.uniform(-wide, wide, n)
    c2 = design.home_height + rng.uniform(-1.2, 1.2, n) * design.stroke
    fast = inverse.solve_flat_reference(design, c0, c1, c2, check_limits, False)

    def old(design, idx, branch, gap2, d, angles_of, check_limits, reason, leg, margin):
        angles = angles_of(np.arange(idx.size))
        _classify_failures_reference(design, idx, branch, gap2, d, angles, check_limits, reason, leg, margin)

    monkeypatch.setattr(inverse, "_classify_failures", old)
    slow = inverse.solve_flat_reference(design, c0, c1, c2, check_limits, False)
    for name in ("d", "reason", "leg", "margin"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name))
    kinds = {int(k) for k in np.unique(slow.reason)}
    expected = {0, REACH} | ({STROKE, U_JOINT} if check_limits else set())
    expected |= {BRANCH} if mobility == "2R1T" else set()
    assert expected <= kinds, kinds


def test_grid_part_bounds_numpy_route_is_the_compiled_one():
    """part_bounds(compiled=False) (the base check's route before numba is loaded): the same bits."""
    from puu_pin.collision import default_scene

    grid = default_scene(Design()).bone.grid
    rng = np.random.default_rng(4)
    centre = 0.5 * (grid.box_lo + grid.box_hi)
    points = centre + rng.uniform(-0.15, 0.15, size=(40, 500, 3))
    interior = rng.uniform(size=500) < 0.7
    compiled, numpy_route = grid.part_bounds(points, interior), grid.part_bounds(points, interior, False)
    for a, b in zip(compiled, numpy_route, strict=True):
        np.testing.assert_array_equal(a, b)


def test_scene_without_numba_checks_the_base_by_numpy():
    """A scene built in a fresh process loads no numba for its base check."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from puu_pin import Design\n"
        "from puu_pin.collision import build_scene, load_bone\n"
        "build_scene(Design(), load_bone())\n"
        "print('numba' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_study_command_starts_the_compile_ahead_process_before_the_study_imports(tmp_path):
    """``puu-pin study`` makes its compile-ahead process before it imports the study (and with
    it every layer): the stamp's folder comes from a standard-library module."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from puu_pin.report import compile_ahead\n"
        "class Probe:\n"
        "    def __init__(self, mobility, wanted=True):\n"
        "        compile_ahead._stamp_path()\n"
        "        loaded = [m for m in ('puu_pin.report.study', 'puu_pin.collision', 'matplotlib')\n"
        "                  if m in sys.modules]\n"
        "        print('loaded', loaded, mobility, wanted, flush=True)\n"
        "        raise SystemExit(0)\n"
        "compile_ahead.Ahead = Probe\n"
        "from puu_pin.cli.main import main\n"
        f"main(['study', '--quick', '--out', {str(tmp_path / 'out')!r}])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert "loaded [] 2R1T True" in out.stdout, (out.stdout, out.stderr)
