"""Platform poses: the full (x, y, z, alpha, beta, gamma) of O' in the world frame.

Orientation R = Rx(alpha) @ Ry(beta) @ Rz(gamma) (CONVENTIONS.md). Arrays share one shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

POSE_FIELDS = ("x", "y", "z", "alpha", "beta", "gamma")


@dataclass(frozen=True)
class Pose:
    """Full platform poses, possibly batched.

    Attributes:
        x: Position of O' along world x [m].
        y: Position of O' along world y [m].
        z: Position of O' along world z [m].
        alpha: Rotation about x [rad].
        beta: Rotation about y [rad].
        gamma: Rotation about z [rad].
        mask: Boolean array, True where the pose is valid (batch calls with NaN rows).
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    mask: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        return np.shape(self.z)

    def __len__(self) -> int:
        return int(np.size(self.z)) if np.ndim(self.z) else 1

    def __getitem__(self, index) -> Pose:
        mask = None if self.mask is None else np.asarray(self.mask)[index]
        return Pose(*(np.asarray(getattr(self, f))[index] for f in POSE_FIELDS), mask=mask)

    def as_array(self) -> np.ndarray:
        """Stacked (..., 6) array in the order x, y, z, alpha, beta, gamma."""
        return np.stack([np.asarray(getattr(self, f), dtype=float) for f in POSE_FIELDS], axis=-1)

    @classmethod
    def from_array(cls, array: np.ndarray, mask: np.ndarray | None = None) -> Pose:
        """Build from a (..., 6) array in the order x, y, z, alpha, beta, gamma."""
        a = np.asarray(array, dtype=float)
        return cls(*(a[..., k] for k in range(6)), mask=mask)

    def coordinates(self, names: tuple[str, str, str]) -> np.ndarray:
        """The independent coordinates ``names`` stacked as (..., 3)."""
        return np.stack([np.asarray(getattr(self, n), dtype=float) for n in names], axis=-1)

    def rotation(self) -> np.ndarray:
        """Rotation matrices (..., 3, 3) of the platform in the world frame."""
        return rotation_xyz(self.alpha, self.beta, self.gamma)

    def se3(self) -> pin.SE3 | list[pin.SE3]:
        """The placement of ``platform`` as a ``pin.SE3`` (a list for a batch)."""
        rotations = self.rotation()
        positions = np.stack([np.asarray(self.x), np.asarray(self.y), np.asarray(self.z)], axis=-1)
        if rotations.ndim == 2:
            return pin.SE3(rotations, positions)
        return [
            pin.SE3(R, p) for R, p in zip(rotations.reshape(-1, 3, 3), positions.reshape(-1, 3), strict=True)
        ]


def rotation_xyz(alpha, beta, gamma) -> np.ndarray:
    """Rx(alpha) @ Ry(beta) @ Rz(gamma) as (..., 3, 3) arrays."""
    a, b, g = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (alpha, beta, gamma)))
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    out = np.empty((*a.shape, 3, 3))
    out[..., 0, 0] = cb * cg
    out[..., 0, 1] = -cb * sg
    out[..., 0, 2] = sb
    out[..., 1, 0] = ca * sg + sa * sb * cg
    out[..., 1, 1] = ca * cg - sa * sb * sg
    out[..., 1, 2] = -sa * cb
    out[..., 2, 0] = sa * sg - ca * sb * cg
    out[..., 2, 1] = sa * cg + ca * sb * sg
    out[..., 2, 2] = ca * cb
    return out


def angles_xyz(rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of :func:`rotation_xyz` on the branch |beta| <= pi/2."""
    R = np.asarray(rotation, dtype=float)
    beta = np.arcsin(np.clip(R[..., 0, 2], -1.0, 1.0))
    alpha = np.arctan2(-R[..., 1, 2], R[..., 2, 2])
    gamma = np.arctan2(-R[..., 0, 1], R[..., 0, 0])
    return alpha, beta, gamma
