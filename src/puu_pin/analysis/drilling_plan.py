"""Drilling plans: place the robot so its drill feeds along a planned line into the bone, and check it.

Why the base moves. With the orientation held, the 2R1T platform (alpha, beta, z; x, y and gamma
parasitic functions of alpha and beta) can only translate along the base z axis, and its drill
axis is -R e_z. A feed along the drill axis therefore needs R e_z = e_z, i.e. alpha = beta = 0:
the tilts choose a direction but cannot feed along it. (A 3T platform never tilts: the same
holds.) A straight hole along an arbitrary line is drilled with the drill vertical in the base
frame, and the base is placed so that its z axis lies on the planned line, pointing out of the
bone; for 2R1T the drill line at zero tilt is the base axis itself (x = y = 0), so the
placement's translation is what brings the line through an arbitrary point. The remaining
freedoms are the base's turn about the line and its height along it; the plan tries
``yaws`` x ``heights`` candidates and keeps the one with the largest clearance.

Modes (``base=``): ``"free"`` (rotation and translation, the default), ``"translate"`` (keep the
nominal orientation: only lines parallel to the base z axis can be drilled) and ``"fixed"``
(the nominal placement: only the base axis itself).

Each candidate's feed, from ``approach`` before the entry to the target depth, every ``step``,
is checked for reachability (IK with stroke and U-joint limits), singularity margin (1/kappa),
and collisions of every scene pair; the bit in its hole counts as drilling
(:class:`puu_pin.collision.DrillLine`). :mod:`puu_pin.analysis.drill_directions` maps the feasible
directions at one entry.

Frames. ``entry`` and ``target`` are points in the bone frame B. The scene's world frame is the
nominal robot base; a plan's ``base`` is the pose of the placed robot base in that frame, and
its ``scene`` the bone seen from the placed base.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
import trimesh

from puu_pin.analysis.conditioning import MIN_INVERSE_CONDITION
from puu_pin.analysis.feed_poses import feed_poses
from puu_pin.collision import BoneError, DrillLine, Scene, default_scene, evaluate_minima, place_bone
from puu_pin.design import Design
from puu_pin.exceptions import AsBuiltUnsupportedError, PuuPinError
from puu_pin.kinematics import inverse as ik

MIN_DEPTH = 1e-4
"""Shortest hole [m]: entry and target closer than this are one point."""
MIN_STEP = 1e-6
"""Smallest feed sampling step [m] (1 um): finer steps only multiply the poses checked."""
MAX_STEP = 2e-3
"""Largest feed sampling step [m] (2 mm). The feed is checked at its samples only and every part
moves by at most the step between two, so a contact closer than half a step can be missed; a
step of 1e308 m checked the first pose of the feed alone and called the hole feasible."""

ENTRY_TOLERANCE = 1e-3
"""Largest distance of the entry from the bone surface [m]."""

MAX_INCIDENCE = math.radians(75.0)
"""Largest angle between the drilling direction and the inward surface normal at the entry."""

LINE_TOLERANCE = 1e-4
"""Largest distance of the bit axis from the planned line that still counts as drilling [m]."""


class DrillingError(PuuPinError, ValueError):
    """A drilling request is malformed (not: infeasible; that is a plan with a reason)."""


@dataclass
class Candidate:
    """One tried base placement: its turn about the line, height, verdict and margins."""

    yaw: float
    height: float
    feasible: bool
    reason: str
    min_clearance: float = math.nan
    clearance_pair: str = ""


@dataclass
class DrillingPlan:
    """A drilling plan, feasible or not.

    Attributes:
        feasible: Whether the whole feed is reachable, clear and well conditioned.
        reason: Why not (empty when feasible), or for a feasible plan what limits it most.
        entry: (3,) entry point in the bone frame B [m].
        target: (3,) target point in B [m].
        direction: (3,) unit drilling direction in B.
        depth: Hole depth [m].
        base: ``pin.SE3`` of the placed robot base in the scene's world frame (the offset from
            the nominal base), or None when no placement exists.
        coords: (K, 3) independent coordinates along the feed (SI).
        d: (K, 3) actuator displacements along the feed [m] (the actuator trajectory).
        tip_depth: (K,) depth of the drill tip past the entry along the line [m] (negative
            before the entry).
        margins: ``{"stroke_m", "inverse_condition", "bone_clearance_m", "bone_clearance_pair",
            "clearance_m", "clearance_pair"}``, the smallest along the feed: clearances over the
            bone pairs and over every pair, both without drill_bit-bone (checked as drilling).
        scene: The scene as seen from the placed base (bone moved), for further checks.
        candidates: Every placement tried.
    """

    feasible: bool
    reason: str
    entry: np.ndarray
    target: np.ndarray
    direction: np.ndarray
    depth: float
    base: pin.SE3 | None = None
    coords: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    d: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    tip_depth: np.ndarray = field(default_factory=lambda: np.zeros(0))
    margins: dict[str, Any] = field(default_factory=dict)
    scene: Scene | None = None
    candidates: list[Candidate] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        """JSON-able summary (SI units in key names)."""
        base = None
        if self.base is not None:
            base = {"translation_m": self.base.translation.tolist(), "rotation": self.base.rotation.tolist()}
        return {
            "feasible": self.feasible,
            "reason": self.reason,
            "entry_m": self.entry.tolist(),
            "target_m": self.target.tolist(),
            "direction": self.direction.tolist(),
            "depth_m": self.depth,
            "base": base,
            "feed_samples": len(self.d),
            "d_start_m": self.d[0].tolist() if len(self.d) else None,
            "d_end_m": self.d[-1].tolist() if len(self.d) else None,
            "margins": self.margins,
            "candidates_tried": len(self.candidates),
            "candidates_feasible": sum(c.feasible for c in self.candidates),
        }


def bone_point(name: str, value: Any) -> np.ndarray:
    """A point (3,) in the bone frame [m], or a :class:`DrillingError` naming the input ``name``."""
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise DrillingError(f"{name} must be three finite coordinates [m] in the bone frame; got {value!r}")
    return v


def bone_surface(scene: Scene, point_b: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed distance [m] of a bone-frame point to the bone surface and the outward normal there.

    Kept in the bone's cache by point (it depends only on the mesh, in the bone frame): a sweep
    plans the same holes on the same bone for every design (about 4 ms a query).
    """
    bone = scene.bone.bone  # type: ignore[union-attr]
    key = ("surface", np.asarray(point_b, dtype=float).tobytes())
    if key not in bone.cache:
        mesh = bone.mesh
        _, distance, face = trimesh.proximity.closest_point(mesh, point_b[None, :])
        inside = bool(mesh.contains(point_b[None, :])[0])
        normal = np.asarray(mesh.face_normals[face[0]], dtype=float).copy()
        normal.flags.writeable = False  # shared by every caller
        bone.cache[key] = ((-1.0 if inside else 1.0) * float(distance[0]), normal)
    return bone.cache[key]


