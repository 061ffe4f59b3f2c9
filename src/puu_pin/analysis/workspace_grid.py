"""Collision-aware workspace: classify a grid or a random sample of the independent coordinates.

Layer: analysis, above kinematics, singularity measures and collision; nothing here imports the
CLI or drilling.

Each pose of the sample gets a status (:data:`REASONS`): reachable, or the first failure among,
in this order, the IK's (leg cannot reach, branch, stroke, U-joint limit; see
:mod:`puu_pin.kinematics.inverse`), the singularity margin (1/kappa below ``min_inverse_condition``, kappa the
condition number of J with its angle columns divided by r, as in :mod:`puu_pin.kinematics.singularities`), and
a collision (with the first colliding pair of :mod:`puu_pin.collision.scene`, bone pairs first).

A :class:`WorkspaceResult` holds the statuses and computes the volume (in the coordinates, and
of the cloud of ``drill_tip`` positions), the boundary, the extreme tilts about x and y (per z
level and over all z) and the global conditioning index GCI = mean(1/kappa) over reachable poses.
Results save to ``.npz`` with the design and the settings, and plot (Agg, no display needed).

Long runs show a tqdm bar; Ctrl-C stops after the current block and returns the finished part
(``complete`` False); any other error raises :class:`WorkspaceError` carrying that part (and
saves it when ``out`` was given).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from puu_pin.collision import Scene, evaluate
from puu_pin.design import Design
from puu_pin.exceptions import PuuPinError
from puu_pin.kinematics import full_pose, velocity_maps
from puu_pin.kinematics import inverse as ik

NOT_EVALUATED = -1
REACHABLE = ik.OK
SINGULAR = 5
COLLISION = 6
REASONS: dict[int, str] = {
    NOT_EVALUATED: "not evaluated (run stopped)",
    **ik.REASONS,
    SINGULAR: "singularity margin: 1/kappa below the threshold",
    COLLISION: "collision",
}
"""Status codes of a workspace sample and their meaning."""

MIN_INVERSE_CONDITION = 0.05
"""Default singularity margin: poses with 1/kappa below this (kappa > 20) are refused."""

CHUNK = 8192
"""Poses per block (progress bar step, and what an interruption loses at most)."""


class WorkspaceError(PuuPinError, RuntimeError):
    """A workspace run failed part-way; ``partial`` holds what it finished."""

    def __init__(self, message: str, partial: WorkspaceResult) -> None:
        self.partial = partial
        super().__init__(message)


def condition_number(design: Design, J: np.ndarray) -> np.ndarray:
    """Condition number kappa (N,) of J (N, 3, 3), angle columns divided by r (2R1T).

    The normalisation of :func:`puu_pin.kinematics.singularities.singularity` (``condition``), computed here
    from J alone because the workspace needs nothing else of that module's measures.
    """
    scale = np.array([1 / design.r, 1 / design.r, 1.0]) if design.mobility == "2R1T" else np.ones(3)
    out = np.full(J.shape[0], np.inf)
    finite = np.all(np.isfinite(J), axis=(1, 2))
    if finite.any():
        out[finite] = np.linalg.cond(J[finite] * scale)
    return out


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


@dataclass
class WorkspaceResult:
    """Classified samples of the independent coordinates.

    Attributes:
        design: The design.
        settings: How the sample was made and checked (JSON-able; SI units).
        names: Coordinate names.
        coords: (N, 3) samples (SI).
        status: (N,) int8 code of :data:`REASONS` (-1 where the run stopped first).
        leg: (N,) 0-based failing leg of an IK failure, else -1.
        pair: (N,) index into ``pair_names`` of the first colliding pair, else -1.
        pair_names: The scene's pair names (empty without collision checks).
        inverse_condition: (N,) 1/kappa where the IK succeeded, else NaN.
        tip: (N, 3) drill tip positions [m] where the IK succeeded, else NaN.
        grid_shape: Shape of the grid, or None for a random sample.
        axes: The grid axes (three arrays), or None.
        complete: False when the run stopped before the end.
        error: The error that stopped it, if any.
    """

    design: Design
    settings: dict[str, Any]
    names: tuple[str, str, str]
    coords: np.ndarray
    status: np.ndarray
    leg: np.ndarray
    pair: np.ndarray
    pair_names: tuple[str, ...]
    inverse_condition: np.ndarray
    tip: np.ndarray
    grid_shape: tuple[int, int, int] | None = None
    axes: list[np.ndarray] | None = None
    complete: bool = True
    error: str | None = None
    _neighbours: Any = field(default=None, repr=False)

    # -- counts ---------------------------------------------------------------------------
    @property
    def evaluated(self) -> np.ndarray:
        return self.status != NOT_EVALUATED

    @property
    def reachable(self) -> np.ndarray:
        return self.status == REACHABLE

    @property
    def n_done(self) -> int:
        return int(self.evaluated.sum())

    def counts(self) -> dict[str, int]:
        """Number of samples per status (and per colliding pair), by name."""
        out: dict[str, int] = {}
        for code, text in REASONS.items():
            count = int(np.sum(self.status == code))
            if count:
                out[text] = count
        for j, name in enumerate(self.pair_names):
            count = int(np.sum((self.status == COLLISION) & (self.pair == j)))
            if count:
                out[f"collision {name}"] = count
        return out

    # -- measures -------------------------------------------------------------------------
    def sample_volume(self) -> float:
        """Volume of the sampled box in the coordinates (rad^2 m for 2R1T, m^3 for 3T)."""
        ranges = np.asarray(self.settings["ranges"])
        return float(np.prod(ranges[:, 1] - ranges[:, 0]))

    def volume(self) -> float:
        """Reachable volume in the coordinates (rad^2 m for 2R1T, m^3 for 3T).

        The reachable fraction of the evaluated samples times the sampled box.
        """
        done = self.n_done
        return float(self.reachable.sum() / done * self.sample_volume()) if done else 0.0

    def tip_volume(self, voxel: float | None = None) -> dict[str, float]:
        """Volume [m^3] of the cloud of drill tip positions of reachable poses.

        Args:
            voxel: Voxel side [m]; default the median nearest-neighbour spacing of the cloud
                (each sample then fills about one voxel).

        Returns:
            ``{"voxels_m3": occupied voxels times voxel^3, "hull_m3": convex hull volume,
            "voxel_m": the side used}``. The voxel volume depends on the sampling density (it
            converges as both shrink together); the hull is an upper bound of a non-convex
            cloud.
        """
        tips = self.tip[self.reachable]
        if len(tips) < 2:
            return {"voxels_m3": 0.0, "hull_m3": 0.0, "voxel_m": float(voxel or 0.0)}
        if voxel is None:
            from scipy.spatial import cKDTree

            spacing, _ = cKDTree(tips).query(tips, k=2)
            voxel = max(float(np.median(spacing[:, 1])), 1e-5)
        occupied = np.unique(np.floor(tips / voxel).astype(np.int64), axis=0)
        hull = 0.0
        if len(tips) >= 4:
            from scipy.spatial import ConvexHull, QhullError

            try:
                hull = float(ConvexHull(tips).volume)
            except QhullError:  # flat cloud (e.g. a single z level)
                hull = 0.0
        return {"voxels_m3": float(len(occupied) * voxel**3), "hull_m3": hull, "voxel_m": float(voxel)}

    def gci(self) -> float:
        """Global conditioning index: mean of 1/kappa over the reachable samples (NaN if none)."""
        values = self.inverse_condition[self.reachable]
        return float(np.mean(values)) if values.size else float("nan")

    def boundary(self) -> np.ndarray:
        """(N,) True for reachable samples next to an unreachable one (or the grid's edge).

        Grid: the six axis neighbours. Random sample: the 8 nearest neighbours in coordinates
        scaled to the unit box.
        """
        ok = self.reachable
        if self.grid_shape is not None:
            cube = ok.reshape(self.grid_shape)
            edge = np.zeros_like(cube)
            padded = np.pad(cube, 1, constant_values=False)
            for axis in range(3):
                for shift in (-1, 1):
                    edge |= ~np.roll(padded, shift, axis=axis)[1:-1, 1:-1, 1:-1]
            return (cube & edge).ravel()
        from scipy.spatial import cKDTree

        ranges = np.asarray(self.settings["ranges"])
        span = np.where(ranges[:, 1] > ranges[:, 0], ranges[:, 1] - ranges[:, 0], 1.0)
        done = np.flatnonzero(self.evaluated)
        unit = (self.coords[done] - ranges[:, 0]) / span
        k = min(9, len(done))
        _, idx = cKDTree(unit).query(unit, k=k)
        near_bad = ~ok[done][np.atleast_2d(idx)].all(axis=1)
        out = np.zeros(len(ok), dtype=bool)
        out[done] = ok[done] & near_bad
        return out

    def tilt(self, z_levels: np.ndarray | None = None, tolerance: float | None = None) -> dict[str, Any]:
        """Extreme platform tilts alpha (about x) and beta (about y) of reachable samples [rad].

        Args:
            z_levels: Heights [m] to report; default the grid's z axis (or 9 levels for a random
                sample).
            tolerance: Half-width of a level [m]; default half the level spacing.

        Returns:
            ``{"all_z": {...}, "levels": [{"z_m", "alpha_min_rad", ...}, ...]}``; each entry has
            alpha_min/max, beta_min/max over all reachable poses of the level, and
            alpha_min/max_at_beta0, beta_min/max_at_alpha0 for the pure tilts (samples within
            half a grid step of the other angle = 0); NaN where no sample qualifies.
        """
        pose = full_pose(self.design, self.coords)
        alpha, beta, z = np.asarray(pose.alpha), np.asarray(pose.beta), self.coords[:, 2]
        ok = self.reachable
        step = self._angle_step()
        if z_levels is None:
            z_levels = self.axes[2] if self.axes is not None else np.linspace(*self.settings["ranges"][2], 9)
        z_levels = np.atleast_1d(np.asarray(z_levels, dtype=float))
        if tolerance is None:
            tolerance = 0.5 * float(np.min(np.diff(z_levels))) if len(z_levels) > 1 else math.inf

        def extremes(mask: np.ndarray) -> dict[str, float]:
            out = {}
            for name, values, other in (("alpha", alpha, beta), ("beta", beta, alpha)):
                sel = values[mask]
                out[f"{name}_min_rad"] = float(sel.min()) if sel.size else math.nan
                out[f"{name}_max_rad"] = float(sel.max()) if sel.size else math.nan
                pure = values[mask & (np.abs(other) <= step)]
                key = "beta0" if name == "alpha" else "alpha0"
                out[f"{name}_min_at_{key}_rad"] = float(pure.min()) if pure.size else math.nan
                out[f"{name}_max_at_{key}_rad"] = float(pure.max()) if pure.size else math.nan
            return out

        levels = []
        for level in z_levels:
            row = {"z_m": float(level), **extremes(ok & (np.abs(z - level) <= tolerance + 1e-12))}
            levels.append(row)
        return {"all_z": extremes(ok), "levels": levels}

    def _angle_step(self) -> float:
        if self.axes is not None:
            steps = [np.min(np.diff(a)) if len(a) > 1 else math.inf for a in self.axes[:2]]
            return 0.5 * float(min(steps)) + 1e-12
        ranges = np.asarray(self.settings["ranges"])
        n = max(self.n_done, 1)
        # Half the mean spacing of the sample in the angle plane.
        area = (ranges[0, 1] - ranges[0, 0]) * (ranges[1, 1] - ranges[1, 0])
        return 0.5 * float(np.sqrt(area / n ** (2 / 3)))

    def summary(self) -> dict[str, Any]:
        """Every measure in one JSON-able dictionary (SI units in the key names)."""
        tilt = self.tilt()["all_z"]
        return {
            "complete": self.complete,
            "samples": len(self.status),
            "evaluated": self.n_done,
            "reachable": int(self.reachable.sum()),
            "counts": self.counts(),
            "volume_coordinates": self.volume(),
            "volume_unit": "rad^2 m" if self.design.mobility == "2R1T" else "m^3",
            "tip_volume": self.tip_volume(),
            "gci": self.gci(),
            "tilt_all_z": tilt,
            "boundary_samples": int(self.boundary().sum()),
            "error": self.error,
        }

    # -- files ------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """Write the result to a ``.npz`` file with the design and the settings (JSON)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {
            "design": self.design.to_dict(),
            "settings": self.settings,
            "names": list(self.names),
            "pair_names": list(self.pair_names),
            "grid_shape": list(self.grid_shape) if self.grid_shape else None,
            "complete": self.complete,
            "error": self.error,
            "reasons": {str(k): v for k, v in REASONS.items()},
        }
        arrays = {"coords": self.coords, "status": self.status, "leg": self.leg, "pair": self.pair,
                  "inverse_condition": self.inverse_condition, "tip": self.tip}
        if self.axes is not None:
            arrays.update({f"axis_{k}": a for k, a in enumerate(self.axes)})
        np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
        return path

    @classmethod
    def load(cls, path: str | Path) -> WorkspaceResult:
        """Read a result written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            axes = [data[f"axis_{k}"] for k in range(3)] if "axis_0" in data else None
            return cls(
                design=Design(**meta["design"]),
                settings=meta["settings"],
                names=tuple(meta["names"]),
                coords=data["coords"],
                status=data["status"],
                leg=data["leg"],
                pair=data["pair"],
                pair_names=tuple(meta["pair_names"]),
                inverse_condition=data["inverse_condition"],
                tip=data["tip"],
                grid_shape=tuple(meta["grid_shape"]) if meta["grid_shape"] else None,
                axes=axes,
                complete=meta["complete"],
                error=meta["error"],
            )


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
        progress: Show a tqdm bar on stderr.
        chunk: Poses per block.

    Raises:
        ValueError: For neither or both of grid and samples, a grid or sample with zero points,
            bad ranges or a negative margin.
        WorkspaceError: When a block fails; ``error.partial`` holds the finished blocks.
    """
    from puu_pin.collision import default_scene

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
        if len(shape) != 3 or any(isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1
                                  for n in shape):
            raise ValueError(f"grid {grid!r}: three positive integer point counts are needed (a grid with "
                             "zero points has nothing to classify)")
        coords, axes = grid_coordinates(r, shape)  # type: ignore[arg-type]
        kind = {"kind": "grid", "grid": [int(n) for n in shape]}
    else:
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
            raise ValueError(f"samples {samples!r}: a positive integer is needed (zero points have nothing "
                             "to classify)")
        rng = np.random.default_rng(seed)
        coords = r[:, 0] + (r[:, 1] - r[:, 0]) * rng.random((int(samples), 3))
        shape = None
        kind = {"kind": "random", "samples": int(samples), "seed": int(seed)}
    if collisions and scene is None:
        scene = default_scene(robot.design)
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
        "limits": {"stroke_m": design.stroke, "proximal_u_limit_rad": design.proximal_u_limit,
                   "distal_u_limit_rad": design.distal_u_limit},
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
    bar = _progress(n, progress)
    try:
        for start in range(0, n, chunk):
            sl = slice(start, min(start + chunk, n))
            _classify(design, scene if collisions else None, coords[sl], min_inverse_condition, result, sl)
            bar.update(sl.stop - sl.start)
    except KeyboardInterrupt:
        result.complete = False
        result.error = "interrupted"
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


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, enabled: bool):
    if not enabled:
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="pose", desc="workspace", leave=False)


