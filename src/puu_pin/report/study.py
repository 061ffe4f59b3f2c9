"""The main job: a full study of one design, written as data files and one HTML report.

Layer: report. Each part of the study is a section builder ``(StudyContext) -> Section``; a
section that fails is reported as failed and the others still run, so a late error never
loses the finished work. Progress is shown with tqdm.
"""

from __future__ import annotations

import html
import json
import math
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from puu_pin.analysis import SHAFT_TOP, STUDY_HOLE, STUDY_HOLE_DEPTH, STUDY_HOLE_TILT_DEG
from puu_pin.design import PARAMETERS, Design
from puu_pin.report.html import Section, image_html, scene_html, table_html, write


@dataclass
class StudyContext:
    """What every section builder gets, and where it records what it shows.

    Attributes:
        robot: The robot of the design under study.
        out: Output directory (created and checked writable).
        quick: Smaller grids and trajectories (for tests and previews).
        results: Headline numbers for the summary, by key (SI, unit in the key).
        sections: Per section: every table's columns and rows, and every figure's file and
            caption (the ``sections`` part of ``results.json``).
        cache: Objects a later section reuses (the drilling plan for the 3D scene).
        section: Key of the section being built.
        kept_figures: When a dict, :meth:`figure` also keeps each matplotlib figure there by
            name, open, so a test can read the plotted data.
    """

    robot: object
    out: Path
    quick: bool = False
    results: dict[str, float] = field(default_factory=dict)
    sections: dict[str, dict] = field(default_factory=dict)
    cache: dict[str, object] = field(default_factory=dict)
    section: str = ""
    kept_figures: dict[str, object] | None = None

    def _record(self) -> dict:
        return self.sections.setdefault(self.section, {"tables": {}, "figures": []})

    def table(
        self, key: str, header: list[str], rows: list[list[object]], number_format: str = "{:.6g}"
    ) -> str:
        """An HTML table whose values also go into ``results.json`` under this section and key."""
        self._record()["tables"][key] = {
            "columns": list(header),
            "rows": [[_plain(v) for v in r] for r in rows],
        }
        return table_html(header, rows, number_format)

    def figure(self, fig, name: str, caption: str, dpi: int = 110) -> str:
        """Save a matplotlib figure as ``figures/NAME.png`` and embed it (the figure is closed)."""
        import matplotlib.pyplot as plt

        path = self.out / "figures" / f"{name}.png"
        path.parent.mkdir(exist_ok=True)
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
        if self.kept_figures is None:
            plt.close(fig)
        else:
            self.kept_figures[name] = fig
        return self.png(path, caption)

    def png(self, path: Path, caption: str) -> str:
        """Embed a PNG file written by a section, and record it."""
        self._record()["figures"].append({"file": str(Path(path).relative_to(self.out)), "caption": caption})
        return image_html(Path(path).read_bytes(), caption)


