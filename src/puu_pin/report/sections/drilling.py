"""The study's drilling section: a plan into the default bone, the dynamics along it, the direction map."""

from __future__ import annotations

import html
import json
from pathlib import Path

import numpy as np

from puu_pin.analysis import (
    SHAFT_TOP,
    STUDY_HOLE,
    STUDY_HOLE_DEPTH,
    STUDY_HOLE_TILT_DEG,
    DrillingPlan,
    direction_map,
    plan_drilling,
)
from puu_pin.description import GRAVITY
from puu_pin.dynamics import Feed, feed_dynamics, write_feed_csv
from puu_pin.output_files import write_text
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.drilling import direction_map_figure
from puu_pin.report.plots.dynamics import plan_dynamics_figure
from puu_pin.report.sections.dynamics import ENVELOPE_COLUMNS, envelope_rows, sample_rate_hz

DIRECTION_MAP_DEPTH = 0.010
"""Depth of the holes of the drill-direction map [m]."""


def _plan_dynamics(ctx: StudyContext, plan: DrillingPlan, files: list[Path]) -> str:
    """Forces, powers and joint reactions along a feasible plan's feed (the paper's Fig. 7).

    Writes ``drilling_dynamics.csv`` (appended to ``files``); publishes
    ``drilling_plan_max_actuator_force_N``, ``drilling_plan_peak_total_power_W`` and
    ``drilling_plan_max_u_joint_reaction_N``.
    """
    approach = -float(plan.tip_depth[0])
    feed = Feed(start_z=float(plan.coords[0, 2]), approach=approach, depth=float(plan.depth))
    bottom = feed.start_z - approach - feed.depth
    if abs(bottom - float(plan.coords[-1, 2])) > 1e-9:
        raise RuntimeError(
            f"the feed does not end where the plan does ({bottom} m vs {plan.coords[-1, 2]} m)"
        )
    # The base is placed tilted to put its axis on the hole: gravity, seen from the base, tilts back.
    gravity = plan.base.rotation.T @ GRAVITY
    dynamics = feed_dynamics(
        ctx.robot.mechanism, feed, rate_hz=sample_rate_hz(ctx.quick), gravity=gravity, reactions=True
    )
    write_feed_csv(ctx.out / "drilling_dynamics.csv", dynamics)
    files.append(ctx.out / "drilling_dynamics.csv")
    result, env, load = dynamics.result, dynamics.envelope, dynamics.load
    names = result.joint_names
    reaction = np.linalg.norm(result.joint_reactions[:, :, :3], axis=-1)  # (N, 15) force magnitude [N]
    u_joints = {n: reaction[:, k] for k, n in enumerate(names) if n.startswith(("proximal", "distal"))}
    ctx.results["drilling_plan_max_actuator_force_N"] = float(max(env.max_abs_force))
    ctx.results["drilling_plan_peak_total_power_W"] = float(env.peak_total_power)
    ctx.results["drilling_plan_max_u_joint_reaction_N"] = float(max(f.max() for f in u_joints.values()))
    g_text = ", ".join(f"{v:.3f}" for v in gravity)
    rows = [
        [name, float(reaction[:, k].max()), float(np.abs(result.joint_reactions[:, k, 3:]).max())]
        for k, name in enumerate(names)
    ]
    return (
        "<h3>Dynamics along the plan (the paper's Fig. 7)</h3>"
        f"<p>Approach {approach * 1e3:g} mm, feed {feed.depth * 1e3:g} mm at {feed.feed_rate * 1e3:g} mm/s, "
        f"retract; the drilling thrust and torque act on the tool while it cuts: {load.thrust:.4g} N and "
        f"{load.torque:.4g} N m from the {html.escape(load.source)}. Gravity in the placed base frame"
        f": ({g_text}) m/s^2. Reactions: LOCAL joint frames (docs/dynamics.md).</p>"
        + ctx.table("plan_envelope", ENVELOPE_COLUMNS, envelope_rows(env), number_format="{:.4g}")
        + ctx.plot(
            plan_dynamics_figure,
            "drilling_plan_dynamics",
            "Actuator forces, powers and U-joint reaction forces along the plan; shaded: cutting.",
            dynamics,
            u_joints,
        )
        + ctx.table(
            "joint_reactions",
            ["joint", "max |force| [N]", "max |moment component| [N m]"],
            rows,
            number_format="{:.4g}",
        )
    )


def drilling_section(ctx: StudyContext) -> Section:
    """A drilling plan into the default bone, the dynamics along it, and the drill-direction map.

    Writes ``drilling_plan.json``; keeps the plan in ``ctx.cache["plan"]`` for the 3D scene;
    publishes ``drilling_plan_min_bone_clearance_m`` when the plan is feasible. The direction
    map is left out of quick mode.
    """
    robot = ctx.robot
    scan_plan = ctx.cache.get("scan_plan")  # the scan section's plan into a CT's bone, if any
    plan = plan_drilling(robot, *STUDY_HOLE) if scan_plan is None else scan_plan
    ctx.cache["plan"] = plan
    summary = plan.summary()
    write_text(ctx.out / "drilling_plan.json", json.dumps(summary, indent=2, default=str), root=ctx.out)
    files = [ctx.out / "drilling_plan.json"]
    hole_text = (
        f"A {STUDY_HOLE_DEPTH * 1e3:g} mm hole from the top of the shaft, {STUDY_HOLE_TILT_DEG:g} deg "
        "from the vertical in the bone frame."
        if scan_plan is None
        else "The CT scan section's hole into the scan's bone (image coordinates)."
    )
    parts = [
        f"<p>{hole_text} The platform feeds only along its base z at zero tilt, so the "
        "planner places the base on the line.</p>",
        ctx.table(
            "plan",
            ["item", "value"],
            [
                ["feasible", str(plan.feasible)],
                ["reason", plan.reason],
                *[[k, float(v) if isinstance(v, (int, float)) else str(v)] for k, v in plan.margins.items()],
            ],
        ),
    ]
    if plan.feasible:
        ctx.results["drilling_plan_min_bone_clearance_m"] = float(plan.margins["bone_clearance_m"])
        parts.append(_plan_dynamics(ctx, plan, files))
    if not ctx.quick and scan_plan is None:  # the map's entry is the procedural bone's
        dmap = direction_map(robot, SHAFT_TOP, DIRECTION_MAP_DEPTH)
        # Drawn by the figure writer (on the second core when there is one), as the plan's figure.
        parts.append(
            ctx.plot(
                direction_map_figure,
                "drilling_directions",
                f"Feasible drill directions at the entry ({DIRECTION_MAP_DEPTH * 1e3:g} mm holes).",
                dmap,
            )
        )
        files.append(ctx.out / "figures" / "drilling_directions.png")
    return Section("Drilling plan", "".join(parts), files)


__all__ = ["DIRECTION_MAP_DEPTH", "drilling_section"]
