"""The study's kinematics section: actuator curves, parasitic motion, singularity maps, accuracy."""

from __future__ import annotations

import math

import numpy as np

from puu_pin.description import closure_residual
from puu_pin.kinematics import singularity
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.kinematics import TILTS, actuator_curves_figure, singularity_maps_figure


def _actuator_curves(ctx: StudyContext) -> str:
    """Actuator displacements against each tilt and the parasitic motion (2R1T), as a figure."""
    robot = ctx.robot
    z0 = robot.design.home_height
    angles = np.radians(np.linspace(-45, 45, 61 if ctx.quick else 181))
    displacements = {}
    for tilt in TILTS:
        other = TILTS[1 - TILTS.index(tilt)]
        displacements[tilt], _ok = robot.ik(on_unreachable="nan", z=z0, **{tilt: angles, other: 0.0})
    pose, _ = robot.platform_pose(alpha=angles, beta=angles, z=z0)
    return ctx.plot(
        actuator_curves_figure,
        "actuator_curves",
        "Actuator displacements against each tilt (NaN where a limit is hit) "
        "and the parasitic motion the paper's equations leave out.",
        angles,
        displacements,
        {"x": pose.x, "y": pose.y, "gamma": pose.gamma},
    )


def _singularity_maps(ctx: StudyContext) -> str:
    """Maps of cond(J), det A and det B over the first two coordinates at the home height.

    Publishes ``singularity_map_min_abs_det_B`` and ``singularity_map_max_condition``.
    """
    design = ctx.robot.design
    n = 61 if ctx.quick else 121
    if design.mobility == "2R1T":
        axis, scale, unit = np.radians(np.linspace(-60, 60, n)), 180.0 / math.pi, "deg"
    else:
        axis, scale, unit = np.linspace(-0.03, 0.03, n), 1e3, "mm"
    first, second = np.meshgrid(axis, axis, indexing="ij")
    coords = np.stack([first.ravel(), second.ravel(), np.full(first.size, design.home_height)], -1)
    m = singularity(design, coords)
    shape = first.shape
    names = design.coordinates
    condition = np.asarray(m.condition).reshape(shape)
    det_B = np.asarray(m.det_B).reshape(shape)
    kinds = np.asarray(m.kind).ravel()
    counts = [[str(name), int(np.sum(kinds == name))] for name in np.unique(kinds)]
    ctx.results["singularity_map_min_abs_det_B"] = float(np.nanmin(np.abs(det_B)))
    ctx.results["singularity_map_max_condition"] = float(np.nanmax(m.condition))
    return ctx.plot(
        singularity_maps_figure,
        "singularity_maps",
        f"Singularity measures over ({names[0]}, {names[1]}) at z0, no joint limits applied; "
        "red: det B = 0 (Type II), where it occurs.",
        scale * axis,
        condition,
        np.asarray(m.det_A).reshape(shape),
        det_B,
        names,
        unit,
    ) + ctx.table("singularity_classes", ["class on the map", "poses"], counts)


def _accuracy(ctx: StudyContext) -> str:
    """The FK(IK) round trip on random poses and the closure residual of their configurations.

    Publishes ``fk_round_trip_error`` and ``closure_residual``.
    """
    robot = ctx.robot
    design = robot.design
    rng = np.random.default_rng(0)
    k = 2000 if ctx.quick else 20000
    span = np.array([0.35, 0.35, 0.02]) if design.mobility == "2R1T" else np.array([0.02, 0.02, 0.02])
    coords = np.array([0.0, 0.0, design.home_height]) + rng.uniform(-1, 1, (k, 3)) * span
    d, ok = robot.ik(on_unreachable="nan", **dict(zip(robot.coordinates, coords.T, strict=True)))
    back = robot.fk(d[ok]).coordinates(robot.coordinates)
    error = float(np.abs(back - coords[ok]).max())
    q = robot.configuration(d[ok][:200])
    closure = float(max(np.abs(closure_residual(robot.mechanism, qk)).max() for qk in q))
    ctx.results["fk_round_trip_error"] = error
    ctx.results["closure_residual"] = closure
    return ctx.table(
        "accuracy",
        ["check", "value"],
        [
            ["random poses (reachable)", f"{k} ({ok.mean():.1%})"],
            ["max |fk(ik(p)) - p| [m or rad]", error],
            ["max closure residual of configuration(d) (log6, 200 poses)", closure],
        ],
    )


def kinematics_section(ctx: StudyContext) -> Section:
    """Actuator curves (2R1T), parasitic motion, singularity maps and accuracy checks."""
    parts = [_actuator_curves(ctx)] if ctx.robot.design.mobility == "2R1T" else []
    parts += [_singularity_maps(ctx), _accuracy(ctx)]
    return Section("Kinematics", "".join(parts))


__all__ = ["kinematics_section"]
