"""Energies of closed states, and the force and power envelope of an inverse-dynamics result."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from puu_pin.description import Mechanism
from puu_pin.dynamics.inputs import samples
from puu_pin.dynamics.joint_space import InverseDynamicsResult
from puu_pin.dynamics.solver import solver_cache


def energies(mechanism: Mechanism, q: ArrayLike, q_dot: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential energy [J] of states (N, 15), by Pinocchio's energy functions.

    The potential is -sum m_b g . c_b (zero at the world origin), gravity -9.81 m/s^2 along z.
    """
    ws = solver_cache(mechanism)
    Q = samples("q", q, ws.model.nv)
    V = samples("q_dot", q_dot, ws.model.nv, Q.shape[0])
    kinetic = np.array([pin.computeKineticEnergy(ws.model, ws.data, a, b) for a, b in zip(Q, V, strict=True)])
    potential = np.array([pin.computePotentialEnergy(ws.model, ws.data, a) for a in Q])
    return kinetic, potential


@dataclass(frozen=True)
class Envelope:
    """Force and power envelope over a trajectory.

    Attributes:
        max_abs_force: (3,) max |f_i| over the samples [N].
        rms_force: (3,) RMS of f_i [N].
        peak_power: (3,) max |f_i d_dot_i| [W].
        peak_total_power: Max |f . d_dot| [W].
        mean_power: Mean of f . d_dot [W] (net work per time).
        energy: Net actuator work, trapezoidal integral of f . d_dot dt [J] (NaN without t).
    """

    max_abs_force: np.ndarray
    rms_force: np.ndarray
    peak_power: np.ndarray
    peak_total_power: float
    mean_power: float
    energy: float

    def as_dict(self) -> dict[str, object]:
        """SI values with units in the key names, JSON-ready."""
        return {
            "max_abs_force_N": self.max_abs_force.tolist(),
            "rms_force_N": self.rms_force.tolist(),
            "peak_power_W": self.peak_power.tolist(),
            "peak_total_power_W": self.peak_total_power,
            "mean_power_W": self.mean_power,
            "energy_J": self.energy,
        }


def envelope(result: InverseDynamicsResult, t: np.ndarray | None = None) -> Envelope:
    """Max |f|, RMS f and peak power of an inverse-dynamics result (optionally its work)."""
    f, v = result.force, result.d_dot
    p = f * v
    total = p.sum(axis=1)
    energy = float("nan")
    if t is not None:
        tt = np.asarray(t, dtype=float)
        energy = float(np.sum(0.5 * (total[1:] + total[:-1]) * np.diff(tt)))
    return Envelope(
        max_abs_force=np.max(np.abs(f), axis=0),
        rms_force=np.sqrt(np.mean(f**2, axis=0)),
        peak_power=np.max(np.abs(p), axis=0),
        peak_total_power=float(np.max(np.abs(total))),
        mean_power=float(np.mean(total)),
        energy=energy,
    )