def _plain(value: object) -> object:
    """A table cell as a JSON value (numbers stay numbers)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else str(float(value))
    return str(value)


def _matplotlib():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def design_section(ctx: StudyContext) -> Section:
    """Design parameters, derived quantities, masses and degrees of freedom."""
    import pinocchio as pin

    from puu_pin.description import constraint_jacobian

    robot = ctx.robot
    design: Design = robot.design
    rows = []
    for name, spec in PARAMETERS.items():
        value = design.R if name == "base_radius" else getattr(design, name)
        shown = (
            f"{value * 1e3:.4g} mm"
            if spec.unit == "m"
            else (f"{math.degrees(value):.4g} deg" if spec.unit == "rad" else "")
        )
        rows.append([name, float(value), spec.unit, shown, spec.doc])
    rows.insert(0, ["mobility", design.mobility, "", "", "joint layout"])
    model = robot.model
    masses = [[model.names[j], float(model.inertias[j].mass)] for j in range(1, model.njoints)]
    rank = int(np.linalg.matrix_rank(constraint_jacobian(robot.mechanism, pin.neutral(model))))
    ctx.results["moving_mass_kg"] = float(sum(m for _n, m in masses))
    files = [ctx.out / "design.json"]
    files[0].write_text(json.dumps({"design": design.to_dict(), "derived": design.derived()}, indent=2))
    from puu_pin.description import write_description, write_mjcf

    files += [*list(write_description(design, ctx.out).values()), write_mjcf(design, ctx.out)]
    body = (
        ctx.table("parameters", ["parameter", "value [SI]", "unit", "shown", "meaning"], rows)
        + ctx.table("derived", ["derived", "value"], [[k, float(v)] for k, v in design.derived().items()])
        + ctx.table(
            "degrees_of_freedom",
            ["degrees of freedom", "value"],
            [
                ["nq = nv (tree)", model.nq],
                ["closure equations", 12],
                ["rank of Jc at home", rank],
                ["mobility nv - rank", model.nv - rank],
            ],
        )
        + "<h3>Masses of the moving bodies (per joint subtree body)</h3>"
        + ctx.table(
            "masses", ["body after joint", "mass [kg]"], [*masses, ["total", ctx.results["moving_mass_kg"]]]
        )
    )
    return Section("Design", body, files)


def assumptions_section(ctx: StudyContext) -> Section:
    """Every assumption the numbers of this report rest on, with where it comes from."""
    from puu_pin.analysis import MIN_INVERSE_CONDITION
    from puu_pin.collision import DEFAULT_POSE
    from puu_pin.description import GRAVITY
    from puu_pin.dynamics import DEFAULT_POINT_ANGLE, DrillingLoad, Feed
    from puu_pin.kinematics import THRESHOLD

    design: Design = ctx.robot.design
    load, feed = DrillingLoad(), Feed()
    rows = [
        [
            "drilling thrust [N]",
            load.thrust,
            "ASSUMPTION: order of magnitude for a 3.5 mm drill in cortical bone "
            "(Lee et al. 2012; Sui & Sugita 2019), puu_pin.dynamics.loads",
        ],
        ["drilling torque [N m]", load.torque, "ASSUMPTION: as the thrust"],
        [
            "drill point angle [deg]",
            math.degrees(DEFAULT_POINT_ANGLE),
            "standard twist drill; the load ramps in over the point's height",
        ],
        ["feed rate [m/s]", feed.feed_rate, "ASSUMPTION: within the 1-3 mm/s of the drilling studies"],
        [
            "proximal U-joint limit [deg]",
            math.degrees(design.proximal_u_limit),
            "ASSUMPTION: the paper gives none",
        ],
        [
            "distal U-joint limit [deg]",
            math.degrees(design.distal_u_limit),
            "ASSUMPTION: the paper gives none",
        ],
        ["slider stroke [m]", design.stroke, "the paper's +-50 mm"],
        ["link density [kg/m^3]", design.link_density, "ASSUMPTION: aluminium sliders, legs and platform"],
        ["steel density [kg/m^3]", design.steel_density, "ASSUMPTION: U-joint crosses, yokes and the bit"],
        ["drill mass [kg]", design.drill_mass, "ASSUMPTION: drill body (motor and chuck)"],
        ["gravity [m/s^2]", float(-GRAVITY[2]), "along -z of the world (the base), or of the placed base"],
        [
            "workspace singularity margin (min 1/kappa)",
            MIN_INVERSE_CONDITION,
            "poses with kappa > 20 are refused",
        ],
        ["singular threshold (normalised det / sigma)", THRESHOLD, "puu_pin.kinematics.singularities"],
        ["bone", "procedural femur", "a parametric femur mesh (puu_pin.collision.bone), no CT data"],
        [
            "bone pose (x, y, z [m], roll, pitch, yaw [rad])",
            ", ".join(f"{v:.4g}" for v in DEFAULT_POSE),
            "under the platform, its shaft across the base",
        ],
        ["the paper's equations", "printed and read", "each reading documented in docs/paper.md"],
    ]
    body = (
        "<p>What the numbers below rest on. Values marked ASSUMPTION are not from the paper; change them "
        "with <code>--set</code> or in the library to match your drill, bone and robot.</p>"
        + ctx.table("assumptions", ["assumption", "value", "source"], rows)
    )
    return Section("Assumptions", body)


def kinematics_section(ctx: StudyContext) -> Section:
    """Actuator curves, parasitic motion, singularity maps and accuracy checks."""
    plt = _matplotlib()
    robot = ctx.robot
    design: Design = robot.design
    z0 = design.home_height
    n = 61 if ctx.quick else 181
    parts = []
    if design.mobility == "2R1T":
        angles = np.radians(np.linspace(-45, 45, n))
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
        for ax, (label, kw) in zip(axes[:2], (("alpha", "beta"), ("beta", "alpha")), strict=True):
            d, _ok = robot.ik(on_unreachable="nan", z=z0, **{label: angles, kw: 0.0})
            ax.plot(np.degrees(angles), 1e3 * d)
            ax.set(xlabel=f"{label} [deg] ({kw} = 0, z = z0)", ylabel="actuator d [mm]")
            ax.legend(["leg 1", "leg 2", "leg 3"], fontsize=8)
        pose, _ = robot.platform_pose(alpha=angles, beta=angles, z=z0)
        axes[2].plot(np.degrees(angles), 1e3 * pose.x, label="x [mm]")
        axes[2].plot(np.degrees(angles), 1e3 * pose.y, label="y [mm]")
        axes[2].plot(np.degrees(angles), np.degrees(pose.gamma), label="gamma [deg]")
        axes[2].set(xlabel="alpha = beta [deg]", title="parasitic motion")
        axes[2].legend(fontsize=8)
        parts.append(
            ctx.figure(
                fig,
                "actuator_curves",
                "Actuator displacements against each tilt (NaN where a limit is hit) "
                "and the parasitic motion the paper's equations leave out.",
            )
        )
    parts.append(_singularity_maps(ctx))
    rng = np.random.default_rng(0)
    k = 2000 if ctx.quick else 20000
    span = np.array([0.35, 0.35, 0.02]) if design.mobility == "2R1T" else np.array([0.02, 0.02, 0.02])
    coords = np.array([0.0, 0.0, z0]) + rng.uniform(-1, 1, (k, 3)) * span
    d, ok = robot.ik(on_unreachable="nan", **dict(zip(robot.coordinates, coords.T, strict=True)))
    back = robot.fk(d[ok]).coordinates(robot.coordinates)
    error = float(np.abs(back - coords[ok]).max())
    from puu_pin.description import closure_residual

    q = robot.configuration(d[ok][:200])
    closure = float(max(np.abs(closure_residual(robot.mechanism, qk)).max() for qk in q))
    ctx.results["fk_round_trip_error"] = error
    ctx.results["closure_residual"] = closure
    parts.append(
        ctx.table(
            "accuracy",
            ["check", "value"],
            [
                ["random poses (reachable)", f"{k} ({ok.mean():.1%})"],
                ["max |fk(ik(p)) - p| [m or rad]", error],
                ["max closure residual of configuration(d) (log6, 200 poses)", closure],
            ],
        )
    )
    return Section("Kinematics", "".join(parts))


def _singularity_maps(ctx: StudyContext) -> str:
    """Maps of cond(J), det A and det B over the first two coordinates at the home height."""
    from puu_pin.kinematics import singularity

    plt = _matplotlib()
    design: Design = ctx.robot.design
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
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    det_B = np.asarray(m.det_B).reshape(shape)
    panels = (
        (np.log10(np.asarray(m.condition).reshape(shape)), "log10 cond(J) (angle columns / r)"),
        (np.asarray(m.det_A).reshape(shape), "normalised det A (0: Type I)"),
        (det_B, "normalised det B (0: Type II)"),
    )
    for ax, (values, title) in zip(axes, panels, strict=True):
        image = ax.pcolormesh(scale * axis, scale * axis, values, shading="auto")
        if np.nanmin(det_B) < 0.0 < np.nanmax(det_B):
            ax.contour(scale * axis, scale * axis, det_B, levels=[0.0], colors="r")
        ax.set(xlabel=f"{names[1]} [{unit}]", ylabel=f"{names[0]} [{unit}]", title=title)
        fig.colorbar(image, ax=ax)
    kinds = np.asarray(m.kind).ravel()
    counts = [[str(name), int(np.sum(kinds == name))] for name in np.unique(kinds)]
    ctx.results["singularity_map_min_abs_det_B"] = float(np.nanmin(np.abs(det_B)))
    ctx.results["singularity_map_max_condition"] = float(np.nanmax(m.condition))
    return ctx.figure(
        fig,
        "singularity_maps",
        f"Singularity measures over ({names[0]}, {names[1]}) at z0, no joint limits applied; "
        "red: det B = 0 (Type II), where it occurs.",
    ) + ctx.table("singularity_classes", ["class on the map", "poses"], counts)


def scene_section(ctx: StudyContext) -> Section:
    """The drilling plan as a 3D meshcat animation with the bone, embedded in the report.

    Falls back to a tilt sweep over the default bone when the drilling plan is infeasible.
    """
    from puu_pin.analysis import plan_drilling
    from puu_pin.viz import Viewer, export_html, tilt_sweep

    robot = ctx.robot
    plan = ctx.cache.get("plan")
    if plan is None:
        plan = plan_drilling(robot, *STUDY_HOLE)
    with Viewer(robot, announce=False) as viewer:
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


def paper_section(ctx: StudyContext) -> Section:
    """The paper's equations, as printed and as read, against the exact model."""
    from puu_pin.paper import make_grid, run_checks, summarize, write_checks_csv

    design: Design = ctx.robot.design
    if design.mobility != "2R1T":
        return Section("The paper's equations", "<p>The paper's equations model the 2R1T layout only.</p>")
    grid = make_grid(design)
    results = run_checks(design, grid)
    path = write_checks_csv(results, ctx.out / "paper_check.csv")
    lines = summarize(results)
    rows = [
        [s.check, s.equations, s.variant, s.quantity, s.unit, s.n, s.nan, float(s.max_abs), float(s.rms)]
        for s in lines
    ]
    body = (
        f"<p>Fernandes &amp; Selvakumar (2018) eqs 1-10 on a grid of {len(grid)} poses, as printed and as "
        "read (docs/paper.md), minus the exact closed-loop model; nothing is fitted.</p>"
        + ctx.table(
            "errors",
            ["check", "eqs", "variant", "quantity", "unit", "n", "NaN", "max |err|", "rms"],
            rows,
            number_format="{:.4g}",
        )
    )
    from puu_pin.paper import check_trajectories, compare

    comparisons = {
        name: compare(ctx.robot.mechanism, traj).summary()
        for name, traj in check_trajectories(design).items()
    }
    ctx.results["paper_eqs_11_13_max_relative_error"] = max(c["relative_error"] for c in comparisons.values())
    body += (
        "<h3>Eqs 11-13 (dynamics) against the exact inverse dynamics</h3>"
        "<p>The printed leg-torque model, read as actuator forces [N] (docs/paper.md), on the drilling "
        "feed and on a tilting motion, without tool load (the paper has none).</p>"
        + ctx.table(
            "dynamics",
            [
                "trajectory",
                "samples",
                "max |f exact| [N]",
                "max |paper| [N]",
                "max |err| [N]",
                "rms err [N]",
                "relative error",
            ],
            [
                [
                    name,
                    c["samples"],
                    c["max_abs_force_exact_N"],
                    c["max_abs_tau_paper"],
                    c["max_abs_error_N"],
                    c["rms_error_N"],
                    c["relative_error"],
                ]
                for name, c in comparisons.items()
            ],
            number_format="{:.4g}",
        )
    )
    return Section("The paper's equations", body, [path])


