"""The settings of the sweep criteria: grid resolutions, the scene's bone, limits and the planner.

An :class:`Options` is part of a sweep's identity: its manifest stores :meth:`Options.to_dict`,
and a rerun with other options is another sweep.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np

from puu_pin.analysis import COVERAGE_HOLES, MIN_INVERSE_CONDITION, check_pose_count, over_pose_limit
from puu_pin.exceptions import SweepError

BONE_LIFT_CLEARANCE = 0.001
"""Gap between a lifted bone and the base beams' top [m] (see :attr:`Options.bone_lift`)."""


@dataclass(frozen=True)
class Options:
    """Resolutions and settings of the criteria (SI). Part of a sweep's identity (its manifest).

    Attributes:
        workspace_grid: Points per coordinate of the workspace grid, at least 2 each (default
            25 x 25 x 13 = 8125 poses, 0.03 to 0.08 s a design with collisions).
        workspace_ranges: (3, 2) sampling ranges of the coordinates, or None for
            :func:`~puu_pin.analysis.default_ranges` of each design.
        collisions: Check the workspace poses against the scene (robot and procedural bone).
        bone_pose: ``(x, y, z, roll, pitch, yaw)`` [m, rad] of the procedural bone in the world
            (as :func:`puu_pin.collision.load_bone` takes it), or None for its default pose, which
            rests the bone on the plane of the paper's design's base beams (its lowest point at
            their top, z = -70 mm).
        bone_lift: When this design's base cuts through the bone at ``bone_pose`` (longer beams
            from a larger R, or beams higher up from a shorter stroke or slider), lift the bone
            along z until its lowest point is :data:`BONE_LIFT_CLEARANCE` above the beams' top.
            False: such designs fail the scene's criteria with that
            :class:`~puu_pin.collision.BoneError`. (A bone cut by a rail fails either way.)
        min_inverse_condition: Singularity margin of the workspace: poses with a smaller 1/kappa
            are not reachable.
        u_joints: Apply the design's U-joint limits to the tilt criteria (False: the stroke and
            the 90 deg bend of a U-joint only, the paper's stated limit).
        holes: Planned holes ``(entry, target)`` [m] in the bone frame for drilling_coverage.
        plan_yaws: Turns of the base about each hole's line tried by the planner.
        plan_heights: Base heights along each line tried by the planner.
        plan_step: Feed sampling step of the planner [m].
        force_rate_hz: Samples per second of the drilling feed of peak_force_N [Hz].
        delay_s: Extra seconds each design waits before it returns: stands for a costly
            criterion in tests and demonstrations of the fault tolerance (0 otherwise).
        force: Accept a workspace grid above :data:`~puu_pin.analysis.MAX_POSES` poses a design
            (refused otherwise, with its memory and time estimate). It changes no result, so it
            is kept (and part of the manifest) only for such a grid.
    """

    workspace_grid: tuple[int, int, int] = (25, 25, 13)
    workspace_ranges: tuple[tuple[float, float], ...] | None = None
    collisions: bool = True
    bone_pose: tuple[float, ...] | None = None
    bone_lift: bool = True
    min_inverse_condition: float = MIN_INVERSE_CONDITION
    u_joints: bool = True
    holes: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = COVERAGE_HOLES
    plan_yaws: int = 4
    plan_heights: int = 2
    plan_step: float = 0.001
    force_rate_hz: float = 100.0
    delay_s: float = 0.0
    force: bool = False

    def __post_init__(self) -> None:
        def positive_int(name: str, value: Any) -> None:
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
                raise SweepError(f"options.{name} must be a positive integer; got {value!r}")

        grid = tuple(self.workspace_grid)
        if len(grid) != 3:
            raise SweepError(
                f"options.workspace_grid must be three point counts; got {self.workspace_grid!r}"
            )
        for n in grid:
            positive_int("workspace_grid", n)
            if n < 2:  # a single level has no cell to measure a volume with
                raise SweepError(f"options.workspace_grid needs at least 2 points per axis; got {grid!r}")
        object.__setattr__(self, "workspace_grid", tuple(int(n) for n in grid))
        if not isinstance(self.force, bool):
            raise SweepError(f"options.force must be True or False; got {self.force!r}")
        poses = math.prod(self.workspace_grid)
        check_pose_count(poses, f"options.workspace_grid {self.workspace_grid} (a design)", self.force)
        # Below the limit force changes nothing: dropped, so that it leaves the sweep's identity alone.
        object.__setattr__(self, "force", self.force and over_pose_limit(poses))
        if self.workspace_ranges is not None:
            r = np.asarray(self.workspace_ranges, dtype=float)
            if r.shape != (3, 2) or not np.all(np.isfinite(r)) or np.any(r[:, 1] < r[:, 0]):
                raise SweepError(
                    "options.workspace_ranges must be three finite (low, high) pairs; got "
                    f"{self.workspace_ranges!r}"
                )
            object.__setattr__(self, "workspace_ranges", tuple(tuple(map(float, p)) for p in r))
        if self.bone_pose is not None:
            pose = np.asarray(self.bone_pose, dtype=float)
            if pose.shape != (6,) or not np.all(np.isfinite(pose)):
                raise SweepError(
                    f"options.bone_pose must be six finite numbers [m, rad]; got {self.bone_pose!r}"
                )
            object.__setattr__(self, "bone_pose", tuple(map(float, pose)))
        holes = tuple(self.holes)
        if not holes:
            raise SweepError("options.holes is empty: drilling_coverage needs at least one planned hole")
        cleaned = []
        for k, hole in enumerate(holes):
            h = np.asarray(hole, dtype=float)
            if h.shape != (2, 3) or not np.all(np.isfinite(h)):
                raise SweepError(
                    f"options.holes[{k}] must be (entry, target), two finite points [m]; got {hole!r}"
                )
            cleaned.append((tuple(map(float, h[0])), tuple(map(float, h[1]))))
        object.__setattr__(self, "holes", tuple(cleaned))
        for name in ("plan_yaws", "plan_heights"):
            positive_int(name, getattr(self, name))
        for name, low in (
            ("min_inverse_condition", 0.0),
            ("plan_step", 0.0),
            ("force_rate_hz", 0.0),
            ("delay_s", 0.0),
        ):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            if not ok or value < low or (value == low and name in ("plan_step", "force_rate_hz")):
                raise SweepError(f"options.{name} must be a finite number above {low:g}; got {value!r}")
            object.__setattr__(self, name, float(value))
        if self.min_inverse_condition >= 1.0:
            raise SweepError(
                f"options.min_inverse_condition must be in [0, 1); got {self.min_inverse_condition!r}"
            )
        for name in ("collisions", "bone_lift", "u_joints"):
            if not isinstance(getattr(self, name), bool):
                raise SweepError(f"options.{name} must be True or False; got {getattr(self, name)!r}")

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (lists for tuples), as stored in a manifest (``force`` only when set)."""
        data = json.loads(json.dumps(asdict(self)))
        if not data["force"]:
            del data["force"]  # the manifests of sweeps before the option stay the same
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Options:
        """Inverse of :meth:`to_dict` (unknown keys raise :class:`SweepError`)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise SweepError(f"unknown options {unknown}; valid: {', '.join(sorted(known))}")
        return cls(**data)
