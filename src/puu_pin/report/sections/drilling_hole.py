"""The study's "Drilling the hole" section: process forces, breakthrough, overdrill and heat.

The fitted force law beside the shipped measurements; the bone along the study's hole (the
procedural femur's mesh, two cortices of 2.5 mm around the marrow canal); the hole drilled in
closed loop through both cortices (the detector armed in the far one). The grid of three feeds and
two speeds on the default plate (:func:`scenario_rows`) is docs/drilling.md's: six closed-loop runs
with heat took 18 of the full study's 35 s, so the study leaves it to ``docs/drilling_figures.py``.
"""

from __future__ import annotations

import numpy as np

from puu_pin.analysis import STUDY_HOLE
from puu_pin.collision import load_bone
from puu_pin.drilling import HeatOptions, default_hole, fit_report, line_from_mesh, simulate, write_run
from puu_pin.process import DEFAULT_SPEED_RPM
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.drilling_process import (
    dose_figure,
    fits_figure,
    forces_figure,
    temperature_figure,
    tip_figure,
)

SCENARIO_FEEDS = (1e-3, 2e-3, 4e-3)
"""Feeds of the scenario grid [m/s]."""
SCENARIO_SPEEDS = (DEFAULT_SPEED_RPM, 1500.0)
"""Spindle speeds of the scenario grid [rpm] (MacAvelia et al.'s lowest and highest)."""
THROUGH = 0.030
"""Length of the study's hole line through the femur [m] (past the far cortex)."""


def scenario_rows(robot, quick: bool) -> list[dict]:
    """The default plate drilled at every feed and speed of the grid (summary dicts, SI)."""
    entry, target = default_hole(robot.design)
    rows = []
    for speed in SCENARIO_SPEEDS:
        for feed in SCENARIO_FEEDS:
            run = simulate(
                robot,
                entry,
                target,
                feed=feed,
                speed_rpm=speed,
                max_overtravel=2e-3,
                rate_hz=500.0 if quick else 1000.0,
                heat=HeatOptions(cool_time=5.0),
            )
            rows.append({"feed_m_s": feed, "speed_rpm": speed, **run.summary()})
    return rows


def study_line(robot):
    """The bone along the study hole's line (procedural femur, bone frame), through both cortices."""
    entry, target = (np.asarray(p, dtype=float) for p in STUDY_HOLE)
    u = (target - entry) / np.linalg.norm(target - entry)
    bone = load_bone()
    entry_w, far_w = bone.to_world(entry), bone.to_world(entry + THROUGH * u)
    return line_from_mesh(bone, entry_w, far_w)