def dynamics_section(ctx: StudyContext) -> Section:
    """Inverse dynamics over the default drilling feed with the drilling wrench."""
    from puu_pin.dynamics import feed_dynamics, write_feed_csv
    from puu_pin.paper import compare
    from puu_pin.report.plots.dynamics import feed_figure

    mechanism = ctx.robot.mechanism
    feed = feed_dynamics(mechanism, rate_hz=250.0 if ctx.quick else 1000.0)
    paper = compare(mechanism, feed.trajectory).summary()
    path = ctx.out / "dynamics.csv"
    write_feed_csv(path, feed)
    env = feed.envelope
    ctx.results["max_actuator_force_N"] = float(max(env.max_abs_force))
    ctx.results["peak_total_power_W"] = float(env.peak_total_power)
    ctx.results["paper_eqs_11_13_relative_error"] = float(paper["relative_error"])
    rows = [
        [f"actuator {i + 1}", float(env.max_abs_force[i]), float(env.rms_force[i]), float(env.peak_power[i])]
        for i in range(3)
    ]
    body = (
        "<p>RNEA on the tree plus the closure multipliers, along the drilling feed (approach, constant "
        "feed along the drill axis, retract) with the drilling thrust and torque on the tool "
        "(default magnitudes are assumptions from the bone-drilling literature, see docs/dynamics.md).</p>"
        + ctx.table(
            "envelope", ["actuator", "max |f| [N]", "RMS f [N]", "peak |P| [W]"], rows, number_format="{:.4g}"
        )
        + ctx.table(
            "feed",
            ["quantity", "value"],
            [
                ["samples", len(feed.trajectory)],
                ["duration [s]", float(feed.trajectory.duration)],
                ["hole depth [m]", float(feed.trajectory.meta["depth_m"])],
                ["feed rate [m/s]", float(feed.trajectory.meta["feed_rate_m_s"])],
                ["thrust [N] (assumption)", float(feed.load.thrust)],
                ["drilling torque [N m] (assumption)", float(feed.load.torque)],
                ["peak total power [W]", float(env.peak_total_power)],
                ["net actuator work [J]", float(env.energy)],
                ["paper eqs 11-13 vs exact: max |error| [N]", float(paper["max_abs_error_N"])],
                ["paper eqs 11-13 vs exact: relative error", float(paper["relative_error"])],
            ],
        )
        + ctx.figure(
            feed_figure(feed), "dynamics_feed", "Actuator forces and powers; shaded: the constant-feed phase."
        )
    )
    return Section("Dynamics of the drilling feed", body, [path])


