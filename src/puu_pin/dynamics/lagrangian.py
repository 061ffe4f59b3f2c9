"""The exact Lagrangian model of the 3-PUU in its independent coordinates.

A second formulation, independent of RNEA and of Pinocchio's kinematics, that the inverse
dynamics of :mod:`puu_pin.dynamics.joint_space` and :mod:`puu_pin.dynamics.task_space` are
tested against. Only the mass model (mass, centre of mass and
rotational inertia of each body, in its body frame) is read from the Pinocchio model, so both
routes use the same bodies.

What it is:

1. Kinematics by hand, in closed form, for every body as a function of the independent
   coordinates c = (alpha, beta, z) (2R1T) or (x, y, z) (3T): the platform pose (parasitic x,
   y, gamma of the 2R1T layout from the leg-plane constraints), the platform joints a_i, the
   slider positions d_i from |a_i - b_i| = L, the leg axis s_i, and the orientation of each
   U-joint cross from its two axes (a U joint's axes are orthogonal: the leg's y axis is
   s_i x w_i / |s_i x w_i| with w_i the platform-fixed distal axis; see :func:`_leg`).
   Bodies: slider, proximal cross, leg, distal cross of each leg; the yokes carry the platform.
   The closed forms are written once per design as CasADi ``SX`` expressions of a symbolic
   3-vector c (:func:`_platform`, :func:`_leg`).
2. Exact derivatives of those expressions by CasADi's algorithmic differentiation
   (``casadi.jacobian``, ``casadi.gradient``, ``casadi.jtimes``). No finite differences, no
   symbolic expansion.
3. The Lagrangian L = K - V with K = 1/2 c_dot^T M(c) c_dot, M = sum over bodies of
   m J_com^T J_com + J_w^T I J_w (J_com the Jacobian of the centre of mass, J_w the body-frame
   angular velocity Jacobian, vee(R^T dR/dc_k)), V = -sum m g . p_com. Lagrange's equations
   are differentiated as written,

       Q = d/dt dL/dc_dot - dL/dc
         = d(dL/dc_dot)/dc c_dot + d(dL/dc_dot)/dc_dot c_ddot - dL/dc,

   i.e. Q = M c_ddot + (sum_j dM/dc_j c_dot_j) c_dot - 1/2 [c_dot^T dM/dc_k c_dot]_k + dV/dc,
   with c_dot and c_ddot symbols too.
4. Generalized forces by virtual power: Q = J_d^T f + J_tool^T w, J_d = dd/dc and J_tool the
   drill-tip twist Jacobian (world frame). So f = J_d^-T (Q - J_tool^T w), solved numerically
   per sample (LU with pivoting) rather than symbolically.

The expressions are compiled into two ``casadi.Function`` objects per model at construction
(about 0.1 s per design) and evaluated on batches with ``Function.map``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from puu_pin.description import LEG_JOINTS, Mechanism
from puu_pin.kinematics import LEG_ANGLES


def _matrix(rows) -> ca.SX:
    """3 x 3 SX matrix from row lists of SX scalars or floats."""
    return ca.vertcat(*[ca.horzcat(*row) for row in rows])


def _normalized(a: ca.SX) -> ca.SX:
    return a / ca.norm_2(a)


def _vee(S: ca.SX) -> ca.SX:
    """The vee of the skew part of a 3 x 3 matrix."""
    return 0.5 * ca.vertcat(S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1])


def _ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# ---------------------------------------------------------------------------------------------
# Closed-form kinematics of every body
# ---------------------------------------------------------------------------------------------
def _platform(design, c: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Platform rotation (3 x 3) and position of O' (3-vector) for coordinates c (SX 3-vector)."""
    if design.mobility == "3T":
        return ca.SX.eye(3), c
    alpha, beta, z = c[0], c[1], c[2]
    c_a, s_a, c_b, s_b = ca.cos(alpha), ca.sin(alpha), ca.cos(beta), ca.sin(beta)
    # gamma from the leg-plane constraints (R12 = R21), as cos/sin without atan2.
    num, den = -s_a * s_b, c_a + c_b
    hyp = ca.sqrt(num * num + den * den)
    sg, cg = num / hyp, den / hyp
    rx = _matrix([[1.0, 0.0, 0.0], [0.0, c_a, -s_a], [0.0, s_a, c_a]])
    ry = _matrix([[c_b, 0.0, s_b], [0.0, 1.0, 0.0], [-s_b, 0.0, c_b]])
    rz = _matrix([[cg, -sg, 0.0], [sg, cg, 0.0], [0.0, 0.0, 1.0]])
    R = ca.mtimes([rx, ry, rz])
    r = design.r
    x = 0.5 * r * (R[0, 0] - R[1, 1])
    y = -r * R[0, 1]
    return R, ca.vertcat(x, y, z)


