"""Collision-checking throughput: poses per second with all scene pairs, on one core.

Run: ``/work/venv/bin/python bench/bench_workspace.py [--poses N] [--seed S]``

Measures, on the same seeded sample of reachable poses of the default design with the default
bone scene (all 42 pairs):

- fast: :func:`puu_pin.collision.queries.evaluate` with ``exact=False`` (the workspace's path: verdicts
  exact, far pairs keep a bound), from independent coordinates and actuator displacements;
- exact: the same with every distance exact;
- from d: :func:`puu_pin.collision.queries.collisions` from actuator displacements (FK included);
- workspace: :func:`puu_pin.analysis.workspace_grid.workspace` on a 41 x 41 x 21 grid (every sample, most of
  them refused by the IK before any collision check);
- baseline: ``pin.computeDistances`` per pose on :func:`puu_pin.collision.reference.geometry_model` (same
  shapes, same pairs), the configuration built by ``configuration_from_pose``;

and prints each rate with its ratio to the baseline measured in this run. Best of 3 repeats.

With ``--coal``, where the exact path's time goes: per bone part, coal's distance query against
the bone's BVH (as the exact path makes it), the same with ``coal.ComputeDistance`` (the cached
functor), with the result seeded by the exact answer itself (the best any warm start of the BVH
traversal could do), with coal's default GJK tolerance, and for the part's bounding sphere (the
cheapest shape coal has: what remains is the BVH traversal), plus the cost of one Python call
into coal on a one-triangle BVH.
"""

from __future__ import annotations

import os

# One core: keep BLAS and friends from spreading onto others (set before numpy loads).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402
import timeit  # noqa: E402

import coal  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

import puu_pin  # noqa: E402
from puu_pin.collision.queries import collisions, default_scene, evaluate  # noqa: E402
from puu_pin.collision.reference import geometry_model  # noqa: E402
from puu_pin.kinematics import inverse as ik  # noqa: E402
from puu_pin.kinematics.jacobians import full_pose  # noqa: E402
from puu_pin.kinematics.manifold import configuration_from_pose  # noqa: E402