def workspace_section(ctx: StudyContext) -> Section:
    """The collision-aware workspace on a grid of the independent coordinates, with the bone."""
    from puu_pin.analysis import workspace
    from puu_pin.report.plots.workspace import plot_cloud, plot_slices

    grid = (21, 21, 11) if ctx.quick else (41, 41, 21)
    npz = ctx.out / "workspace.npz"
    (ctx.out / "figures").mkdir(exist_ok=True)
    result = workspace(ctx.robot, grid=grid, out=npz, progress=False)
    summary = result.summary()
    slices = plot_slices(result, ctx.out / "figures" / "workspace_slices.png")
    reasons = plot_slices(result, ctx.out / "figures" / "workspace_reasons.png", color="reason")
    cloud = plot_cloud(result, ctx.out / "figures" / "workspace_cloud.png")
    tilt = summary["tilt_all_z"]
    ctx.results["workspace_gci"] = float(summary["gci"])
    ctx.results["workspace_reachable_fraction"] = summary["reachable"] / max(summary["samples"], 1)
    counts = [[name, count] for name, count in summary["counts"].items()]
    tilt_rows = [
        [key, float(value) if isinstance(value, (int, float)) else str(value)] for key, value in tilt.items()
    ]
    body = (
        f"<p>A {grid[0]} x {grid[1]} x {grid[2]} grid of {', '.join(ctx.robot.coordinates)}, classified by "
        "reach, stroke, U-joint limits, singularity margin and every collision pair with the procedural "
        "bone at its default pose (the bit inside the bone along its line counts as drilling).</p>"
        + ctx.table("outcomes", ["outcome", "samples"], counts)
        + ctx.table(
            "measures",
            ["measure", "value"],
            [
                [
                    "volume in the coordinates [" + summary["volume_unit"] + "]",
                    float(summary["volume_coordinates"]),
                ],
                ["global conditioning index (mean 1/kappa)", float(summary["gci"])],
                ["boundary samples", summary["boundary_samples"]],
            ],
        )
        + "<h3>Tilt extremes over all z</h3>"
        + ctx.table("tilt_extremes", ["quantity", "value"], tilt_rows)
        + ctx.png(slices, "Slices of the workspace coloured by condition number.")
        + ctx.png(reasons, "Slices coloured by the first failure reason.")
        + ctx.png(cloud, "The cloud of drill-tip positions of the reachable samples.")
    )
    return Section("Workspace with the bone", body, [npz, slices, reasons, cloud])