def _classify(design: Design, scene: Scene | None, coords: np.ndarray, margin: float,
              result: WorkspaceResult, sl: slice) -> None:
    names = design.coordinates
    sol = ik.solve(design, check_limits=True, **{name: coords[:, k] for k, name in enumerate(names)})
    status = sol.reason.astype(np.int8).copy()
    leg = sol.leg.copy()
    pair = np.full(len(coords), -1, dtype=np.int16)
    inv = np.full(len(coords), np.nan)
    tip = np.full((len(coords), 3), np.nan)
    ok = np.flatnonzero(sol.ok)
    if ok.size:
        jac = velocity_maps(design, coords[ok], sol.d[ok])
        kappa = condition_number(design, jac.J)
        inv[ok] = 1.0 / kappa
        pose = full_pose(design, coords[ok])
        rot = pose.rotation()
        tip[ok] = np.stack([pose.x, pose.y, pose.z], axis=-1) - design.drill_offset * rot[:, :, 2]
        singular = inv[ok] < margin
        status[ok[singular]] = SINGULAR
        rest = ok[~singular]
        if scene is not None and rest.size:
            report = evaluate(scene, coords[rest], sol.d[rest], exact=False)
            first = report.first
            hit = first >= 0
            status[rest[hit]] = COLLISION
            pair[rest[hit]] = first[hit]
    # Write the block only when it is complete, so an interrupted block leaves no half state.
    result.status[sl], result.leg[sl], result.pair[sl] = status, leg, pair
    result.inverse_condition[sl], result.tip[sl] = inv, tip


__all__ = [
    "COLLISION",
    "MIN_INVERSE_CONDITION",
    "NOT_EVALUATED",
    "REACHABLE",
    "REASONS",
    "SINGULAR",
    "WorkspaceError",
    "WorkspaceResult",
    "condition_number",
    "default_ranges",
    "grid_coordinates",
    "workspace",
]
