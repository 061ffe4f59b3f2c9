"""The pose budget of a workspace run: its memory and time estimated first, refused above a limit.

One typo makes a grid of poses arbitrarily large (``grid=(400, 400, 200)`` is 32 million poses,
about 2.7 GB). :func:`check_pose_count` estimates the run from figures measured on this
project's 2-core VM and refuses it above :data:`MAX_POSES` with a
:class:`~puu_pin.exceptions.SizeLimitError` naming the grid, the count, the estimate and the
override (``force=True`` in the library, ``--force`` on the command line). Every caller uses
this one copy: :func:`puu_pin.analysis.workspace`, the sweep's ``Options`` and the CLI.
"""

from __future__ import annotations

from puu_pin.exceptions import SizeLimitError

MAX_POSES = 4_000_000
"""Most poses of a workspace grid or sample without the override (about 0.34 GB, 20 s)."""

BYTES_PER_POSE = 84.0
"""Memory per pose of a workspace run [bytes]: 60 kept in the result (measured) + 24 of coordinates."""

POSES_PER_SECOND = 2.0e5
"""Workspace poses classified per second, with collisions (measured: 520 k poses in 2.4 s)."""


def pose_estimate(count: int) -> tuple[float, float]:
    """Estimated peak memory [GB] and time [s] of a workspace run of ``count`` poses."""
    return count * BYTES_PER_POSE / 1e9, count / POSES_PER_SECOND


def over_pose_limit(count: int) -> bool:
    """Whether ``count`` poses are above :data:`MAX_POSES` (then only an override runs them)."""
    return count > MAX_POSES


def check_pose_count(count: int, subject: str, force: bool, override: str = "force=True") -> None:
    """Refuse ``count`` poses above :data:`MAX_POSES` unless ``force``, with the estimate.

    Args:
        count: Poses of the run (a grid's product, or a sample's size).
        subject: What the message names, e.g. ``"grid (400, 400, 200)"`` or ``"--grid"``.
        force: Lift the limit.
        override: How the caller's user lifts it (``"force=True"``, ``"--force"``).

    Raises:
        SizeLimitError: Naming ``subject``, the count, the memory and time estimates and
            ``override``.
    """
    if not over_pose_limit(count) or force:
        return
    gigabytes, seconds = pose_estimate(count)
    raise SizeLimitError(
        subject, count, "poses", MAX_POSES, gigabytes, seconds, override, "use a coarser grid"
    )


__all__ = [
    "BYTES_PER_POSE",
    "MAX_POSES",
    "POSES_PER_SECOND",
    "check_pose_count",
    "over_pose_limit",
    "pose_estimate",
]