def claims_section(ctx: StudyContext) -> Section:
    """The paper's Section 7 and Conclusions claims beside the exact model."""
    import csv

    from puu_pin.paper import as_dicts, claims

    design: Design = ctx.robot.design
    if design.mobility != "2R1T":
        return Section("The paper's workspace claims", "<p>The paper's claims are about the 2R1T layout.</p>")
    rows = claims(design)
    records = as_dicts(rows)
    path = ctx.out / "paper_claims.csv"
    keys = list(dict.fromkeys(k for r in records for k in r))
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keys)
        writer.writeheader()
        writer.writerows(records)
    columns = list(dict.fromkeys(k for r in rows for k in r.model))
    table = [
        [r.claim, r.unit, str(r.paper), *(str(r.model.get(c, "")) for c in columns), r.note] for r in rows
    ]
    body = (
        "<p>Each claim of the paper beside the exact model under stated assumptions (columns); nothing is "
        "adjusted to reproduce a claim. U-joint limits assumed: "
        f"+-{math.degrees(design.proximal_u_limit):g} deg proximal, "
        f"+-{math.degrees(design.distal_u_limit):g} deg distal.</p>"
        + ctx.table("claims", ["claim", "unit", "paper", *columns, "note"], table)
        + ctx.figure(
            _figure5(design),
            "paper_fig5",
            "The paper's Fig. 5 recomputed with the exact model: actuator positions against alpha (beta = 0) "
            "and beta (alpha = 0) at z0 for several initial angles, no limits; dashed: the stroke.",
        )
    )
    return Section("The paper's workspace claims", body, [path])


