"""The study's dynamics section: the default drilling feed under the drilling load, and its envelope."""

from __future__ import annotations

import html

from puu_pin.dynamics import DrillingLoad, Envelope, feed_dynamics, write_feed_csv
from puu_pin.paper import compare
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.dynamics import feed_figure

ENVELOPE_COLUMNS = ["actuator", "max |f| [N]", "RMS f [N]", "peak |P| [W]"]
"""Columns of an actuator envelope table (:func:`envelope_rows`)."""


def sample_rate_hz(quick: bool) -> float:
    """Sample rate of the study's drilling feeds [Hz]: coarser in quick mode."""
    return 250.0 if quick else 1000.0


def envelope_rows(env: Envelope) -> list[list[object]]:
    """Per actuator: max |force| [N], RMS force [N] and peak |power| [W], as table rows."""
    return [
        [f"actuator {i + 1}", float(env.max_abs_force[i]), float(env.rms_force[i]), float(env.peak_power[i])]
        for i in range(3)
    ]


def load_rows(load: DrillingLoad) -> list[list[object]]:
    """The drilling load as table rows: thrust, torque, source and (process model) its inputs."""
    rows: list[list[object]] = [
        ["thrust [N]", float(load.thrust)],
        ["drilling torque [N m]", float(load.torque)],
        ["load source", load.source],
    ]
    if load.conditions is not None:
        cut = load.conditions
        rows += [
            ["load: bone", cut.bone if isinstance(cut.bone, str) else float(cut.bone)],
            ["load: feed rate [m/s]", cut.feed],
            ["load: spindle speed [rpm]", cut.speed_rpm],
            ["load: drill diameter [m]", cut.diameter],
        ]
    return rows


def dynamics_section(ctx: StudyContext) -> Section:
    """Inverse dynamics over the default drilling feed with the drilling wrench.

    The load is the default (:meth:`puu_pin.dynamics.DrillingLoad.default`: the process model in
    human cortical bone at the feed's rate, 1000 rpm, the design's bit). Writes ``dynamics.csv``;
    publishes ``max_actuator_force_N``, ``peak_total_power_W``, ``drilling_thrust_N``,
    ``drilling_torque_Nm`` and ``paper_eqs_11_13_relative_error`` (the paper's eqs 11-13 on the
    same feed).
    """
    mechanism = ctx.robot.mechanism
    feed = feed_dynamics(mechanism, rate_hz=sample_rate_hz(ctx.quick))
    paper = compare(mechanism, feed.trajectory).summary()
    path = ctx.out / "dynamics.csv"
    write_feed_csv(path, feed)
    env = feed.envelope
    ctx.results["max_actuator_force_N"] = float(max(env.max_abs_force))
    ctx.results["peak_total_power_W"] = float(env.peak_total_power)
    ctx.results["paper_eqs_11_13_relative_error"] = float(paper["relative_error"])
    ctx.results["drilling_thrust_N"] = float(feed.load.thrust)
    ctx.results["drilling_torque_Nm"] = float(feed.load.torque)
    body = (
        "<p>RNEA on the tree plus the closure multipliers, along the drilling feed (approach, constant "
        "feed along the drill axis, retract) with the drilling thrust and torque on the tool, from the "
        f"{html.escape(feed.load.source)} (see docs/dynamics.md and docs/drilling.md).</p>"
        + ctx.table("envelope", ENVELOPE_COLUMNS, envelope_rows(env), number_format="{:.4g}")
        + ctx.table(
            "feed",
            ["quantity", "value"],
            [
                ["samples", len(feed.trajectory)],
                ["duration [s]", float(feed.trajectory.duration)],
                ["hole depth [m]", float(feed.trajectory.meta["depth_m"])],
                ["feed rate [m/s]", float(feed.trajectory.meta["feed_rate_m_s"])],
                *load_rows(feed.load),
                ["peak total power [W]", float(env.peak_total_power)],
                ["net actuator work [J]", float(env.energy)],
                ["paper eqs 11-13 vs exact: max |error| [N]", float(paper["max_abs_error_N"])],
                ["paper eqs 11-13 vs exact: relative error", float(paper["relative_error"])],
            ],
        )
        + ctx.plot(
            feed_figure, "dynamics_feed", "Actuator forces and powers; shaded: the constant-feed phase.", feed
        )
    )
    return Section("Dynamics of the drilling feed", body, [path])


__all__ = ["ENVELOPE_COLUMNS", "dynamics_section", "envelope_rows", "load_rows", "sample_rate_hz"]
