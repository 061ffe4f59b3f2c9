"""Forward kinematics: vectorized Newton on the reduced closure d(coords) = d.

The unknowns are the three independent coordinates; the residual is the closed-form IK
(:mod:`puu_pin.kinematics.inverse`) minus the given actuator displacements, and the Newton matrix
is the exact J = A^-1 B of :mod:`puu_pin.kinematics.jacobians`. Poses that do not converge from
the seed are retried by continuation from the home pose along the straight line in d.
"""

from __future__ import annotations

from functools import lru_cache
from types import ModuleType

import numpy as np

from puu_pin.design import Design
from puu_pin.exceptions import KinematicsError, UnreachablePoseError
from puu_pin.kinematics import scalar as scalar_kinematics
from puu_pin.kinematics.cramer import solve3_stack
from puu_pin.kinematics.inverse import solve
from puu_pin.kinematics.jacobians import full_pose
from puu_pin.kinematics.leg_planes import constrained_rotation, parasitic_translation, third_row
from puu_pin.kinematics.legs import COS, OK, REASONS, SIN, STROKE
from puu_pin.kinematics.nominal_only import require_nominal
from puu_pin.kinematics.pose import Pose

TOLERANCE = 1e-13
"""Converged when every leg's residual |d(coords) - d| is below this [m]; the closure residual
of the configuration built from the result is of the same order."""

MAX_ITERATIONS = 40
BLOCK = 4096
"""Poses per Newton block, so the temporaries stay in cache."""
MAX_ANGLE_STEP = 0.25
"""Largest Newton step on an angle coordinate [rad]; keeps the iteration in the home branch."""


def home_coordinates(design: Design) -> np.ndarray:
    """Independent coordinates of the nominal home pose: (0, 0, z0).

    Raises:
        AsBuiltUnsupportedError: A design with deviations (its home is ``kinematic_model(design).fk(0)``).
    """
    require_nominal(design, "home_coordinates", "fk")
    return np.array([0.0, 0.0, design.home_height])


def _residual_and_jacobian(design: Design, coords: np.ndarray, d: np.ndarray):
    """IK residual (3, N) and its Jacobian (3, 3, N) in one pass (structure of arrays).

    The vector form of :func:`puu_pin.kinematics.scalar.legs_2r1t` / ``legs_3t`` with ``jacobian=True``:
    the parasitic rates come from differentiating the closed-form x, y, gamma.
    """
    r, R, L = design.r, design.R, design.leg_length
    c0, c1, z = coords[:, 0], coords[:, 1], coords[:, 2]
    n = c0.shape[0]
    jac = np.empty((3, 3, n))
    jac[:, 2] = 1.0
    if design.mobility == "3T":
        rho = COS * c0 + SIN * c1 + r
        tau = -SIN * c0 + COS * c1
        g = R - rho
        hv = np.sqrt(L * L - g * g - tau * tau)
        jac[:, 0] = -(g * COS + tau * SIN) / hv
        jac[:, 1] = -(g * SIN - tau * COS) / hv
        return z - hv - d.T, jac
    ca, sa, cb, sb, num, den, _h, cg, sg, r11, r12, r22 = constrained_rotation(c0, c1)
    h2 = num * num + den * den
    r31, r32 = third_row(ca, sa, cb, sb, cg, sg)
    x, y = parasitic_translation(r, r11, r12, r22)
    qx = r * (r11 * COS + r12 * SIN)
    qy = r * (r12 * COS + r22 * SIN)
    qz = r * (r31 * COS + r32 * SIN)
    g = R - (COS * (x + qx) + SIN * (y + qy))
    hv = np.sqrt(L * L - g * g)
    f = z + qz - hv - d.T
    g_a = (sa * num - den * ca * sb) / h2
    g_b = (sb * num - den * sa * cb) / h2
    r11_a, r11_b = -cb * sg * g_a, -sb * cg - cb * sg * g_b
    r22_a = -sa * cg - ca * sg * g_a - ca * sb * sg - sa * sb * cg * g_a
    r22_b = -ca * sg * g_b - sa * cb * sg - sa * sb * cg * g_b
    r12_a, r12_b = -cb * cg * g_a, sb * sg - cb * cg * g_b
    c3x, c3y, c3z = sb, -sa * cb, ca * cb
    slope = g / hv
    for j, (vx, vy, ox, oy, oz) in enumerate(
        (
            (0.5 * r * (r11_a - r22_a), -r * r12_a, 1.0 + g_a * c3x, g_a * c3y, g_a * c3z),
            (0.5 * r * (r11_b - r22_b), -r * r12_b, g_b * c3x, ca + g_b * c3y, sa + g_b * c3z),
        )
    ):
        dax = vx + oy * qz - oz * qy
        day = vy + oz * qx - ox * qz
        daz = ox * qy - oy * qx
        jac[:, j] = daz - slope * (COS * dax + SIN * day)
    return f, jac