def _figure5(design: Design):
    """Actuator positions against each tilt for several initial angles (the paper's Fig. 5)."""
    from puu_pin.paper import actuator_curves

    plt = _matplotlib()
    angles = np.linspace(-60.0, 60.0, 121)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), sharey=True)
    for ax, axis in zip(axes, ("alpha", "beta"), strict=True):
        curves = actuator_curves(design, axis, angles)
        for k, (theta0, d) in enumerate(curves.items()):
            for leg, style in zip(range(3), ("-", "--", ":"), strict=True):
                label = f"theta0 {theta0:g} deg, leg {leg + 1}" if axis == "alpha" else None
                ax.plot(angles, 1e3 * d[:, leg], style, color=f"C{k}", label=label)
        for bound in (-design.stroke, design.stroke):
            ax.axhline(1e3 * bound, color="0.5", lw=0.8, ls="--")
        other = "beta" if axis == "alpha" else "alpha"
        panel = "a" if axis == "alpha" else "b"
        ax.set(xlabel=f"{axis} [deg] ({other} = 0, z = z0)", title=f"Fig. 5{panel}")
    axes[0].set_ylabel("actuator d [mm]")
    fig.legend(loc="center right", fontsize=7)
    fig.subplots_adjust(right=0.8)
    return fig


