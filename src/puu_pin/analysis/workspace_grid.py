"""The collision-aware workspace: classify a grid or a random sample of the independent coordinates.

:func:`workspace` gives each pose of the sample its status
(:data:`~puu_pin.analysis.workspace_result.REASONS`) in blocks and returns a
:class:`~puu_pin.analysis.workspace_result.WorkspaceResult`. Long runs show a tqdm bar; Ctrl-C
stops after the current block and returns the finished part (``complete`` False); any other error
raises :class:`WorkspaceError` carrying that part (and saves it when ``out`` was given).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from puu_pin.analysis.conditioning import MIN_INVERSE_CONDITION, condition_number
from puu_pin.analysis.pose_budget import check_pose_count
from puu_pin.analysis.workspace_result import COLLISION, NOT_EVALUATED, SINGULAR, WorkspaceResult
from puu_pin.collision import Scene, assemble, default_scene, placements_of
from puu_pin.design import Design
from puu_pin.exceptions import PuuPinError
from puu_pin.kinematics import POSE_FIELDS, KinematicModel, Pose
from puu_pin.stop_signals import unwrapped_interrupts

CHUNK = 8192
"""Poses per block (progress bar step, and what an interruption loses at most)."""

PROGRESS_POSES = 50_000
"""Runs of at least this many poses show a progress bar (about 0.25 s and more); smaller ones none."""


class WorkspaceError(PuuPinError, RuntimeError):
    """A workspace run failed part-way; ``partial`` holds what it finished."""

    def __init__(self, message: str, partial: WorkspaceResult) -> None:
        self.partial = partial
        super().__init__(message)


def default_ranges(design: Design) -> np.ndarray:
    """(3, 2) sampling ranges [rad or m]: wide enough to contain every reachable pose.

    2R1T: alpha, beta in +-(proximal + distal U limits), capped at 90 deg; z in z0 +- 1.05
    stroke (a tilt moves the sliders both ways, so z stays within the stroke of z0: a 2-million
    pose random search of the default design found z - z0 in [-49.5, 48.9] mm). 3T: x, y in
    +-L; z the same.
    """
    z0 = design.home_height
    z = (z0 - 1.05 * design.stroke, z0 + 1.05 * design.stroke)
    if design.mobility == "2R1T":
        a = min(design.proximal_u_limit + design.distal_u_limit, 0.5 * math.pi)
        return np.array([(-a, a), (-a, a), z])
    return np.array([(-design.leg_length, design.leg_length)] * 2 + [z])


def _check_ranges(ranges: Any) -> np.ndarray:
    r = np.asarray(ranges, dtype=float)
    if r.shape != (3, 2) or not np.all(np.isfinite(r)):
        raise ValueError(f"ranges must be three finite (low, high) pairs; got {ranges!r}")
    bad = np.flatnonzero(r[:, 1] < r[:, 0])
    if bad.size:
        raise ValueError(f"ranges[{bad[0]}] = {tuple(r[bad[0]].tolist())}: low must not exceed high")
    return r


def grid_coordinates(ranges: np.ndarray, shape: tuple[int, int, int]) -> tuple[np.ndarray, list[np.ndarray]]:
    """(N, 3) coordinates of a regular grid (C order, last axis fastest) and its three axes."""
    axes = [np.linspace(lo, hi, n) for (lo, hi), n in zip(ranges, shape, strict=True)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1), axes


def workspace(
    robot: Any,
    grid: tuple[int, int, int] | None = None,
    samples: int | None = None,
    ranges: Any = None,
    seed: int = 0,
    scene: Scene | None = None,
    collisions: bool = True,
    min_inverse_condition: float = MIN_INVERSE_CONDITION,
    out: str | Path | None = None,
    progress: bool = True,
    chunk: int = CHUNK,
    force: bool = False,
) -> WorkspaceResult:
    """Classify a grid or a random sample of the independent coordinates.

    Args:
        robot: A :class:`~puu_pin.Robot`.
        grid: Points per coordinate ``(n0, n1, n2)`` of a regular grid over ``ranges``.
        samples: Or the size of a uniform random sample over ``ranges`` (``seed``).
        ranges: (3, 2) low/high of each coordinate (SI); default :func:`default_ranges`.
        seed: Seed of the random sample.
        scene: Collision scene; default the procedural bone at its default pose.
        collisions: Check the scene's pairs (False: kinematics and singularity only).
        min_inverse_condition: Singularity margin; poses with 1/kappa below it fail.
        out: Write the result to this ``.npz`` (also the finished part of a failed run).
        progress: Show a tqdm bar on stderr (for :data:`PROGRESS_POSES` poses or more).
        chunk: Poses per block.
        force: Run even above :data:`~puu_pin.analysis.pose_budget.MAX_POSES` poses.

    Raises:
        ValueError: For neither or both of grid and samples, a grid or sample with zero points,
            bad ranges or a negative margin.
        SizeLimitError: For more than :data:`~puu_pin.analysis.pose_budget.MAX_POSES` poses
            without ``force`` (checked before anything is allocated), with the estimate.
        WorkspaceError: When a block fails; ``error.partial`` holds the finished blocks.
        KeyboardInterrupt: Ctrl-C or SIGTERM, raised on with ``interrupt.partial`` holding the
            finished blocks (also written to ``out``), so that no caller runs on past it.
    """
    design: Design = robot.design
    if (grid is None) == (samples is None):
        raise ValueError("give exactly one of grid=(n0, n1, n2) and samples=N")
    r = _check_ranges(default_ranges(design) if ranges is None else ranges)
    if not (math.isfinite(min_inverse_condition) and 0.0 <= min_inverse_condition < 1.0):
        raise ValueError(f"min_inverse_condition must be in [0, 1); got {min_inverse_condition!r}")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise ValueError(f"chunk must be a positive integer; got {chunk!r}")
    axes = None
    if grid is not None:
        shape = tuple(grid)
        if len(shape) != 3 or any(
            isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1 for n in shape
        ):
            raise ValueError(
                f"grid {grid!r}: three positive integer point counts are needed (a grid with "
                "zero points has nothing to classify)"
            )
        check_pose_count(math.prod(int(n) for n in shape), f"grid {tuple(int(n) for n in shape)}", force)
        coords, axes = grid_coordinates(r, shape)  # type: ignore[arg-type]
        kind = {"kind": "grid", "grid": [int(n) for n in shape]}
    else:
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
            raise ValueError(
                f"samples {samples!r}: a positive integer is needed (zero points have nothing to classify)"
            )
        check_pose_count(int(samples), f"samples {int(samples)}", force)
        rng = np.random.default_rng(seed)
        coords = r[:, 0] + (r[:, 1] - r[:, 0]) * rng.random((int(samples), 3))
        shape = None
        kind = {"kind": "random", "samples": int(samples), "seed": int(seed)}
    if collisions and scene is None:
        scene = default_scene(design.nominal)
    n = len(coords)
    has_bone = bool(collisions and scene is not None and scene.bone is not None)
    settings = {
        **kind,
        "ranges": r.tolist(),
        "coordinates": list(design.coordinates),
        "min_inverse_condition": float(min_inverse_condition),
        "collisions": bool(collisions),
        "clearance_m": float(scene.clearance) if (collisions and scene is not None) else None,
        "bone": scene.bone.bone.source if has_bone else None,
        "bone_pose_m_rad": _bone_pose(scene) if has_bone else None,
        "bone_simplified": _simplification(scene) if has_bone else None,
        "limits": {
            "stroke_m": design.stroke,
            "proximal_u_limit_rad": design.proximal_u_limit,
            "distal_u_limit_rad": design.distal_u_limit,
        },
    }
    result = WorkspaceResult(
        design=design,
        settings=settings,
        names=design.coordinates,
        coords=coords,
        status=np.full(n, NOT_EVALUATED, dtype=np.int8),
        leg=np.full(n, -1, dtype=np.int8),
        pair=np.full(n, -1, dtype=np.int16),
        pair_names=scene.pair_names if (collisions and scene is not None) else (),
        inverse_condition=np.full(n, np.nan),
        tip=np.full((n, 3), np.nan),
        grid_shape=shape,  # type: ignore[arg-type]
        axes=axes,
    )
    bar = _progress(n, progress and n >= PROGRESS_POSES)
    try:
        with unwrapped_interrupts():  # a signal met inside a compiled kernel is not a failed block
            for start in range(0, n, chunk):
                sl = slice(start, min(start + chunk, n))
                block = (scene if collisions else None, coords[sl], min_inverse_condition, result, sl)
                _classify(robot.kinematics, *block)
                bar.update(sl.stop - sl.start)
    except KeyboardInterrupt as interrupt:
        # The interrupt goes on (a study or sweep around this run must stop too, with 130 or
        # 143), carrying the finished part for a caller that reports it, as the CLI does.
        result.complete = False
        result.error = "interrupted"
        if out is not None:
            result.save(out)
        interrupt.partial = result  # type: ignore[attr-defined]
        raise
    except Exception as error:
        result.complete = False
        result.error = f"{type(error).__name__}: {error}"
        if out is not None:
            result.save(out)
        raise WorkspaceError(
            f"workspace run failed after {result.n_done} of {n} samples ({result.error}); "
            "the finished part is in error.partial" + (f" and saved to {out}" if out is not None else ""),
            result,
        ) from error
    finally:
        bar.close()
    if out is not None:
        result.save(out)
    return result


def _bone_pose(scene: Scene) -> list[float]:
    bone = scene.bone.bone  # type: ignore[union-attr]
    R = bone.rotation
    # Back to (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll).
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw = math.atan2(R[1, 0], R[0, 0])
    return [*map(float, bone.translation), roll, pitch, yaw]


def _simplification(scene: Scene) -> dict[str, float] | None:
    """How the bone's file was simplified (its distance bound [m]), or None for the file's mesh."""
    done = scene.bone.bone.simplification  # type: ignore[union-attr]
    if done is None:
        return None
    return {
        "source_faces": done.source_faces,
        "faces": done.faces,
        "tolerance_m": done.tolerance,
        "distance_error_m": done.distance_error,
    }


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, enabled: bool):
    if not enabled:
        return _NoBar()
    return tqdm(total=total, unit="pose", desc="workspace", leave=False)


def _classify(
    model: KinematicModel,
    scene: Scene | None,
    coords: np.ndarray,
    margin: float,
    result: WorkspaceResult,
    sl: slice,
) -> None:
    """Classify the poses ``coords`` (n, 3) into ``result[sl]``, every verdict from the robot's model.

    Reach, stroke and U-joint limits from its IK, 1/kappa from its velocity maps, the tip from its
    platform pose and the collisions on its placements: the closed forms of a nominal design, the
    as-built closure of a design with deviations.
    """
    design = model.design
    names = design.coordinates
    sol = model.solve(check_limits=True, **{name: coords[:, k] for k, name in enumerate(names)})
    status = sol.reason.astype(np.int8).copy()
    leg = sol.leg.astype(np.int8).copy()
    pair = np.full(len(coords), -1, dtype=np.int16)
    inv = np.full(len(coords), np.nan)
    tip = np.full((len(coords), 3), np.nan)
    ok = np.flatnonzero(sol.ok)
    if ok.size:
        pose = model.pose_at(coords[ok], sol.d[ok])
        jac = model.velocity_maps(coords[ok], "nan", sol.d[ok], pose=pose)
        kappa = condition_number(design, jac.J)
        inv[ok] = 1.0 / kappa
        rot = pose.rotation()
        tip[ok] = np.stack([pose.x, pose.y, pose.z], axis=-1) - design.drill_offset * rot[:, :, 2]
        singular = inv[ok] < margin
        status[ok[singular]] = SINGULAR
        keep = ~singular
        rest = ok[keep]
        if scene is not None and rest.size:
            poses = Pose(*(np.asarray(getattr(pose, f))[keep] for f in POSE_FIELDS))
            pl = placements_of(model, coords[rest], sol.d[rest], scene.dims.rail_half_length, poses)
            first = assemble(scene, pl, False, False).first
            hit = first >= 0
            status[rest[hit]] = COLLISION
            pair[rest[hit]] = first[hit]
    # Write the block only when it is complete, so an interrupted block leaves no half state.
    result.status[sl], result.leg[sl], result.pair[sl] = status, leg, pair
    result.inverse_condition[sl], result.tip[sl] = inv, tip


__all__ = ["PROGRESS_POSES", "WorkspaceError", "default_ranges", "grid_coordinates", "workspace"]