def _leg(design, R: ca.SX, p: ca.SX, phi: float) -> tuple[list[tuple[ca.SX, ca.SX]], ca.SX]:
    """Frames (rotation, origin) of the five bodies of the leg at angle phi, and d_i.

    The body frames are those of the URDF links (Pinocchio's joint frames), built from the
    joint axes: slider (rail frame), proximal cross, leg (z along the leg s), distal cross,
    yoke (platform-fixed, Rz(phi) Ry(psi) in the platform frame).
    """
    cph, sph = math.cos(phi), math.sin(phi)
    u, t = ca.SX([cph, sph, 0.0]), ca.SX([-sph, cph, 0.0])
    r, Rb, L = design.r, design.R, design.leg_length
    psi = design.theta0 - 0.5 * math.pi
    a = p + r * (R[:, 0] * cph + R[:, 1] * sph)
    radial = ca.dot(u, a) - Rb
    tangential = ca.dot(t, a)
    d = a[2] - ca.sqrt(L * L - radial * radial - tangential * tangential)
    b = ca.vertcat(Rb * cph, Rb * sph, d)
    s = (a - b) / L
    yoke = ca.mtimes(R, ca.SX(_rz(phi) @ _ry(psi)))
    rail = ca.SX(_rz(phi))
    if design.mobility == "2R1T":
        # proximal axes t (slider-fixed), then s; distal axes leg y, then w (platform-fixed).
        w = yoke[:, 0]
        y_leg = _normalized(ca.cross(s, w))
        cross_p = ca.horzcat(ca.cross(t, s), t, s)
        leg = ca.horzcat(ca.cross(y_leg, s), y_leg, s)
        cross_d = ca.horzcat(w, y_leg, ca.cross(w, y_leg))
    else:
        # proximal axes t, then x_c = t x s; distal axes x_c, then the yoke's y (= t here).
        x_c = _normalized(ca.cross(t, s))
        cross_p = ca.horzcat(x_c, t, ca.cross(x_c, t))
        leg = ca.horzcat(x_c, ca.cross(s, x_c), s)
        t_yoke = yoke[:, 1]
        cross_d = ca.horzcat(x_c, t_yoke, ca.cross(x_c, t_yoke))
    frames = [(rail, b), (cross_p, b), (leg, b), (cross_d, a), (yoke, a)]
    return frames, d


def _angular_jacobian(R: ca.SX, c: ca.SX, world: bool = False) -> ca.SX:
    """3 x 3 angular velocity Jacobian of R(c): column k is vee(R^T dR/dc_k), or vee(dR/dc_k R^T)."""
    dR = ca.jacobian(ca.vec(R), c)  # column k: vec(dR/dc_k), column-major like ca.reshape
    cols = []
    for k in range(c.numel()):
        dRk = ca.reshape(dR[:, k], 3, 3)
        cols.append(_vee(ca.mtimes(dRk, R.T) if world else ca.mtimes(R.T, dRk)))
    return ca.horzcat(*cols)


# ---------------------------------------------------------------------------------------------
# The model
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Body:
    mass: float
    lever: np.ndarray  # centre of mass in the body frame [m]
    inertia: np.ndarray  # rotational inertia about the centre of mass, body frame [kg m^2]


def _samples(x) -> np.ndarray:
    """(N, 3) float array from (3,) or (N, 3) input."""
    return np.atleast_2d(np.asarray(x, dtype=float))


def _mapped(function: ca.Function, n: int, *args: np.ndarray) -> list[np.ndarray]:
    """Outputs of ``function`` on N samples, inputs and outputs side by side (rows x N*cols)."""
    if n == 0:  # CasADi refuses an empty map; keep the (0, ...) results of an empty batch.
        return [np.zeros((function.size1_out(i), 0)) for i in range(function.n_out())]
    # call() returns a list even for a single output (plain calling returns the bare matrix).
    return [np.asarray(out) for out in function.map(n).call(list(args))]


def _stacked(out, n: int, cols: int) -> np.ndarray:
    """(N, rows, cols) from a mapped output, the N blocks side by side (rows x N*cols)."""
    out = np.asarray(out)
    return out.reshape(out.shape[0], n, cols).transpose(1, 0, 2)