def sample(design, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    out_c, out_d = [], []
    while sum(len(c) for c in out_c) < n:
        z0, stroke = design.home_height, design.stroke
        angles = rng.uniform(-0.8, 0.8, (n, 2))
        c = np.column_stack([angles, rng.uniform(z0 - stroke, z0 + stroke, n)])
        result = ik.solve(design, alpha=c[:, 0], beta=c[:, 1], z=c[:, 2])
        out_c.append(c[result.ok])
        out_d.append(result.d[result.ok])
    return np.concatenate(out_c)[:n], np.concatenate(out_d)[:n]


def coal_breakdown(scene, coords: np.ndarray, d: np.ndarray, n: int = 300) -> None:
    """Print, per bone part, the microseconds of a coal query and of its variants (see the doc)."""
    from puu_pin.collision.bone_model import distance_request
    from puu_pin.collision.bone_pairs import _bone_parts
    from puu_pin.collision.moving_parts import placements

    pl = placements(scene.design, coords[:n], d[:n])
    names = tuple(a for a, b in scene.pairs if b == "bone")
    parts = _bone_parts(scene, pl, names)
    bvh, identity = scene.bone.bvh, coal.Transform3s()

    def run(shape, part, request, seed=None, functor=False, target=bvh):
        result, out = coal.DistanceResult(), np.empty(n)
        call = coal.ComputeDistance(shape, target) if functor else None
        start = time.perf_counter()
        for i in range(n):
            result.clear()
            if seed is not None:
                result.min_distance = seed[i]  # coal prunes every BVH node farther than this
            placement = coal.Transform3s(part.rot[i], part.pos[i])
            if call is not None:
                out[i] = call(placement, identity, request, result)
            else:
                out[i] = coal.distance(shape, placement, target, identity, request, result)
        return (time.perf_counter() - start) / n * 1e6, out

    triangle = coal.BVHModelOBBRSS()
    triangle.beginModel(1, 3)
    triangle.addVertices(np.eye(3))
    triangle.addTriangles(np.array([[0, 1, 2]]))
    triangle.endModel()
    floor, _ = run(coal.Sphere(0.01), parts[names[0]], distance_request(), target=triangle)
    print(f"coal per bone part, {n} poses, microseconds a query (Python call floor: {floor:.1f} us)")
    header = ("query", "functor", "seeded", "tol 1e-6", "sphere")  # seeded: by the exact answer + 1 nm
    print(f"  {'part':<11} {'shape':<9} " + " ".join(f"{h:>8}" for h in header))
    total = 0.0
    for name, part in parts.items():
        t, exact = run(part.shape, part, distance_request())
        t_f, v_f = run(part.shape, part, distance_request(), functor=True)
        t_s, v_s = run(part.shape, part, distance_request(), seed=exact + 1e-9)
        t_d, _ = run(part.shape, part, coal.DistanceRequest())
        s = part.shape
        if isinstance(s, coal.Box):
            bound = float(np.linalg.norm(s.halfSide))
        elif isinstance(s, coal.Cylinder):
            bound = float(np.hypot(s.radius, s.halfLength))
        else:
            bound = float(s.radius + s.halfLength)
        t_b, _ = run(coal.Sphere(bound), part, distance_request())
        total += t
        row = " ".join(f"{v:8.1f}" for v in (t, t_f, t_s, t_d, t_b))
        same = "functor equal" if np.array_equal(v_f, exact) else "functor DIFFERS"
        print(
            f"  {name:<11} {type(s).__name__:<9} {row}   "
            f"({same}; seeded off by {np.max(np.abs(v_s - exact)):.0e} m)"
        )
    print(f"  sum over the parts: {total:.0f} us a pose -> at most {1e6 / total:.0f} poses/s from coal alone")


def best(fn, repeats: int = 3) -> float:
    """Seconds of the best of ``repeats`` calls."""
    return min(timeit.repeat(fn, repeat=repeats, number=1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=20000, help="poses per timed run")
    parser.add_argument("--baseline-poses", type=int, default=500, help="poses for the per-pose baseline")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--coal", action="store_true", help="also break the exact path's coal time down")
    args = parser.parse_args()

    robot = puu_pin.load()
    scene = default_scene(robot.design)
    coords, d = sample(robot.design, args.poses, args.seed)
    evaluate(scene, coords[:100], d[:100], exact=False)  # warm up

    t_fast = best(lambda: evaluate(scene, coords, d, exact=False))
    t_exact = best(lambda: evaluate(scene, coords, d, exact=True), repeats=1)
    t_from_d = best(lambda: collisions(robot.design, d, scene=scene), repeats=1)

    m = min(args.baseline_poses, len(coords))
    gm = geometry_model(robot.mechanism, scene)
    gd = pin.GeometryData(gm)
    q = configuration_from_pose(robot.mechanism, full_pose(robot.design, coords[:m]), d[:m])

    def baseline() -> None:
        for qk in q:
            pin.computeDistances(robot.model, robot.data, gm, gd, qk)

    t_base = best(baseline) / m  # seconds per pose

    # The whole workspace classification (IK with limits, J and kappa, collisions) on a grid.
    from puu_pin.analysis.workspace_grid import workspace

    grid = (41, 41, 21)
    t_ws = best(lambda: workspace(robot, grid=grid, scene=scene, progress=False), repeats=1)
    n_ws = int(np.prod(grid))

    fast = evaluate(scene, coords, d, exact=False)
    rate_base = 1.0 / t_base
    print(
        f"puu_pin collision benchmark: {len(scene.pairs)} pairs, {len(coords)} reachable poses "
        f"(seed {args.seed}), one core, best of 3"
    )
    print(f"  poses colliding: {int(fast.any.sum())} ({100 * fast.any.mean():.1f} %)")
    print(f"  {'path':<46} {'poses/s':>10} {'x baseline':>11}")
    for name, seconds in (
        ("fast (verdicts exact, far pairs bounded)", t_fast / len(coords)),
        ("exact (every distance exact)", t_exact / len(coords)),
        ("from d (FK + fast)", t_from_d / len(coords)),
        ("baseline pin.computeDistances per pose", t_base),
    ):
        print(f"  {name:<46} {1.0 / seconds:>10.0f} {(1.0 / seconds) / rate_base:>11.1f}")
    print(f"  workspace() on a {grid} grid (all samples, reachable or not): {n_ws / t_ws:.0f} samples/s")
    target = 20000
    rate = len(coords) / t_fast
    verdict = "met" if rate >= target else "NOT met"
    print(f"  target >= {target} poses/s with all pairs: {verdict} ({rate:.0f})")
    exact_rate = len(coords) / t_exact
    verdict = "met" if exact_rate >= 10000 else "NOT met"
    print(f"  target >= 10000 poses/s exact (robot.distances' path): {verdict} ({exact_rate:.0f})")
    if args.coal:
        coal_breakdown(scene, coords, d)


if __name__ == "__main__":
    main()