def line_frame(direction_w: np.ndarray, yaw: float) -> np.ndarray:
    """Base rotation whose z axis is -direction (the drill, pointing down the base z, feeds along it)."""
    z = -direction_w / np.linalg.norm(direction_w)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    frame = np.column_stack([x, y, z])
    c, s = math.cos(yaw), math.sin(yaw)
    return frame @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def plan_drilling(
    robot: Any,
    entry: Any,
    target: Any,
    scene: Scene | None = None,
    base: str = "free",
    approach: float = 0.005,
    step: float = 0.0005,
    yaws: int = 8,
    heights: int = 3,
    min_inverse_condition: float = MIN_INVERSE_CONDITION,
    *,
    first_feasible: bool = False,
    margins: bool = True,
    best_only: bool = False,
) -> DrillingPlan:
    """Plan a straight hole from ``entry`` to ``target`` (bone frame) and check the whole feed.

    Args:
        robot: A :class:`~puu_pin.Robot`.
        entry: (3,) entry point on the bone surface, bone frame [m].
        target: (3,) bottom of the hole, bone frame [m].
        scene: The scene holding the bone (default: the procedural bone at its default pose).
        base: ``"free"``, ``"translate"`` or ``"fixed"`` (see the module doc).
        approach: Feed length before the entry [m].
        step: Feed sampling step [m].
        yaws: Turns of the base about the line to try (``"free"`` only).
        heights: Base heights along the line to try, spread over the stroke's slack.
        min_inverse_condition: Singularity margin along the feed.
        first_feasible: Stop at the first feasible placement instead of trying them all and
            keeping the one with the most clearance to the bone: the same ``feasible``, for
            callers that need only that.
        margins: False: the feasibility only, for callers that need nothing else (the sweep's
            coverage criterion): stops at the first feasible placement (as ``first_feasible``)
            and leaves out the clearance margins, so no exact distance is asked of coal (the
            collision verdicts are exact either way). The plan then has the stroke and
            singularity margins only, and its candidates no clearance.
        best_only: Finish the clearance of a feasible placement only while it can still beat
            the best placement before it (the direction map needs the chosen plan alone): one
            proven no clearer (a clearance to the bone at or below the best so far, which it
            could not replace) keeps a NaN clearance in its candidate. The same plan (placement,
            margins, reason) and the same candidates' verdicts and reasons as without it.

    Returns:
        A :class:`DrillingPlan`; ``plan.feasible`` False with ``plan.reason`` when impossible.

    Raises:
        DrillingError: For malformed input: non-finite points, a hole shorter than
            :data:`MIN_DEPTH` or longer than the bit, an entry off the bone surface, an entry
            too oblique, a bad mode or sampling.
    """
    design: Design = robot.design
    if design.as_built:
        raise AsBuiltUnsupportedError(
            "puu_pin.plan_drilling",
            "its feed is a pure translation of the vertical drill, which an as-built robot does not "
            "follow (2R1T: the tip drifts sideways as z moves; 3T: the drill axis tilts); plan on "
            "load(design.nominal) and check the plan's readings with the as-built robot's collisions",
        )
    scene = default_scene(robot.design) if scene is None else scene
    if scene.bone is None:
        raise DrillingError("plan_drilling needs a scene with a bone")
    e_b, t_b = bone_point("entry", entry), bone_point("target", target)
    if base not in ("free", "translate", "fixed"):
        raise DrillingError(f"base must be 'free', 'translate' or 'fixed'; got {base!r}")
    for name, value in (("approach", approach), ("step", step)):
        if not (math.isfinite(value) and value > 0):
            raise DrillingError(f"{name} must be a positive distance [m]; got {value!r}")
    if step < MIN_STEP:
        raise DrillingError(
            f"step {step!r} m is below the {MIN_STEP * 1e6:g} um resolution a feed is sampled at; "
            "use a step of at least that (the default is 0.5 mm)"
        )
    if step > MAX_STEP:
        raise DrillingError(
            f"step {step!r} m is above {MAX_STEP * 1e3:g} mm: the feed is checked only at its samples, "
            "so a coarser step can miss a contact (the default is 0.5 mm)"
        )
    if approach > 2 * design.stroke:
        raise DrillingError(
            f"approach {approach * 1e3:.6g} mm is longer than the actuators' travel "
            f"({2 * design.stroke * 1e3:g} mm, twice the stroke)"
        )
    depth = float(np.linalg.norm(t_b - e_b))
    if depth < MIN_DEPTH:
        raise DrillingError(
            f"entry and target are {depth * 1e3:.3f} mm apart: a hole needs at least {MIN_DEPTH * 1e3:g} mm"
        )
    if depth >= design.bit_length:
        raise DrillingError(
            f"entry and target are {depth * 1e3:.2f} mm apart but the bit is "
            f"{design.bit_length * 1e3:.2f} mm "
            "long: the drill body would enter the bone; plan a hole shorter than the bit"
        )
    u_b = (t_b - e_b) / depth
    signed, normal = bone_surface(scene, e_b)
    if abs(signed) > ENTRY_TOLERANCE:
        raise DrillingError(
            f"entry {e_b.tolist()} m is {signed * 1e3:+.2f} mm from the bone surface (at most "
            f"{ENTRY_TOLERANCE * 1e3:g} mm); put the entry on the surface"
        )
    incidence = math.acos(max(-1.0, min(1.0, float(-normal @ u_b))))
    if incidence > MAX_INCIDENCE:
        raise DrillingError(
            f"the line enters the bone {math.degrees(incidence):.1f} deg from the inward surface normal "
            f"(at most {math.degrees(MAX_INCIDENCE):.0f} deg); the bit would skid"
        )
    mouth = design.bit_radius * math.tan(incidence) + LINE_TOLERANCE

    geometry = scene.bone
    Rb, tb = geometry.bone.rotation, geometry.bone.translation
    e_w, u_w = Rb @ e_b + tb, Rb @ u_b
    plan = DrillingPlan(False, "", e_b, t_b, u_b, depth)

    z0, stroke = design.home_height, design.stroke
    feed = np.arange(-approach, depth + 0.5 * step, step)
    feed[-1] = min(feed[-1], depth)
    span = depth + approach
    if span > 2 * stroke:
        plan.reason = (
            f"the feed needs {span * 1e3:.1f} mm of travel but the stroke allows {2 * stroke * 1e3:.1f} mm"
        )
        return plan
    # Tip depth s at platform height z: s + z = c (the base is fixed during the feed).
    slack = 2 * stroke - span
    offsets = np.linspace(-0.45 * slack, 0.45 * slack, heights) if heights > 1 else np.zeros(1)
    plan.reason = _mode_refusal(base, e_w, u_w)
    if plan.reason:
        return plan
    if base == "free":
        tries = [(2 * math.pi * k / yaws, float(c)) for k in range(yaws) for c in offsets]
    else:
        tries = [(0.0, float(c)) for c in offsets]

    best: tuple[float, DrillingPlan] | None = None
    for yaw, offset in tries:
        beat = best[0] if best_only and best is not None else None
        candidate, detail = _try(
            robot,
            scene,
            plan,
            e_w,
            u_w,
            feed,
            z0 + offset + (depth - approach) / 2,
            yaw,
            base,
            mouth,
            min_inverse_condition,
            margins,
            beat,
        )
        plan.candidates.append(candidate)
        if candidate.feasible and (best is None or candidate.min_clearance > best[0]):
            best = (candidate.min_clearance, detail)
        if (first_feasible or not margins) and best is not None:
            break
    if best is None:
        plan.reason = _common_reason(plan.candidates)
        return plan
    chosen = best[1]
    chosen.candidates = plan.candidates
    return chosen