class LagrangianModel:
    """Lagrange's equations of the closed loop in the independent coordinates.

    Args:
        mechanism: The Pinocchio model; only its design and its body inertias are used.
    """

    def __init__(self, mechanism: Mechanism) -> None:
        self.design = mechanism.design
        model = mechanism.model
        self.gravity = np.array(model.gravity.linear)
        self.bodies: list[list[_Body]] = []
        for names in LEG_JOINTS:
            leg = []
            for name in names:
                inertia = model.inertias[model.getJointId(name)]
                leg.append(_Body(float(inertia.mass), np.array(inertia.lever), np.array(inertia.inertia)))
            self.bodies.append(leg)
        self.drill_offset = self.design.drill_offset
        self._kinematics, self._lagrange = self._functions()

    def _functions(self) -> tuple[ca.Function, ca.Function]:
        """The model's two CasADi functions, built once.

        Returns:
            ``kinematics(c) -> (M, V, J_d, J_tool)`` and ``lagrange(c, c_dot, c_ddot) -> Q``.
        """
        c, cd, cdd = ca.SX.sym("c", 3), ca.SX.sym("c_dot", 3), ca.SX.sym("c_ddot", 3)
        R, p = _platform(self.design, c)
        M, V = ca.SX.zeros(3, 3), ca.SX.zeros(1, 1)
        d = []
        for leg_index, phi in enumerate(LEG_ANGLES):
            frames, d_i = _leg(self.design, R, p, float(phi))
            d.append(d_i)
            for (rot, origin), body in zip(frames, self.bodies[leg_index], strict=True):
                com = origin + ca.mtimes(rot, body.lever)
                J_com = ca.jacobian(com, c)
                J_w = _angular_jacobian(rot, c)
                M += body.mass * ca.mtimes(J_com.T, J_com) + ca.mtimes([J_w.T, body.inertia, J_w])
                V -= body.mass * ca.dot(self.gravity, com)
        # The bodies of a leg repeat most subexpressions (a_i, s_i, d_i and their derivatives):
        # merging them before differentiating M again makes Q's graph about 30 % smaller (2R1T),
        # and its evaluation as much faster.
        M, V = ca.cse([M, V])
        J_d = ca.jacobian(ca.vertcat(*d), c)
        tip = p - self.drill_offset * R[:, 2]
        J_tool = ca.vertcat(ca.jacobian(tip, c), _angular_jacobian(R, c, world=True))
        # Lagrange's equations as written: Q = d/dt dL/dc_dot - dL/dc, the time derivative
        # along (c_dot, c_ddot) by forward-mode products.
        lagrangian = 0.5 * ca.bilin(M, cd, cd) - V
        momentum = ca.gradient(lagrangian, cd)
        Q = ca.jtimes(momentum, c, cd) + ca.jtimes(momentum, cd, cdd) - ca.gradient(lagrangian, c)
        opts = {"cse": True}
        kinematics = ca.Function("kinematics", [c], [M, V, J_d, J_tool], opts)
        lagrange = ca.Function("lagrange", [c, cd, cdd], [Q], opts)
        return kinematics, lagrange

    def _evaluate_kinematics(self, coords) -> tuple[np.ndarray, ...]:
        """M (N, 3, 3), V (N,), J_d (N, 3, 3) and J_tool (N, 6, 3) at coords (N, 3)."""
        c = _samples(coords)
        n = c.shape[0]
        M, V, J_d, J_tool = _mapped(self._kinematics, n, c.T)
        return _stacked(M, n, 3), V[0], _stacked(J_d, n, 3), _stacked(J_tool, n, 3)

    def mass_matrix(self, coords: np.ndarray) -> np.ndarray:
        """M(c) (N, 3, 3) of K = 1/2 c_dot^T M c_dot [SI, mixed units of the coordinates]."""
        return self._evaluate_kinematics(coords)[0]

    def energies(self, coords: np.ndarray, coords_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Kinetic and potential energy [J] (N,) at coordinates and rates (N, 3)."""
        M, V, _, _ = self._evaluate_kinematics(coords)
        cd = _samples(coords_dot)
        return 0.5 * np.einsum("nk,nkl,nl->n", cd, M, cd), V

    def generalized_forces(self, coords, coords_dot, coords_ddot) -> np.ndarray:
        """Q = d/dt dL/dc_dot - dL/dc (N, 3) [N m per rad for angles, N for lengths]."""
        c, cd, cdd = np.broadcast_arrays(_samples(coords), _samples(coords_dot), _samples(coords_ddot))
        return _mapped(self._lagrange, c.shape[0], c.T, cd.T, cdd.T)[0].T

    def tool_jacobian(self, coords) -> np.ndarray:
        """(N, 6, 3) twist of ``drill_tip`` (linear; angular, world frame) per unit c_dot."""
        return self._evaluate_kinematics(coords)[3]

    def actuator_forces(self, coords, coords_dot, coords_ddot, tool_wrench=None) -> np.ndarray:
        """Actuator forces f (N, 3) [N] from Q = J_d^T f + J_tool^T w.

        Args:
            coords: (N, 3) independent coordinates (SI).
            coords_dot: (N, 3) their rates.
            coords_ddot: (N, 3) their accelerations.
            tool_wrench: (6,) or (N, 6) wrench at ``drill_tip`` (force; torque), world frame.
        """
        Q = self.generalized_forces(coords, coords_dot, coords_ddot)
        n = Q.shape[0]
        _, _, J_d, J_tool = self._evaluate_kinematics(np.broadcast_to(_samples(coords), (n, 3)))
        if tool_wrench is not None:
            w = np.broadcast_to(np.asarray(tool_wrench, dtype=float), (n, 6))
            Q = Q - np.einsum("nik,ni->nk", J_tool, w)
        return np.linalg.solve(np.transpose(J_d, (0, 2, 1)), Q[..., None])[..., 0]

    def actuator_jacobian(self, coords) -> np.ndarray:
        """J_d = dd/dc (N, 3, 3) from the closed forms (row i: leg i)."""
        return self._evaluate_kinematics(coords)[2]
