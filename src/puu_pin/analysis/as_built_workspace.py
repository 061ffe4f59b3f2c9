"""The workspace classification of one block of poses for an as-built robot.

The same verdicts as the nominal block of :func:`puu_pin.analysis.workspace` (reach, stroke,
U-joint limits, the singularity margin, collisions), each from the as-built route: the readings
and failure reasons from the as-built IK (Newton on the closure, U-joint limits on the closed
Pinocchio configuration, :func:`~puu_pin.accuracy.as_built_solve`), 1/kappa from the as-built
velocity maps, the tip from the as-built FK, and the collisions on the as-built placements
(:mod:`puu_pin.accuracy.as_built_collisions`).
"""

from __future__ import annotations

import numpy as np

from puu_pin.accuracy import (
    as_built_placements_at,
    as_built_platform,
    as_built_scene,
    as_built_solve,
    as_built_velocity_maps,
)
from puu_pin.analysis.conditioning import condition_number
from puu_pin.analysis.workspace_result import COLLISION, SINGULAR, WorkspaceResult
from puu_pin.collision import Scene, assemble
from puu_pin.description import Mechanism


def classify_block(
    mechanism: Mechanism,
    scene: Scene | None,
    coords: np.ndarray,
    margin: float,
    result: WorkspaceResult,
    sl: slice,
) -> None:
    """Classify the poses ``coords`` (n, 3) of the as-built robot into ``result[sl]``."""
    design = mechanism.design
    names = design.coordinates
    sol = as_built_solve(mechanism, check_limits=True, **{name: coords[:, k] for k, name in enumerate(names)})
    status = sol.reason.astype(np.int8).copy()
    leg = sol.leg.astype(np.int8).copy()
    pair = np.full(len(coords), -1, dtype=np.int16)
    inv = np.full(len(coords), np.nan)
    tip = np.full((len(coords), 3), np.nan)
    ok = np.flatnonzero(sol.ok)
    if ok.size:
        jac = as_built_velocity_maps(mechanism, coords[ok])
        inv[ok] = 1.0 / condition_number(design, jac.J)
        P, R, _ = as_built_platform(design, design.deviations, sol.d[ok])
        tip[ok] = P - design.drill_offset * R[:, :, 2]
        singular = inv[ok] < margin
        status[ok[singular]] = SINGULAR
        keep = ~singular
        rest = ok[keep]
        if scene is not None and rest.size:
            own = as_built_scene(design, scene)
            pl = as_built_placements_at(design, sol.d[rest], P[keep], R[keep], own)
            first = assemble(own, pl, False, False).first
            hit = first >= 0
            status[rest[hit]] = COLLISION
            pair[rest[hit]] = first[hit]
    # Write the block only when it is complete, so an interrupted block leaves no half state.
    result.status[sl], result.leg[sl], result.pair[sl] = status, leg, pair
    result.inverse_condition[sl], result.tip[sl] = inv, tip
