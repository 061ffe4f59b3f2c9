"""The study's 3D scene section: the drilling plan as a meshcat animation with the bone."""

from __future__ import annotations

from puu_pin.analysis import STUDY_HOLE, plan_drilling
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section, scene_html

SCENE_SERVER = "scene_server"
"""Key of ``ctx.cache`` under which the study leaves a meshcat server launched at its start."""


def scene_section(ctx: StudyContext) -> Section:
    """The drilling plan as a 3D meshcat animation with the bone, embedded in the report.

    Reuses the drilling section's plan (``ctx.cache["plan"]``) when there is one. Falls back to
    a tilt sweep over the default bone when the plan is infeasible. Writes ``scene.html``;
    publishes ``scene_frames``. Uses the meshcat server in ``ctx.cache[SCENE_SERVER]`` if the
    study launched one.
    """
    # here, not at the top: meshcat (about 0.2 s) is this section's alone, and the study imports
    # its sections before it forks its second lane (report/lane.py), which never draws a scene
    from puu_pin.viz import Viewer, export_html, tilt_sweep

    robot = ctx.robot
    plan = ctx.cache.get("plan")
    if plan is None:
        plan = plan_drilling(robot, *STUDY_HOLE)
    # the server the study launched at its start, when there is one (the viewer then owns it)
    with Viewer(robot, announce=False, server=ctx.cache.pop(SCENE_SERVER, None)) as viewer:
        viewer.show_closure_frames(axis_length=0.015)
        if plan.feasible:
            viewer.show_plan(plan)
            path = plan.d[:: 2 if ctx.quick else 1]
            caption = (
                "The drilling plan: the base placed on the hole's line, the drill line (red), the "
                "closure frames (triads), every frame a closed configuration."
            )
        else:
            path = tilt_sweep(robot, 40 if ctx.quick else 120)
            caption = f"A tilt sweep (the drilling plan is infeasible: {plan.reason})."
        qs = viewer.play(path, dt=1.0 / 30, realtime=False)
        page_path = export_html(ctx.out / "scene.html", viewer)
    ctx.results["scene_frames"] = len(qs)
    body = (
        f"<p>{caption} Drag to orbit; Open Controls (top right) &gt; Animations plays it. Colliding "
        "bodies would be drawn red.</p>" + scene_html(page_path.read_text())
    )
    return Section("3D scene", body, [page_path])


__all__ = ["SCENE_SERVER", "scene_section"]
