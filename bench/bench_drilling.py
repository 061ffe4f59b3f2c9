"""Drilling-run benchmarks: the closed loop and the heat solve against their references (issue 22).

Run: ``python bench/bench_drilling.py [--repeats 3] [--section] [--section-only]``

Two runs, each with the fast routes and with the references of tests/drilling_reference.py
(the controller as first written, SuperLU with its default ordering for the heat step, the dose
rate by pow), alternated in one process and timed best of ``--repeats``:

- ``section``: the study's "Drilling the hole" run (the femur's line through both cortices,
  2 mm/s, 500 Hz, 20 s of cooling), as ``report/sections/drilling_hole.py`` calls it;
- ``drill``: ``puu-pin drill``'s default example (the 3 mm plate, 1 kHz, the default heat).

For each: the whole ``simulate`` (loop and heat), the loop alone (``heat=False``), the closure
acceleration of one step (``kinematics.acceleration``'s fast route against the checked route
the reference loop takes, on 400 of the run's states), a step's passes (the loop's one shared
Jacobian pass against a pass for each of the tip, the acceleration and the inverse dynamics,
on the same states) and the heat solve alone
(``heat_of_run`` on the run's depth and power), in seconds, the ratio reference / fast, and the
largest difference of the results relative to each array's largest value. With
``--section`` also the study's section itself (``run_study(..., only=["drilling_hole"])``: the
run, its figures and files), fast against reference. ``--section-only`` times just that section
with whatever ``puu_pin`` is on the path and no reference (best of ``--repeats`` after a warm-up
call, wall and CPU seconds): run it with ``PYTHONPATH`` set to an older commit's ``src`` for the
"before" (it imports nothing of this branch).

One core per process (BLAS threads set to 1).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import importlib  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from contextlib import contextmanager  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import puu_pin  # noqa: E402
from puu_pin.drilling import HeatOptions, default_hole, simulate  # noqa: E402
from puu_pin.drilling.heat import heat_of_run  # noqa: E402
from puu_pin.process import thermal  # noqa: E402

SIMULATE = importlib.import_module("puu_pin.drilling.simulate")  # the module, not the function
ARRAYS = ("depth", "thrust", "torque", "thrust_measured", "tip", "actuator_forces", "d")


@contextmanager
def reference_routes():
    """The references in place of the fast routes, restored after."""
    # imported here: --section-only runs against an older puu_pin, which has no drilling.loop
    from drilling_reference import reference_dose_rate, reference_loop, reference_solver

    saved = SIMULATE.run_loop, thermal._solver, thermal.dose_rate
    SIMULATE.run_loop, thermal._solver, thermal.dose_rate = (
        reference_loop,
        reference_solver,
        reference_dose_rate,
    )
    try:
        yield
    finally:
        SIMULATE.run_loop, thermal._solver, thermal.dose_rate = saved


def timed(fn) -> tuple[float, object]:
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def best_pair(fn, repeats: int) -> tuple[float, float, object, object]:
    """Best seconds of fn() with the fast routes and with the references, alternated."""
    fast = ref = np.inf
    out_fast = out_ref = None
    for _ in range(repeats):
        seconds, out_fast = timed(fn)
        fast = min(fast, seconds)
        with reference_routes():
            seconds, out_ref = timed(fn)
        ref = min(ref, seconds)
    return fast, ref, out_fast, out_ref


def worst_difference(a, b) -> float:
    """Largest |a - b| over the run's arrays (and the heat maps), relative to each array's largest."""
    pairs = [(getattr(a, k), getattr(b, k)) for k in ARRAYS]
    if a.heat is not None:
        pairs += [(getattr(a.heat.thermal, k), getattr(b.heat.thermal, k)) for k in ("peak_c", "cem43")]
    worst = 0.0
    for x, y in pairs:
        scale = float(np.max(np.abs(x))) or 1.0
        worst = max(worst, float(np.max(np.abs(np.asarray(x) - np.asarray(y)))) / scale)
    return worst


def row(label: str, fast: float, ref: float, extra: str = "") -> None:
    print(f"  {label:<26}{fast:8.3f} s  reference {ref:8.3f} s  ratio {ref / fast:5.2f}  {extra}")


def bench_case(name: str, call, repeats: int) -> None:
    print(f"{name}:")
    fast, ref, run_fast, run_ref = best_pair(call, repeats)
    row("simulate (loop + heat)", fast, ref, f"max difference {worst_difference(run_fast, run_ref):.2g}")
    loop_fast, loop_ref, a, b = best_pair(lambda: call(heat=False), repeats)
    row(
        "loop (heat=False)",
        loop_fast,
        loop_ref,
        f"max difference {worst_difference(a, b):.2g}, steps {a.t.size}",
    )
    step_line(run_fast, call.robot)
    options = run_fast.heat.thermal
    power = run_fast.torque * run_fast.options["speed_rpm"] * 2 * np.pi / 60.0
    power = power + run_fast.thrust * np.maximum(np.gradient(run_fast.depth, run_fast.t), 0.0)
    cool = HeatOptions(cool_time=call.cool_time)
    diameter = run_fast.options["diameter_m"]
    heat_fast, heat_ref, h_fast, _ = best_pair(
        lambda: heat_of_run(run_fast.t, run_fast.depth, power, diameter, cool), repeats
    )
    cells = options.temperature_c.size
    steps = options.t.size - 1
    row(
        "heat solve",
        heat_fast,
        heat_ref,
        f"{steps} steps on {cells} cells, peak {h_fast.temperature_max_c:.6g} degC",
    )


def step_line(run, robot, samples: int = 400, repeats: int = 5) -> None:
    """The closure acceleration of one step, fast route against the checked route, on the run's states.

    The states: the run's actuator displacements and rates every few steps, closed (the
    configuration and the closure velocity), with random actuator accelerations; best of
    ``repeats`` passes over them, the two routes alternated.
    """
    from puu_pin.kinematics.manifold import checked_acceleration, configuration, fast_acceleration, velocity

    mech = robot.mechanism
    rows = np.linspace(0, run.t.size - 1, samples).astype(int)
    d_dot = np.gradient(run.d, run.t, axis=0)
    rng = np.random.default_rng(0)
    states = []
    for k in rows:
        q = configuration(mech, run.d[k])
        states.append((q, velocity(mech, q, d_dot[k]), rng.normal(size=3)))
    fast = ref = np.inf
    worst = 0.0
    for _ in range(repeats):
        t_fast, out_fast = timed(lambda: [fast_acceleration(mech, *x) for x in states])
        t_ref, out_ref = timed(lambda: [checked_acceleration(mech, *x) for x in states])
        fast, ref = min(fast, t_fast / samples), min(ref, t_ref / samples)
    for a, b in zip(out_fast, out_ref, strict=True):
        worst = max(worst, float(np.abs(a - b).max() / np.abs(b).max()))
    print(
        f"  {'closure acceleration, a call':<26}{fast * 1e6:8.1f} us reference {ref * 1e6:8.1f} us  "
        f"ratio {ref / fast:5.2f}  max difference {worst:.2g} ({samples} of the run's states)"
    )
    shared_line(robot, states, repeats)


def shared_line(robot, states, repeats: int) -> None:
    """A control step's kinematics and inverse dynamics: the loop's one pass against one pass each.

    Separate (the loop before issue 22's fourth round): the controller's ``forwardKinematics``
    and tip reads, ``fast_acceleration`` (its own Jacobian time variation) and
    ``inverse_dynamics_sample`` (its own ``computeJointJacobians`` and constraint Jacobian).
    Shared (``drilling/loop.py`` now): ``rate_pass`` once, the tip read from it,
    ``pass_acceleration`` and ``inverse_dynamics_sample(..., jacobians=...)``. The forces must be
    the same bits.
    """
    import pinocchio as pin

    from puu_pin.dynamics import inverse_dynamics_sample, solver_cache
    from puu_pin.kinematics.manifold import fast_acceleration, pass_acceleration, rate_pass

    mech = robot.mechanism
    ws = solver_cache(mech)
    model, own = mech.model, mech.model.createData()
    tool, lwa = mech.frame_id("drill_tip"), pin.LOCAL_WORLD_ALIGNED
    wrench = np.array([0.0, 0.0, 30.0, 0.0, 0.0, 0.05])

    def separate():
        out = []
        for q, v, d_ddot in states:
            pin.forwardKinematics(model, own, q, v)
            pin.updateFramePlacement(model, own, tool)
            pin.getFrameVelocity(model, own, tool, lwa)
            a = fast_acceleration(mech, q, v, d_ddot)
            out.append(inverse_dynamics_sample(ws, q, v, a, tool_wrench=wrench))
        return out

    def shared():
        out, data = [], mech.data
        for q, v, d_ddot in states:
            rate_pass(mech, q, v)
            pin.updateFramePlacement(model, data, tool)
            pin.getFrameVelocity(model, data, tool, lwa)
            a, Jc = pass_acceleration(mech, v, d_ddot)
            jac = (Jc, pin.getFrameJacobian(model, data, tool, lwa))
            out.append(inverse_dynamics_sample(ws, q, v, a, tool_wrench=wrench, jacobians=jac))
        return out

    fast = ref = np.inf
    for _ in range(repeats):
        t_fast, out_fast = timed(shared)
        t_ref, out_ref = timed(separate)
        fast, ref = min(fast, t_fast / len(states)), min(ref, t_ref / len(states))
    same = all(np.array_equal(a, b) for a, b in zip(out_fast, out_ref, strict=True))
    print(
        f"  {'step passes, shared':<26}{fast * 1e6:8.1f} us reference {ref * 1e6:8.1f} us  "
        f"ratio {ref / fast:5.2f}  forces {'bit-equal' if same else 'DIFFER'}"
    )


class Case:
    """simulate(...) of one example, with ``heat`` overridable (the loop alone)."""

    def __init__(self, robot, entry, target, cool_time: float, **kw) -> None:
        self.robot, self.entry, self.target, self.cool_time, self.kw = robot, entry, target, cool_time, kw

    def __call__(self, heat=None):
        heat = HeatOptions(cool_time=self.cool_time) if heat is None else heat
        return simulate(self.robot, self.entry, self.target, heat=heat, **self.kw)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="best of this many runs of each (3)")
    parser.add_argument("--section", action="store_true", help="also the study's section, through run_study")
    parser.add_argument("--section-only", action="store_true", help="only the section, no reference")
    args = parser.parse_args()
    if args.section_only:
        section_only(args.repeats)
        return
    from puu_pin.report.sections.drilling_hole import study_line

    robot = puu_pin.load()
    design = robot.design
    line = study_line(robot)
    z = design.home_height - design.drill_offset - 0.005
    entry = np.array([0.0, 0.0, z])
    section = Case(
        robot,
        entry,
        entry - [0, 0, line.far_exit],
        20.0,
        feed=2e-3,
        bone=line,
        max_overtravel=2e-3,
        rate_hz=500.0,
    )
    drill = Case(robot, *default_hole(design), HeatOptions().cool_time)
    drill(heat=HeatOptions(cool_time=0.5))  # warm-up: imports, the solver caches
    bench_case("section (study line, 500 Hz, 20 s cooling)", section, args.repeats)
    bench_case("puu-pin drill default (3 mm plate, 1 kHz)", drill, args.repeats)
    if args.section:
        from puu_pin.design import Design
        from puu_pin.report.study import run_study

        with tempfile.TemporaryDirectory() as tmp:

            def study():
                return run_study(
                    Design(), Path(tmp) / "s", quick=False, progress=False, only=["drilling_hole"]
                )

            study()
            fast, ref, _, _ = best_pair(study, args.repeats)
        print("study section drilling_hole (run, figures, files):")
        row("run_study(only=...)", fast, ref)


def section_only(repeats: int) -> None:
    """Best wall and CPU seconds of the study's drilling section, after a warm-up call."""
    from puu_pin.design import Design
    from puu_pin.report.study import run_study

    wall = cpu = np.inf
    with tempfile.TemporaryDirectory() as tmp:
        run_study(Design(), Path(tmp) / "w", quick=False, progress=False, only=["drilling_hole"])
        for k in range(repeats):
            start, start_cpu = time.perf_counter(), time.process_time()
            run_study(Design(), Path(tmp) / str(k), quick=False, progress=False, only=["drilling_hole"])
            wall = min(wall, time.perf_counter() - start)
            cpu = min(cpu, time.process_time() - start_cpu)
    where = Path(puu_pin.__file__).parent
    print(f"study section drilling_hole ({where}): best of {repeats}: {wall:.2f} s wall, {cpu:.2f} s CPU")


if __name__ == "__main__":
    main()