def _newton(
    design: Design, d: np.ndarray, seed: np.ndarray, iterations: int
) -> tuple[np.ndarray, np.ndarray]:
    """Newton from seed; returns the coordinates and the final max residual per pose."""
    coords = seed.copy()
    n = d.shape[0]
    residual = np.full(n, np.inf)
    active = np.arange(n)
    cap = MAX_ANGLE_STEP if design.mobility == "2R1T" else np.inf
    with np.errstate(invalid="ignore", divide="ignore"):
        for _ in range(iterations + 1):
            if active.size == 0:
                break
            c = coords[active]
            f, jac = _residual_and_jacobian(design, c, d[active])
            err = np.max(np.abs(f), axis=0)
            err = np.where(np.isnan(err), np.inf, err)
            residual[active] = err
            keep = ~((err < TOLERANCE) | ~np.isfinite(err))
            if _ == iterations:
                break
            active, c, f, jac = active[keep], c[keep], f[:, keep], jac[..., keep]
            if active.size == 0:
                break
            step, _det = solve3_stack(jac, f)
            scale = np.maximum(1.0, np.maximum(np.abs(step[0]), np.abs(step[1])) / cap)
            coords[active] = c - (step / scale).T
    return coords, residual


def solve_fk(design: Design, d: np.ndarray, seed: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Independent coordinates (N, 3) for actuator displacements d (N, 3), and the residuals.

    Args:
        design: The design.
        d: (N, 3) actuator displacements [m].
        seed: (N, 3) or (3,) starting coordinates; default the home pose.

    Returns:
        coords (N, 3) and residual (N,) = max leg residual [m] (inf where it failed).

    Raises:
        AsBuiltUnsupportedError: A design with deviations.
    """
    require_nominal(design, "solve_fk", "fk")
    d = np.asarray(d, dtype=float)
    n = d.shape[0]
    if seed is None:
        start = _linear_guesses(design, d)
    else:
        start = np.broadcast_to(np.asarray(seed, dtype=float), (n, 3)).copy()
    coords = np.empty((n, 3))
    residual = np.empty(n)
    for lo in range(0, n, BLOCK):
        sl = slice(lo, min(lo + BLOCK, n))
        coords[sl], residual[sl] = _newton(design, d[sl], start[sl], MAX_ITERATIONS)
    failed = np.flatnonzero(~(residual < TOLERANCE))
    if failed.size:
        # Continuation from home along d(t) = t d stays on the home assembly mode.
        c = np.broadcast_to(home_coordinates(design), (failed.size, 3)).copy()
        home_d = np.zeros((failed.size, 3))
        for t in np.linspace(0.125, 1.0, 8):
            target = home_d + t * (d[failed] - home_d)
            c, res = _newton(design, target, c, MAX_ITERATIONS)
        coords[failed], residual[failed] = c, res
    return coords, residual


def check_actuators(design: Design, d: np.ndarray) -> np.ndarray:
    """Validate actuator displacements: shape (3,) or (N, 3), finite. Returns (N, 3)."""
    a = np.asarray(d, dtype=float)
    if a.ndim not in (1, 2) or a.shape[-1] != 3:
        raise ValueError(f"actuator displacements d must have shape (3,) or (N, 3); got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(np.atleast_2d(a)))[0]
        raise ValueError(
            f"actuator displacements d must be finite; got {np.atleast_2d(a)[tuple(bad)]!r} at {tuple(bad)}"
        )
    return np.atleast_2d(a)


def fk(
    design: Design,
    d: np.ndarray,
    seed: Pose | np.ndarray | None = None,
    on_failure: str = "raise",
    check_limits: bool = True,
) -> Pose:
    """Platform pose for actuator displacements d of shape (3,) or (N, 3).

    Args:
        design: The design.
        d: Actuator displacements [m].
        seed: Starting pose (a :class:`Pose` or independent coordinates) for continuity along a
            trajectory; default the home pose.
        on_failure: ``"raise"`` or ``"nan"`` (NaN rows and ``Pose.mask`` False instead).
        check_limits: Reject results outside the stroke or the U-joint limits.

    Raises:
        ValueError: Bad shape, NaN/inf, unknown ``on_failure``.
        UnreachablePoseError: d outside the stroke, or a solution violating a U-joint limit.
        KinematicsError: Newton did not converge (the residual and the input are attached).
        AsBuiltUnsupportedError: A design with deviations (use its kinematic model's ``fk``).
    """
    require_nominal(design, "fk", "fk")
    if on_failure not in ("raise", "nan"):
        raise ValueError(f"on_failure must be 'raise' or 'nan'; got {on_failure!r}")
    if type(d) is not np.ndarray and type(d) in (list, tuple) and len(d) == 3:
        d = np.array(d, dtype=float)  # the same values take the compiled route below
    if seed is None and check_limits and type(d) is np.ndarray and d.shape == (3,) and d.dtype == FLOAT:
        out = compiled_pose(design, d, NO_LEGS, NO_Q)
        if out is not None:
            return Pose(out[0], out[1], out[2], out[3], out[4], out[5], mask=np.True_)
    scalar = np.ndim(d) == 1
    dd = check_actuators(design, d)
    if scalar:
        return _fk_single(design, dd[0], seed, on_failure, check_limits)
    seed_coords = None
    if isinstance(seed, Pose):
        seed_coords = np.atleast_2d(seed.coordinates(design.coordinates))
    elif seed is not None:
        seed_coords = np.atleast_2d(np.asarray(seed, dtype=float))
    coords, residual = solve_fk(design, dd, seed_coords)
    converged = residual < TOLERANCE
    reason = np.where(converged, OK, -1)
    leg = np.full(dd.shape[0], -1)
    margin = np.full(dd.shape[0], np.nan)
    if check_limits:
        over = np.abs(dd) - design.stroke
        stroke_bad = over.max(axis=1) > 0
        reason[stroke_bad] = STROKE
        leg[stroke_bad] = np.argmax(over, axis=1)[stroke_bad]
        margin[stroke_bad] = -over.max(axis=1)[stroke_bad]
        ok_idx = np.flatnonzero(reason == OK)
        if ok_idx.size:
            names = design.coordinates
            check = solve(design, **{nm: coords[ok_idx, k] for k, nm in enumerate(names)})
            bad = check.reason != OK
            reason[ok_idx[bad]] = check.reason[bad]
            leg[ok_idx[bad]] = check.leg[bad]
            margin[ok_idx[bad]] = check.margin[bad]
    mask = reason == OK
    if on_failure == "raise" and not mask.all():
        k = int(np.flatnonzero(~mask)[0])
        if reason[k] == -1:
            raise KinematicsError(
                f"forward kinematics did not converge{'' if scalar else f' at index {k}'}: residual "
                f"{residual[k]:.3g} m for d = {dd[k].tolist()} m",
                residual=float(residual[k]),
                input=dd[k].copy(),
            )
        raise UnreachablePoseError(
            int(leg[k]) + 1 if leg[k] >= 0 else None,
            REASONS[int(reason[k])],
            float(margin[k]),
            index=None if scalar else k,
        )
    coords[~mask] = np.nan
    pose = full_pose(design, coords)
    if scalar:
        return Pose(
            *(np.asarray(getattr(pose, f))[0] for f in ("x", "y", "z", "alpha", "beta", "gamma")),
            mask=mask[0],
        )
    return Pose(pose.x, pose.y, pose.z, pose.alpha, pose.beta, pose.gamma, mask=mask)


FLOAT = np.dtype(float)
NO_LEGS = np.zeros((3, 5), dtype=np.int64)
NO_Q = np.empty(0)
"""Arguments of :func:`compiled_pose` when no configuration is wanted."""


def compiled_pose(design: Design, d: np.ndarray, leg_q: np.ndarray, q: np.ndarray) -> np.ndarray | None:
    """The compiled one-pose route (:mod:`puu_pin.kinematics.compiled_scalar`) for d (3,) float [m].

    While numba's disk cache lacks the kernel, the first :data:`COMPILE_AFTER` calls of a process
    are answered by its copy in Python floats (:func:`puu_pin.kinematics.scalar.solve_pose`, the
    same bits) instead of compiling it.

    Returns the pose (6,) (x, y, z, alpha, beta, gamma) and fills q (nq,) at ``leg_q`` when q is
    not empty; None when the pose needs the Python route (a failure, a limit, a hard case).

    Raises:
        AsBuiltUnsupportedError: A design with deviations (the kernel holds the closed form).
    """
    require_nominal(design, "compiled_pose", "fk")
    # lazy: numba (about 0.3 s to import) stays out of ``import puu_pin``
    from puu_pin.kinematics import compiled_scalar

    p = design.__dict__.get("_compiled_fk_parameters")
    if p is None:
        p = compiled_scalar.fk_parameters(design, _home_inverse_jacobian(design))
    pose = np.empty(6)
    kernel = _ROUTE.kernel
    if kernel is None:
        args = (p, d, leg_q, pose, q, TOLERANCE, MAX_ITERATIONS, MAX_ANGLE_STEP)
        kernel = _ROUTE.choose(compiled_scalar, args)
        if kernel is None:
            status = scalar_kinematics.solve_pose(design, *args)
            if status != scalar_kinematics.UNDECIDED:
                return pose if status == scalar_kinematics.SOLVED else None
            kernel = _ROUTE.kernel = compiled_scalar.solve_pose  # only its arithmetic can say
    status = kernel(p, d, leg_q, pose, q, TOLERANCE, MAX_ITERATIONS, MAX_ANGLE_STEP)
    return pose if status == compiled_scalar.OK else None


COMPILE_AFTER = 2000
"""One-pose calls of :func:`compiled_pose` a process answers in Python before it compiles the
kernel, when numba's disk cache lacks it. Compiling costs 1-2.4 s of CPU and saves 16-32 us a
call (docs/performance.md, "The cold start (issue 22, sixth round)"): a quick study makes three
calls and never compiles it; a process that makes thousands compiles it after 0.03-0.07 s of
Python answers, and later processes load it from the cache."""


class _Route:
    """This process's one-pose FK: the compiled kernel, or its Python copy (the same bits)."""

    def __init__(self) -> None:
        self.kernel = None  # compiled_scalar.solve_pose once chosen, for the rest of the process
        self.probed = False
        self.python_calls = 0

    def choose(self, compiled_scalar: ModuleType, args: tuple):
        """The kernel, or None: answer in Python.

        The kernel when this process or numba's disk cache has it (checked once), or when
        :data:`COMPILE_AFTER` Python answers have been given.
        """
        if not self.probed:
            self.probed = True
            if compiled_scalar.in_disk_cache(*args):
                self.kernel = compiled_scalar.solve_pose
        if self.kernel is None and self.python_calls >= COMPILE_AFTER:
            self.kernel = compiled_scalar.solve_pose
        if self.kernel is None:
            self.python_calls += 1
        return self.kernel


_ROUTE = _Route()


def compiled_pose_kernel(design: Design) -> tuple:
    """What :func:`compiled_pose` calls, for a caller that calls it per pose itself.

    Returns ``(kernel, p, tol, iterations, angle_step)``: ``kernel(p, d, leg_q, pose, q, tol,
    iterations, angle_step)`` is :func:`puu_pin.kinematics.compiled_scalar.solve_pose` (status
    0 when done), ``p`` the design's parameters and the Newton's settings of this module as they
    are now (a caller that keeps them does not see later changes of ``TOLERANCE``,
    ``MAX_ITERATIONS`` or ``MAX_ANGLE_STEP``). It saves :func:`compiled_pose`'s checks and
    allocation (about 1.5 us) on every call of the one-sample inverse dynamics.

    Raises:
        AsBuiltUnsupportedError: A design with deviations.
    """
    require_nominal(design, "compiled_pose_kernel", "fk")
    from puu_pin.kinematics import compiled_scalar  # lazy: numba, as in compiled_pose

    p = compiled_scalar.fk_parameters(design, _home_inverse_jacobian(design))
    return compiled_scalar.solve_pose, p, TOLERANCE, MAX_ITERATIONS, MAX_ANGLE_STEP


def _fk_single(design: Design, d: np.ndarray, seed, on_failure: str, check_limits: bool) -> Pose:
    """The one-pose case of :func:`fk` in plain floats (see :mod:`puu_pin.kinematics.scalar`)."""
    return fk_single_with_angles(design, d, seed, on_failure, check_limits)[0]


def fk_single_with_angles(design: Design, d: np.ndarray, seed, on_failure: str, check_limits: bool):
    """One-pose FK returning (pose, passive angles per leg or None)."""
    if isinstance(seed, Pose):
        start = tuple(float(v) for v in np.ravel(seed.coordinates(design.coordinates))[:3])
    elif seed is not None:
        start = tuple(float(v) for v in np.ravel(seed)[:3])
    else:
        start = _linear_guess(design, d)
    dl = [float(v) for v in d]
    failure = None
    angles = None
    coords = (np.nan, np.nan, np.nan)
    over = [abs(v) - design.stroke for v in dl]
    worst = max(range(3), key=over.__getitem__)
    if check_limits and over[worst] > 0:
        failure = UnreachablePoseError(worst + 1, REASONS[STROKE], -over[worst])
    else:
        coords, residual, legs = scalar_kinematics.fk(
            design, dl, start, TOLERANCE, MAX_ITERATIONS, MAX_ANGLE_STEP
        )
        if not residual < TOLERANCE:
            # The batch path adds the continuation from home; use it for the hard cases.
            c, res = solve_fk(design, d[None, :], None if seed is None else np.array(start)[None, :])
            coords, residual = tuple(c[0]), float(res[0])
            legs = scalar_kinematics.solve_legs(design, *coords, False)[0] if residual < TOLERANCE else None
        if not residual < TOLERANCE:
            failure = KinematicsError(
                f"forward kinematics did not converge: residual {residual:.3g} m for d = {dl} m",
                residual=float(residual),
                input=d.copy(),
            )
        elif check_limits:
            code, leg, margin, angles = scalar_kinematics.check(design, coords[0], coords[1], legs, True)
            if code != OK:
                failure = UnreachablePoseError(leg + 1 if leg >= 0 else None, REASONS[code], margin)
    if failure is not None:
        if on_failure == "raise":
            raise failure
        coords = (np.nan, np.nan, np.nan)
        angles = None
    return _single_pose(design, coords, failure is None), angles


@lru_cache(maxsize=32)
def _home_inverse_jacobian(design: Design) -> np.ndarray:
    home = home_coordinates(design)
    _legs, _code, _leg, rows = scalar_kinematics.solve_legs(design, *home, True)
    return np.linalg.inv(np.array(rows))


def _linear_guess(design: Design, d: np.ndarray) -> tuple[float, float, float]:
    """First-order guess home + J_home^-1 d; saves a Newton step, stays on the home branch."""
    step = _home_inverse_jacobian(design) @ d
    limit = MAX_ANGLE_STEP if design.mobility == "2R1T" else np.inf
    scale = max(1.0, abs(step[0]) / limit, abs(step[1]) / limit)
    return tuple(float(v) for v in home_coordinates(design) + step / scale)


def _linear_guesses(design: Design, d: np.ndarray) -> np.ndarray:
    """:func:`_linear_guess` for a batch d (N, 3)."""
    step = d @ _home_inverse_jacobian(design).T
    if design.mobility == "2R1T":
        scale = np.maximum(1.0, np.max(np.abs(step[:, :2]), axis=1) / MAX_ANGLE_STEP)
        step /= scale[:, None]
    return home_coordinates(design) + step


def _single_pose(design: Design, coords, valid: bool) -> Pose:
    c0, c1, c2 = (float(v) for v in coords)
    if design.mobility == "2R1T":
        if valid:
            x, y, gamma = scalar_kinematics.parasitic(c0, c1, design.r)
        else:
            x = y = gamma = np.nan
        return Pose(
            np.float64(x),
            np.float64(y),
            np.float64(c2),
            np.float64(c0),
            np.float64(c1),
            np.float64(gamma),
            mask=np.bool_(valid),
        )
    zero = np.float64(0.0 if valid else np.nan)
    return Pose(np.float64(c0), np.float64(c1), np.float64(c2), zero, zero, zero, mask=np.bool_(valid))