def drilling_section(ctx: StudyContext) -> Section:
    """A drilling plan into the default bone, the dynamics along it, and the drill-direction map."""
    from puu_pin.analysis import direction_map, plan_drilling
    from puu_pin.report.plots.drilling import plot_direction_map

    robot = ctx.robot
    plan = plan_drilling(robot, *STUDY_HOLE)
    ctx.cache["plan"] = plan
    summary = plan.summary()
    (ctx.out / "drilling_plan.json").write_text(json.dumps(summary, indent=2, default=str))
    files = [ctx.out / "drilling_plan.json"]
    parts = [
        f"<p>A {STUDY_HOLE_DEPTH * 1e3:g} mm hole from the top of the shaft, {STUDY_HOLE_TILT_DEG:g} deg "
        "from the vertical in the bone frame. The platform feeds only along its base z at zero tilt, so the "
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
    if not ctx.quick:
        dmap = direction_map(robot, SHAFT_TOP, 0.010)
        png = plot_direction_map(dmap, ctx.out / "figures" / "drilling_directions.png")
        files.append(png)
        parts.append(ctx.png(png, "Feasible drill directions at the entry (10 mm holes)."))
    return Section("Drilling plan", "".join(parts), files)


def _plan_dynamics(ctx: StudyContext, plan, files: list[Path]) -> str:
    """Forces, powers and joint reactions along a feasible plan's feed (the paper's Fig. 7)."""
    from puu_pin.dynamics import Feed, feed_dynamics, write_feed_csv

    plt = _matplotlib()
    approach = -float(plan.tip_depth[0])
    feed = Feed(start_z=float(plan.coords[0, 2]), approach=approach, depth=float(plan.depth))
    bottom = feed.start_z - approach - feed.depth
    if abs(bottom - float(plan.coords[-1, 2])) > 1e-9:
        raise RuntimeError(
            f"the feed does not end where the plan does ({bottom} m vs {plan.coords[-1, 2]} m)"
        )
    # The base is placed tilted to put its axis on the hole: gravity, seen from the base, tilts back.
    gravity = plan.base.rotation.T @ np.array([0.0, 0.0, -9.81])
    dynamics = feed_dynamics(
        ctx.robot.mechanism, feed, rate_hz=250.0 if ctx.quick else 1000.0, gravity=gravity, reactions=True
    )
    write_feed_csv(ctx.out / "drilling_dynamics.csv", dynamics)
    files.append(ctx.out / "drilling_dynamics.csv")
    traj, result, env = dynamics.trajectory, dynamics.result, dynamics.envelope
    names = result.joint_names
    u_joints = [n for n in names if n.startswith(("proximal", "distal"))]
    reaction = np.linalg.norm(result.joint_reactions[:, :, :3], axis=-1)  # (N, 15) force magnitude [N]
    ctx.results["drilling_plan_max_actuator_force_N"] = float(max(env.max_abs_force))
    ctx.results["drilling_plan_peak_total_power_W"] = float(env.peak_total_power)
    ctx.results["drilling_plan_max_u_joint_reaction_N"] = float(
        max(reaction[:, names.index(n)].max() for n in u_joints)
    )
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 8.5))
    for i in range(3):
        axes[0].plot(traj.t, result.force[:, i], label=f"f{i + 1}")
        axes[1].plot(traj.t, result.force[:, i] * result.d_dot[:, i], label=f"P{i + 1}")
    for name in u_joints:
        axes[2].plot(traj.t, reaction[:, names.index(name)], label=name, lw=1)
    for ax, label in zip(
        axes, ("actuator force [N]", "actuator power [W]", "|U-joint reaction force| [N]"), strict=True
    ):
        ax.axvspan(traj.meta["drill_start_s"], traj.meta["drill_end_s"], color="0.9", zorder=0)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=3 if ax is axes[2] else 1)
    axes[2].set_xlabel("time [s]")
    g_text = ", ".join(f"{v:.3f}" for v in gravity)
    rows = [
        [name, float(reaction[:, k].max()), float(np.abs(result.joint_reactions[:, k, 3:]).max())]
        for k, name in enumerate(names)
    ]
    return (
        "<h3>Dynamics along the plan (the paper's Fig. 7)</h3>"
        f"<p>Approach {approach * 1e3:g} mm, feed {feed.depth * 1e3:g} mm at {feed.feed_rate * 1e3:g} mm/s, "
        f"retract; the drilling thrust and torque act on the tool while it cuts. Gravity in the placed "
        f"base frame: ({g_text}) m/s^2. Reactions: LOCAL joint frames (docs/dynamics.md).</p>"
        + ctx.table(
            "plan_envelope",
            ["actuator", "max |f| [N]", "RMS f [N]", "peak |P| [W]"],
            [
                [
                    f"actuator {i + 1}",
                    float(env.max_abs_force[i]),
                    float(env.rms_force[i]),
                    float(env.peak_power[i]),
                ]
                for i in range(3)
            ],
            number_format="{:.4g}",
        )
        + ctx.figure(
            fig,
            "drilling_plan_dynamics",
            "Actuator forces, powers and U-joint reaction forces along the plan; shaded: cutting.",
        )
        + ctx.table(
            "joint_reactions",
            ["joint", "max |force| [N]", "max |moment component| [N m]"],
            rows,
            number_format="{:.4g}",
        )
    )


