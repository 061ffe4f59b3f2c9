"""The study's accuracy section: tip deflection under the thrust, the error budget, a calibration."""

from __future__ import annotations

import html

import numpy as np

from puu_pin.accuracy import (
    thrust_wrench,
    tilt_grid,
    tip_error_map,
)
from puu_pin.analysis import plan_drilling
from puu_pin.analysis.holes import STUDY_HOLE
from puu_pin.calibration import identify, plan_calibration_poses
from puu_pin.design import PARAMETER_NAMES, Deviations
from puu_pin.dynamics import DrillingLoad
from puu_pin.kinematics import as_built_tip
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.accuracy import budget_figure, calibration_figure, deflection_figure, largest_terms

CALIBRATION_NOISE = 10e-6
"""Measurement noise of the simulated calibration [m] (per coordinate)."""


def simulated_deviations(seed: int = 5) -> Deviations:
    """Random as-built deviations, +-0.5 mm and +-0.5 deg (rail tilts), for the demonstration."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(-5e-4, 5e-4, len(PARAMETER_NAMES))
    rail = np.array(["rail" in n for n in PARAMETER_NAMES])
    v[rail] = rng.uniform(-np.radians(0.5), np.radians(0.5), rail.sum())
    return Deviations.from_vector(v)


def _deflection(ctx: StudyContext, load: DrillingLoad) -> str:
    robot = ctx.robot
    home = np.zeros(3)
    w = thrust_wrench(robot, home, load.thrust)[0]
    rows, at_home = [], {}
    for legs in ("rigid", "elastic"):
        dx = robot.tip_deflection(home, w, legs=legs)
        at_home[legs] = dx
        rows.append([legs, float(np.linalg.norm(dx[:3])), float(np.linalg.norm(dx[3:]))])
        ctx.results[f"tip_deflection_home_{legs}_m"] = float(np.linalg.norm(dx[:3]))
    ctx.results["tip_deflection_thrust_N"] = float(load.thrust)
    tilts = np.linspace(-0.5, 0.5, 21 if ctx.quick else 41) if robot.design.mobility == "2R1T" else None
    body = (
        f"<p>Thrust {load.thrust:.4g} N along the drill, from the {html.escape(load.source)}.</p>"
        + ctx.table(
            "deflection", ["legs", "|displacement| [m]", "|rotation| [rad]"], rows, number_format="{:.4g}"
        )
    )
    if tilts is not None:
        tip, _ = robot.drill_tip(home)
        d = robot.tool_ik(np.full(tilts.shape, tip[2]), alpha=tilts, beta=np.zeros_like(tilts))
        ws = thrust_wrench(robot, d, load.thrust)
        # Tilted, leg bending can take the tip past the small-deflection model: NaN (a gap) there.
        curves = {
            legs: robot.tip_deflection(d, ws, legs=legs, on_large="nan") for legs in ("rigid", "elastic")
        }
        inside = np.isfinite(curves["elastic"][:, 0])
        within = float(np.abs(tilts[inside]).max()) if inside.any() else 0.0
        ctx.results["tip_deflection_elastic_max_tilt_rad"] = within
        beyond = (
            ""
            if inside.all()
            else f" Elastic legs past |alpha| = {within:.3g} rad: outside the small-deflection model "
            "(the tip would move more than 1 % of the leg length), not drawn."
        )
        body += ctx.plot(
            deflection_figure,
            "accuracy_deflection",
            f"Tip deflection under the {load.thrust:.4g} N thrust along the drill (actuators 1e7 N/m, "
            f"aluminium legs: assumptions).{beyond}",
            tilts,
            curves,
            at_home,
            load.thrust,
        )
    return body


def _budget(ctx: StudyContext, load: DrillingLoad) -> str:
    robot = ctx.robot
    plan = ctx.cache.get("plan") or plan_drilling(robot, *STUDY_HOLE)
    along = tip_error_map(robot, plan.d, load.thrust) if len(plan.d) else None
    body = ""
    if along is not None:
        name, value = along.budget.largest()
        ctx.results["error_budget_rms_along_plan_m"] = float(along.position_rms.max())
        ctx.results["error_budget_largest_term_m"] = value
        body += ctx.table(
            "budget",
            ["source", "RMS tip error at the hole bottom [m]"],
            [[source, error] for source, error in largest_terms(along).items()]
            + [
                ["all sources (RMS)", float(along.position_rms[-1])],
                ["thrust deflection", float(along.deflection[-1])],
            ],
            number_format="{:.4g}",
        )
        body += f"<p>Largest term: {name}, {value * 1e6:.1f} um.</p>"
    if robot.design.mobility == "2R1T" and along is not None:
        alpha, beta, d = tilt_grid(robot, 11 if ctx.quick else 21)
        grid = tip_error_map(robot, d, load.thrust)
        body += ctx.plot(
            budget_figure,
            "accuracy_budget",
            "First-order tip error budget over the drill tilts and along the study's hole; the deflection "
            "map is blank where the thrust takes the tip outside the small-deflection model.",
            alpha,
            beta,
            grid,
            plan.tip_depth,
            along,
            f"{load.thrust:.4g} N thrust, +-10 um actuators, +-0.1 mm offsets/lengths/zeros, "
            "+-1 mrad rail tilts",
        )
    return body


def _calibration(ctx: StudyContext) -> str:
    robot = ctx.robot
    truth = simulated_deviations()
    rng = np.random.default_rng(6)
    d = plan_calibration_poses(robot, 60)
    tip, _ = as_built_tip(robot.design, truth, d)
    result = identify(robot, d, tip + rng.normal(0.0, CALIBRATION_NOISE, tip.shape))
    validation = rng.uniform(-0.3, 0.3, (200, 3)) * robot.design.stroke
    true_tip, _ = as_built_tip(robot.design, truth, validation)
    err = np.linalg.norm(true_tip - result.tip(validation)[0], axis=1)
    ctx.results["calibration_rms_before_m"] = result.rms_before
    ctx.results["calibration_rms_after_m"] = result.rms_after
    ctx.results["calibration_validation_rms_m"] = float(np.sqrt(np.mean(err**2) / 3))
    ident = result.identifiability
    rows = [
        ["RMS tip error before, per coordinate [m]", result.rms_before],
        ["RMS residual after, per coordinate [m]", result.rms_after],
        ["RMS validation error vs truth, per coordinate [m]", float(np.sqrt(np.mean(err**2) / 3))],
        ["measurement noise [m]", CALIBRATION_NOISE],
        ["identifiable directions", ident.rank],
        ["unseen combinations (left at zero)", len(ident.combinations)],
    ]
    combos = "".join(
        "<li>" + ", ".join(f"{v:+.2f} {k}" for k, v in list(c.items())[:6]) + "</li>"
        for c in ident.combinations
    )
    return (
        ctx.table("calibration", ["quantity", "value"], rows, number_format="{:.4g}")
        + f"<p>Unseen combinations (scaled units), never fitted:</p><ul>{combos}</ul>"
        + ctx.plot(
            calibration_figure,
            "accuracy_calibration",
            "Simulated calibration: +-0.5 mm / +-0.5 deg deviations, 10 um noise, 60 planned poses.",
            np.linalg.norm(result.residual_before, axis=1),
            np.linalg.norm(result.residual_after, axis=1),
            err,
            ident.singular_values,
            ident.rank,
        )
    )


def accuracy_section(ctx: StudyContext) -> Section:
    """Tip deflection under the drilling thrust, the first-order error budget and a calibration.

    The thrust is the default load's (:meth:`puu_pin.dynamics.DrillingLoad.default`, at the default
    feed). Publishes ``tip_deflection_home_{rigid,elastic}_m`` and ``tip_deflection_thrust_N``
    (2R1T: ``tip_deflection_elastic_max_tilt_rad``, the largest tilt inside the model),
    ``error_budget_rms_along_plan_m``, ``error_budget_largest_term_m``,
    ``calibration_rms_{before,after}_m`` and ``calibration_validation_rms_m``.
    """
    load = DrillingLoad.default(ctx.robot.design)
    body = (
        "<p>Compliance of the drill tip (actuator springs; legs rigid or elastic round aluminium bars), "
        "the first-order error budget of the tolerances and actuators, and a simulated calibration "
        "(see docs/accuracy.md).</p>" + _deflection(ctx, load) + _budget(ctx, load) + _calibration(ctx)
    )
    return Section("Drill-tip accuracy", body)


__all__ = ["CALIBRATION_NOISE", "accuracy_section", "simulated_deviations"]
