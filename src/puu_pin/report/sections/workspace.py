"""The study's workspace section: the collision-aware workspace of the design with the bone."""

from __future__ import annotations

from puu_pin.analysis import workspace
from puu_pin.output_files import make_folder
from puu_pin.report.context import StudyContext
from puu_pin.report.html import Section
from puu_pin.report.plots.workspace import cloud_figure, slices_figure


def workspace_section(ctx: StudyContext) -> Section:
    """The collision-aware workspace on a grid of the independent coordinates, with the bone.

    Writes ``workspace.npz`` and three figures; publishes ``workspace_gci`` and
    ``workspace_reachable_fraction``.
    """
    grid = (21, 21, 11) if ctx.quick else (41, 41, 21)
    npz = ctx.out / "workspace.npz"
    figures = ctx.out / "figures"
    make_folder(figures, root=ctx.out)
    result = workspace(ctx.robot, grid=grid, out=npz, progress=False)
    summary = result.summary()
    slices, reasons, cloud = (figures / f"workspace_{n}.png" for n in ("slices", "reasons", "cloud"))
    ctx.results["workspace_gci"] = float(summary["gci"])
    ctx.results["workspace_reachable_fraction"] = summary["reachable"] / max(summary["samples"], 1)
    counts = [[name, count] for name, count in summary["counts"].items()]
    tilt_rows = [
        [key, float(value) if isinstance(value, (int, float)) else str(value)]
        for key, value in summary["tilt_all_z"].items()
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
        # ctx.plot: the figures may be built and written by the study's figure process (same
        # files as plot_slices and plot_cloud write: constrained layout, 110 dpi)
        + ctx.plot(
            slices_figure, slices.stem, "Slices of the workspace coloured by condition number.", result
        )
        + ctx.plot(
            slices_figure,
            reasons.stem,
            "Slices coloured by the first failure reason.",
            result,
            color="reason",
        )
        + ctx.plot(
            cloud_figure, cloud.stem, "The cloud of drill-tip positions of the reachable samples.", result
        )
    )
    return Section("Workspace with the bone", body, [npz, slices, reasons, cloud])


__all__ = ["workspace_section"]