def _sweep_section(ctx: StudyContext) -> Section:
    """The paper's leg-length and initial-angle studies by a design sweep.

    See :mod:`puu_pin.report.sections.paper_studies`.
    """
    from puu_pin.report.sections.paper_studies import sweep_section

    return sweep_section(ctx)


SECTIONS: list[tuple[str, Callable[[StudyContext], Section]]] = [
    ("design", design_section),
    ("assumptions", assumptions_section),
    ("kinematics", kinematics_section),
    ("paper", paper_section),
    ("dynamics", dynamics_section),
    ("workspace", workspace_section),
    ("claims", claims_section),
    ("sweeps", _sweep_section),
    ("drilling", drilling_section),
    ("scene", scene_section),
]
"""Section builders in report order; later layers append theirs."""


def run_study(
    design: Design, out: str | Path, quick: bool = False, progress: bool = True, only: list[str] | None = None
) -> tuple[Path, list[Section]]:
    """Run every section of the study and write ``report.html`` into ``out``.

    Args:
        design: The design.
        out: Output directory.
        quick: Smaller grids (previews, tests).
        progress: Show a tqdm bar on stderr.
        only: Names of the sections to run (default all); unknown names raise ValueError.

    Returns:
        The report path and the sections (a failed section has ``error`` set).
    """
    from tqdm import tqdm

    from puu_pin.robot import Robot

    names = [name for name, _ in SECTIONS]
    if only:
        unknown = sorted(set(only) - set(names))
        if unknown:
            raise ValueError(f"unknown study sections {unknown}; valid: {', '.join(names)}")
    selected = [(n, f) for n, f in SECTIONS if not only or n in only]
    out_dir = writable_directory(out)
    ctx = StudyContext(robot=Robot(design), out=out_dir, quick=quick)
    sections: list[Section] = []
    for name, build in tqdm(selected, desc="study", unit="section", disable=not progress):
        ctx.section = name
        try:
            sections.append(build(ctx))
        except Exception as error:  # a failed section must not lose the others
            detail = "".join(traceback.format_exception_only(type(error), error)).strip()
            sections.append(Section(name, f"<pre>{html.escape(detail)}</pre>", error=detail))
        ctx._record().update(
            title=sections[-1].title,
            status="failed" if sections[-1].error else "ok",
            error=sections[-1].error,
            files=[
                str(f.relative_to(out_dir)) if f.is_relative_to(out_dir) else str(f)
                for f in sections[-1].files
            ],
        )
        # The report is rewritten after each section, so an interruption keeps what is done.
        write(out_dir / "report.html", f"3-PUU study ({design.mobility})", sections)
        _write_results(out_dir / "results.json", design, ctx, quick)
    return out_dir / "report.html", sections


def _write_results(path: Path, design: Design, ctx: StudyContext, quick: bool) -> None:
    from puu_pin.version import __version__

    document = {
        "puu_pin": __version__,
        "units": "SI (m, rad, s, kg, N); a column or key naming mm or deg says so",
        "quick": quick,
        "design": design.to_dict(),
        "summary": ctx.results,
        "sections": ctx.sections,
    }
    temporary = path.with_suffix(".json.tmp")
    temporary.write_text(json.dumps(document, indent=1, sort_keys=False))
    temporary.replace(path)


def writable_directory(out: str | Path) -> Path:
    """Create ``out`` if needed and prove it writable, before any work is done.

    Raises:
        OutputDirectoryError: When it cannot be created or written, with the reason.
    """
    from puu_pin.exceptions import OutputDirectoryError

    path = Path(out)
    probe = path / ".puu_pin_write_test"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe.write_text("")
        probe.unlink()
    except OSError as error:
        raise OutputDirectoryError(path, error.strerror or str(error)) from None
    return path
