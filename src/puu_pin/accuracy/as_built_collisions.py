"""Collisions and distances of an as-built robot: the collision queries on the as-built placements.

The collision layer's queries (:func:`puu_pin.collision.assemble`) take a
:class:`~puu_pin.collision.Placements`; this module builds it from the as-built closure instead of
the nominal closed form:

- platform (P, R) from the as-built forward kinematics (Newton on the closure,
  :func:`~puu_pin.accuracy.as_built.as_built_platform`), distal centres A_i = P + R a_i;
- slider centres B_i = B0_i + (d_i - zero_i) u_i on the tilted rails, the sliders turned with
  their rails (Rx(tilt_x) Ry(tilt_y) Rz(phi_i), as the xacro's actuator frames);
- legs of their as-built lengths L_i, from B_i to A_i (|A_i - B_i| = L_i on the closure);
- rails along u_i through B0_i, of the nominal half length. The URDF draws the rails at their
  CAD places; here each rail is where its slider runs (docs/accuracy.md).

The scene's slider table is tabulated on the nominal rails, so it is dropped: the broad phase of
:func:`collisions` bounds the sliders by the bone's distance grid instead, which holds for any
placement. Everything else (shapes, bone, pairs, clearance) is the scene's own.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import numpy as np

from puu_pin.accuracy.as_built import AsBuiltLegs, as_built_platform
from puu_pin.accuracy.as_built_kinematics import fk
from puu_pin.design import Design
from puu_pin.exceptions import AccuracyError
from puu_pin.kinematics import LEG_ANGLES, check_actuators, yaw_matrix

if TYPE_CHECKING:  # the collision layer loads trimesh and the bone grid: imported where used
    from puu_pin.collision import Collisions, Distances, DrillLine, Placements, Scene


def placements(
    design: Design, d: np.ndarray, scene: Scene, on_failure: str = "nan"
) -> tuple[Placements, np.ndarray]:
    """As-built placements of the moving parts for actuator readings d (3,) or (N, 3) [m].

    Args:
        design: A design with deviations.
        d: Actuator readings (what the actuators show; the joint moves by d - zero).
        scene: The scene (its rail half length).
        on_failure: ``"raise"``: the as-built FK's error for the first reading outside the stroke
            or that does not close; ``"nan"``: such rows get the home placement with NaN
            displacements (the queries mark them invalid).

    Returns:
        (placements with N rows, valid mask (N,)).

    Raises:
        UnreachablePoseError, KinematicsError: In ``"raise"`` mode, as :func:`as_built_fk`.
    """
    dd = check_actuators(design, d)
    mask = np.atleast_1d(np.asarray(fk(design, dd, on_failure).mask, dtype=bool))
    legs = AsBuiltLegs.of(design, design.deviations)
    readings = np.where(mask[:, None], dd, legs.zero[None])  # the home pose where it fails
    P, R, _ = as_built_platform(design, design.deviations, readings)
    pl = placements_at(design, readings, P, R, scene)
    pl.d = np.where(mask[:, None], dd, np.nan)
    return pl, mask


def placements_at(design: Design, d: np.ndarray, P: np.ndarray, R: np.ndarray, scene: Scene) -> Placements:
    """As-built placements for readings d (N, 3) [m] whose closed platform pose (P, R) is known.

    (P (N, 3) [m], R (N, 3, 3)) must be the as-built closure's for d (for instance from
    :func:`~puu_pin.accuracy.as_built.as_built_platform`).
    """
    # lazy: the collision layer loads trimesh and builds the bone grid, kept out of ``import puu_pin``
    from puu_pin.collision import Placements

    legs = AsBuiltLegs.of(design, design.deviations)
    d_true = d - legs.zero
    a = P[:, None, :] + np.einsum("nij,lj->nli", R, legs.anchor)
    b = legs.base[None] + d_true[..., None] * legs.rail[None]
    tilts = design.deviations.rail_rotations()
    slider_rot = np.stack([tilts[k] @ yaw_matrix(LEG_ANGLES[k]) for k in range(3)])
    half = scene.dims.rail_half_length
    rails = np.stack([legs.base - half * legs.rail, legs.base + half * legs.rail], axis=1)
    return Placements(
        a=a,
        b=b,
        p=P,
        rot=R,
        d=np.array(d, dtype=float),
        leg_lengths=legs.length.copy(),
        slider_rot=slider_rot,
        rails=rails,
    )


def as_built_scene(design: Design, scene: Scene | None = None) -> Scene:
    """The scene of the as-built queries: ``scene`` (default: the procedural bone), no slider table.

    The slider table holds only on the nominal rails, so the sliders fall to the grid bounds.

    Raises:
        AccuracyError: A scene built for another design than this one or its nominal design.
    """
    # lazy: the collision layer loads trimesh and builds the bone grid, kept out of ``import puu_pin``
    from puu_pin.collision import default_scene

    if scene is None:
        scene = default_scene(design.nominal)
    elif scene.design.nominal != design.nominal:
        raise AccuracyError(
            "scene", f"a scene of another design ({scene.design})", f"a scene of {design.nominal}"
        )
    return dataclasses.replace(scene, slider_table=None)


def distances(
    design: Design, d: np.ndarray, scene: Scene | None = None, on_unreachable: str = "raise"
) -> Distances:
    """Signed distance [m] of every scene pair of the as-built robot at readings d (3,) or (N, 3).

    Every distance exact (coal for the bone pairs, closed form for the robot pairs), as
    :func:`puu_pin.collision.distances`.

    Raises:
        UnreachablePoseError, KinematicsError: In ``"raise"`` mode, for the first reading outside
            the stroke or that does not close (its index in a batch).
    """
    # lazy: the collision layer loads trimesh and builds the bone grid, kept out of ``import puu_pin``
    from puu_pin.collision import assemble

    _check_mode(on_unreachable)
    scene = as_built_scene(design, scene)
    pl, _ = placements(design, d, scene, on_unreachable)
    return assemble(scene, pl, True, True).distances


def collisions(
    design: Design, d: np.ndarray, scene: Scene | None = None, drill: DrillLine | None = None
) -> Collisions:
    """Colliding pairs of the as-built robot at readings d (3,) or (N, 3) [m].

    The fast verdicts of :func:`puu_pin.collision.collisions` on the as-built placements;
    readings whose FK fails are invalid and collide with nothing.
    """
    # lazy: the collision layer loads trimesh and builds the bone grid, kept out of ``import puu_pin``
    from puu_pin.collision import assemble

    scene = as_built_scene(design, scene)
    pl, _ = placements(design, d, scene, "nan")
    return assemble(scene, pl, False, False, drill)


def _check_mode(value: Any) -> None:
    if value not in ("raise", "nan"):
        raise ValueError(f"on_unreachable must be 'raise' or 'nan'; got {value!r}")
