"""Closed configurations along an actuator path, and the world placements of their geometry."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from puu_pin.description import Mechanism
from puu_pin.kinematics import check_actuators, configuration_from_pose, fk


def configurations(mechanism: Mechanism, d: np.ndarray) -> np.ndarray:
    """Closed configurations (N, nq) along a path of actuator displacements d (N, 3) [m].

    Every sample is solved on the home assembly branch, so the loop never opens on screen.
    Raises as :func:`puu_pin.kinematics.fk` for the first bad sample (its index is in the error).
    """
    dd = check_actuators(mechanism.design, d)
    pose = fk(mechanism.design, dd)
    return configuration_from_pose(mechanism, pose, dd)


def placements_along(mechanism: Mechanism, qs: np.ndarray, kind: str = "visual") -> list[dict[str, pin.SE3]]:
    """World placement of every geometry object, by name, for each configuration of qs (N, nq).

    One Pinocchio data serves all the configurations.

    Args:
        mechanism: The Pinocchio model.
        qs: Configurations (N, nq).
        kind: ``"visual"`` or ``"collision"`` geometry.
    """
    if kind not in ("visual", "collision"):
        raise ValueError(f"kind must be 'visual' or 'collision'; got {kind!r}")
    geometry = mechanism.visual_model if kind == "visual" else mechanism.collision_model
    data = mechanism.model.createData()
    geometry_data = geometry.createData()
    names = [g.name for g in geometry.geometryObjects]
    out = []
    for q in qs:
        pin.updateGeometryPlacements(mechanism.model, data, geometry, geometry_data, q)
        out.append({name: geometry_data.oMg[k].copy() for k, name in enumerate(names)})
    return out


def geometry_placements(mechanism: Mechanism, q: np.ndarray, kind: str = "visual") -> dict[str, pin.SE3]:
    """World placement of every geometry object at configuration q (nq,), by geometry name.

    Args:
        mechanism: The Pinocchio model.
        q: Configuration (nq,).
        kind: ``"visual"`` or ``"collision"``.
    """
    return placements_along(mechanism, np.asarray(q, dtype=float)[None], kind)[0]


__all__ = ["configurations", "geometry_placements", "placements_along"]