def _mode_refusal(base: str, e_w: np.ndarray, u_w: np.ndarray) -> str:
    """Why the ``base`` mode cannot put the drill on the line (entry, direction; world), or ``""``."""
    if base == "translate" and (abs(abs(u_w[2]) - 1.0) > 1e-9 or u_w[2] > 0):
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, -u_w[2]))))
        return (
            f"with the base's orientation kept, the drill feeds straight down the base z axis only "
            f"(alpha = beta = 0, see the module doc); the planned line is {tilt:.2f} deg from it: "
            "use base='free'"
        )
    off = e_w[:2]
    if base == "fixed" and (np.linalg.norm(off) > LINE_TOLERANCE or abs(u_w[2] + 1.0) > 1e-9):
        return (
            f"with the nominal base the drill line is the base z axis only; the planned line is "
            f"{np.linalg.norm(off) * 1e3:.2f} mm off it or not vertical: use base='translate' "
            "or 'free'"
        )
    return ""


def _try(robot, scene, plan, e_w, u_w, feed, c_mid, yaw, mode, mouth, margin, clearances=True, beat=None):
    """Check one placement: base rotation from the line and ``yaw``, base height from ``c_mid``.

    With ``beat`` (a clearance to the bone [m]), a feasible placement proven no clearer than it
    gets a NaN clearance and no plan; one that is clearer gets the margins computed without it.

    With the drill vertical (alpha = beta = 0, no parasitic motion), the tip is at (0, 0, z - D)
    in the base frame, D the drill offset; on the line it is entry + s u (world), s its depth.
    With the base z axis along -u, t_base = entry + (s + z - D) u, so s + z = c is constant
    during the feed: z_k = c - s_k.
    """
    design = robot.design
    D = design.drill_offset
    R_wb = line_frame(u_w, yaw) if mode == "free" else np.eye(3)
    c = float(e_w[2] + D) if mode == "fixed" else float(c_mid)
    z = c - feed
    t_wb = e_w + (c - D) * u_w
    base_pose = pin.SE3(R_wb, t_wb)
    candidate = Candidate(yaw=yaw, height=float(c), feasible=False, reason="")
    # The bone seen from the placed base.
    inv = base_pose.inverse()
    R_bone = inv.rotation @ scene.bone.bone.rotation
    t_bone = inv.rotation @ scene.bone.bone.translation + inv.translation
    try:
        local = place_bone(scene, R_bone, t_bone, tabulate=False)
    except BoneError as error:
        candidate.reason = (
            "the base placement puts the bone through the base (" + str(error).split(": ", 2)[-1] + ")"
        )
        return candidate, None
    coords = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    sol, inv_kappa = feed_poses(design, coords)  # kept by feed: a plan's placements share few
    if inv_kappa is None:
        k = int(np.flatnonzero(~sol.ok)[0])
        leg = int(sol.leg[k])
        who = f"leg {leg + 1}: " if leg >= 0 else ""
        candidate.reason = (
            f"unreachable at tip depth {feed[k] * 1e3:+.2f} mm: {who}{ik.REASONS[int(sol.reason[k])]}"
        )
        return candidate, None
    if np.min(inv_kappa) < margin:
        k = int(np.argmin(inv_kappa))
        candidate.reason = (
            f"singularity margin: 1/kappa = {inv_kappa[k]:.3f} < {margin:g} at tip depth "
            f"{feed[k] * 1e3:+.2f} mm"
        )
        return candidate, None
    # The planned line in the placed base frame: the base axis, entry at height c - D.
    line = DrillLine(
        entry=inv.act(e_w),
        direction=inv.rotation @ u_w,
        depth=plan.depth,
        tolerance=LINE_TOLERANCE,
        mouth=mouth,
    )
    bone_cols = [k for k, (_, b) in enumerate(local.pairs) if b == "bone"]
    # Exact verdicts, and exact distances wherever one can be the smallest over all pairs or over
    # the bone pairs (what the plan reports). The bit approaches the bone and enters its hole by
    # design: its safety is the drilling check (on the line, not past the depth, exposed part
    # clear), not a clearance, so its column is left out.
    # No column set: the verdicts only (exact), no distance asked of coal. With ``beat``, the
    # bone set's search stops once it is proven no clearer than ``beat`` (a placement that cannot
    # replace the best one needs nothing else); one that is clearer gets the same minima and
    # pairs as without it (the same sets in the same order, never stopped).
    sets = [list(range(len(local.pairs))), bone_cols] if clearances else []
    stops = (-np.inf, -np.inf if beat is None else beat)[: len(sets)]
    ignore = (local.index(("drill_bit", "bone")),)
    report, dist = evaluate_minima(local, coords, sol.d, sets, drill=line, ignore=ignore, stop_at=stops)
    if dist is not None and clearances and beat is not None and not dist[:, bone_cols].min() > beat:
        candidate.feasible = True
        return candidate, None
    if dist is None:
        k = int(np.flatnonzero(report.any)[0])
        candidate.reason = f"collision at tip depth {feed[k] * 1e3:+.2f} mm: {', '.join(report[k])}"
        return candidate, None
    candidate.feasible = True
    stroke_margin = float(design.stroke - np.max(np.abs(sol.d)))
    margins = {"stroke_m": stroke_margin, "inverse_condition": float(np.min(inv_kappa))}
    if not clearances:
        candidate.min_clearance = math.nan
        reason = "feasible (clearances not computed: margins=False)"
    else:
        j = np.unravel_index(np.argmin(dist), dist.shape)
        jb = np.unravel_index(np.argmin(dist[:, bone_cols]), (len(dist), len(bone_cols)))
        # Placements are ranked by their clearance to the bone (the robot's own pairs barely
        # change with the placement: the feed is a pure vertical translation of the platform).
        candidate.min_clearance = float(dist[jb[0], bone_cols[jb[1]]])
        candidate.clearance_pair = report.pairs[bone_cols[jb[1]]]
        reason = (
            f"smallest clearance to the bone {candidate.min_clearance * 1e3:.2f} mm "
            f"({candidate.clearance_pair}), overall {float(dist[j]) * 1e3:.2f} mm ({report.pairs[j[1]]})"
        )
        margins.update(
            bone_clearance_m=candidate.min_clearance,
            bone_clearance_pair=candidate.clearance_pair,
            clearance_m=float(dist[j]),
            clearance_pair=report.pairs[j[1]],
        )
    detail = DrillingPlan(
        feasible=True,
        reason=reason,
        entry=plan.entry,
        target=plan.target,
        direction=plan.direction,
        depth=plan.depth,
        base=base_pose,
        coords=coords,
        d=sol.d.copy(),
        tip_depth=feed.copy(),
        margins=margins,
        scene=local,
    )
    return candidate, detail


def _common_reason(candidates: list[Candidate]) -> str:
    """The most frequent failure among the tried placements, with the count."""
    reasons: dict[str, int] = {}
    for c in candidates:
        key = (
            c.reason.split(" at tip depth")[0]
            if c.reason.startswith(("collision", "unreachable"))
            else c.reason
        )
        key = key.split(" (")[0] if key.startswith("the base placement") else key
        reasons[key] = reasons.get(key, 0) + 1
    worst = max(reasons, key=reasons.get)  # type: ignore[arg-type]
    first = next(c.reason for c in candidates if c.reason.startswith(worst[:20]))
    return f"no placement of the {len(candidates)} tried works; most fail as: {first}"


__all__ = ["DrillingError", "DrillingPlan", "plan_drilling"]
