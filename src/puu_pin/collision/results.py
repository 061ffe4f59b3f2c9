"""Results of the collision queries: signed distances and colliding pairs at N poses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Distances:
    """Signed minimum distances of the scene pairs at N poses.

    Attributes:
        pairs: Pair names ``"a-b"`` (columns).
        distance: (N, P) signed distances [m]; negative = overlapping; NaN where the pose could
            not be assembled.
        exact: (N, P) False where the value is only a broad-phase lower bound above the
            clearance (never for :func:`distances`).
        valid: (N,) True where the pose was assembled.
    """

    pairs: tuple[str, ...]
    distance: np.ndarray
    exact: np.ndarray
    valid: np.ndarray

    def __getitem__(self, pair: str) -> np.ndarray:
        if pair not in self.pairs:
            raise KeyError(f"no pair {pair!r}; pairs are: {', '.join(self.pairs)}")
        return self.distance[:, self.pairs.index(pair)]

    def minimum(self) -> tuple[np.ndarray, np.ndarray]:
        """Smallest distance (N,) over the pairs and its column (N,) (-1 for invalid poses)."""
        safe = np.where(np.isnan(self.distance), np.inf, self.distance)
        col = np.argmin(safe, axis=1) if safe.shape[1] else np.zeros(safe.shape[0], dtype=int)
        value = safe[np.arange(safe.shape[0]), col] if safe.shape[1] else np.full(safe.shape[0], np.inf)
        return np.where(self.valid, value, np.nan), np.where(self.valid, col, -1)


@dataclass
class Collisions:
    """Colliding pairs at N poses.

    Attributes:
        pairs: Pair names ``"a-b"`` (columns of ``colliding``).
        colliding: (N, P) True where the pair is at or closer than the scene clearance.
        drilling: (N,) True where the drill bit is in the bone along the planned line (then the
            ``drill_bit-bone`` column is False).
        valid: (N,) True where the pose was assembled.
        distances: The distances the verdict came from.
    """

    pairs: tuple[str, ...]
    colliding: np.ndarray
    drilling: np.ndarray
    valid: np.ndarray
    distances: Distances

    def __getitem__(self, k: int) -> list[str]:
        """Names of the pairs colliding at pose k."""
        return [self.pairs[j] for j in np.flatnonzero(self.colliding[k])]

    def __len__(self) -> int:
        return self.colliding.shape[0]

    @property
    def any(self) -> np.ndarray:
        """(N,) True where at least one pair collides."""
        return self.colliding.any(axis=1)

    @property
    def first(self) -> np.ndarray:
        """(N,) column of the first colliding pair (bone pairs come first), -1 for none."""
        hit = self.colliding.any(axis=1)
        return np.where(hit, np.argmax(self.colliding, axis=1), -1)


__all__ = ["Collisions", "Distances"]