def drilling_hole_section(ctx: StudyContext) -> Section:
    """Process forces, the bone along the study hole, the drilled hole and its heat.

    Writes ``drill.csv`` and ``drill.json``; publishes ``drill_overdrill_mm``,
    ``drill_peak_thrust_N``, ``drill_temperature_max_c`` and ``drill_necrosis_radius_mm``.
    """
    report = fit_report()
    fit_rows = [
        [
            r.material,
            r.table,
            r.feed * 1e3,
            r.speed_rpm,
            r.diameter * 1e3,
            r.thrust,
            r.thrust_sd,
            r.thrust_fit,
            r.torque * 1e3,
            r.torque_sd * 1e3,
            r.torque_fit * 1e3,
            "yes" if r.within else "NO",
        ]
        for r in report.rows
    ]
    line = study_line(ctx.robot)
    layers = [
        [
            f"{a * 1e3:.2f}",
            f"{b * 1e3:.2f}",
            "bone" if bone is not None else "no bone (air, marrow)",
            str(bone),
        ]
        for a, b, bone in zip(line.edges[:-1], line.edges[1:], line.bone, strict=True)
    ]
    design = ctx.robot.design
    z = design.home_height - design.drill_offset - 0.005
    entry, target = np.array([0.0, 0.0, z]), np.array([0.0, 0.0, z - line.far_exit])
    run = simulate(
        ctx.robot,
        entry,
        target,
        feed=4e-3 if ctx.quick else 2e-3,
        bone=line,
        max_overtravel=2e-3,
        rate_hz=500.0,  # as the sweep criteria: 1 kHz doubled the full study's longest section
        heat=HeatOptions(cool_time=5.0 if ctx.quick else 20.0),
    )
    files = list(write_run(run, ctx.out))
    s = run.summary()
    ctx.results["drill_overdrill_mm"] = run.overdrill * 1e3
    ctx.results["drill_peak_thrust_N"] = s["peak_thrust_N"]
    ctx.results["drill_temperature_max_c"] = s["temperature_max_c"]
    ctx.results["drill_necrosis_radius_mm"] = s["necrosis_radius_m"] * 1e3
    body = (
        "<p>Thrust and torque come from the process model (<code>puu_pin.process.forces</code>), fitted to "
        "published measurements shipped with their citations (MacAvelia et al. 2012, human and artificial "
        "femurs; Orelaja et al. 2020, bovine femur, feed assumed); the diameter exponents are Shaw and "
        "Oxford's for metals (an assumption). See docs/drilling.md.</p>"
        + ctx.table(
            "force_fit",
            [
                "material",
                "table",
                "feed [mm/s]",
                "rpm",
                "D [mm]",
                "thrust [N]",
                "sd [N]",
                "fit [N]",
                "torque [N mm]",
                "sd [N mm]",
                "fit [N mm]",
                "within sd",
            ],
            fit_rows,
            number_format="{:.4g}",
        )
        + ctx.plot(fits_figure, "drill_fits", "Shipped measurements (mean +- sd) and the fitted law.", report)
        + "<p>The bone along the study hole (procedural femur mesh; 2.5 mm cortices, an assumption).</p>"
        + ctx.table("study_hole_bone", ["from [mm]", "to [mm]", "what", "material"], layers)
        + ctx.table(
            "drilled",
            ["quantity", "value"],
            [
                ["feed [m/s]", run.options["feed_m_s"]],
                ["spindle speed [rpm]", run.options["speed_rpm"]],
                ["drill diameter [m]", run.options["diameter_m"]],
                ["peak thrust [N]", s["peak_thrust_N"]],
                ["peak torque [N m]", s["peak_torque_Nm"]],
                ["breakthrough of the far cortex [s]", s["breakthrough_time_s"]],
                ["detected [s] (threshold detector, armed in the far cortex)", s["detected_time_s"]],
                ["overdrill [m]", s["overdrill_m"]],
                ["compliance recoil [m]", s["recoil_m"]],
                [
                    "peak hole-wall temperature [degC] (all the power into the bone: upper bound)",
                    s["temperature_max_c"],
                ],
                ["necrosis radius from the axis [m] (16 CEM43)", s["necrosis_radius_m"]],
                [
                    "heat in / stored / lost [J]",
                    f"{s['heat_in_J']:.4g} / {s['heat_stored_J']:.4g} / {s['heat_lost_J']:.4g}",
                ],
            ],
        )
        # the four figures of plots.drilling_process.run_figures (the run has heat), one by one
        + ctx.plot(
            forces_figure, "drill_forces", "Thrust and torque over the depth; the detection marked.", run
        )
        + ctx.plot(
            tip_figure, "drill_tip", "The tip's path and its deflection (compliance times wrench).", run
        )
        + ctx.plot(temperature_figure, "drill_temperature", "Peak temperature around the hole.", run)
        + ctx.plot(
            dose_figure,
            "drill_dose",
            "Thermal dose; contour: 16 CEM43 (47 degC for 1 min).",
            run,
            run.heat.threshold,
        )
    )
    return Section("Drilling the hole", body, files)


__all__ = ["SCENARIO_FEEDS", "SCENARIO_SPEEDS", "drilling_hole_section", "scenario_rows", "study_line"]
