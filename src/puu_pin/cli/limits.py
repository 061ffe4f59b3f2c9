"""Size limits of the ``puu-pin`` commands: estimate a run's memory and time, refuse it above a limit.

A grid of poses or a bone mesh can be made arbitrarily large by one typo (``--grid 400,400,200``
is 32 million poses). :func:`check_poses` and :func:`check_faces` estimate the memory and time
first, from figures measured on this project's 2-core VM, and refuse a run above the limit with
one line naming the option, the estimate and ``--force``; with ``--force`` the run goes ahead
(the progress bar shows it).
"""

from __future__ import annotations

import argparse

MAX_FACES = 300_000
"""Most triangles of a bone mesh's scene without ``--force`` (a file above it is simplified first)."""
SECONDS_PER_100K_FACES = 2.5
"""Time to load a mesh and build its scene, per 100 000 triangles [s] (1 310 720: 32 s, measured)."""
GB_PER_100K_FACES = 0.17
"""Peak memory of that, per 100 000 triangles [GB] (1 310 720: 2.2 GB)."""


def add_force_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--force`` (once per parser: several groups may ask for it)."""
    if "--force" not in parser._option_string_actions:
        parser.add_argument(
            "--force", action="store_true", help="run even above the size limits (large grids or meshes)"
        )


def check_poses(count: int, option: str, force: bool) -> None:
    """Refuse ``count`` poses above :data:`puu_pin.analysis.MAX_POSES` unless ``force``, with the estimate.

    Raises:
        SizeLimitError: Naming the option, the count, the memory and time estimates and ``--force``.
    """
    # One copy of the pose limit and its estimate, the library's (puu_pin.analysis.workspace
    # refuses the same grids, with force=True as its override); imported here, not at the top,
    # because puu_pin.analysis loads trimesh and coal, which `puu-pin --help` must not wait for.
    from puu_pin.analysis import check_pose_count

    check_pose_count(count, option, force, override="--force")


def check_faces(count: int, name: str, force: bool, exact: bool = False) -> None:
    """Refuse a bone mesh of ``count`` triangles above :data:`MAX_FACES` unless ``force``.

    Args:
        count: Triangles of the mesh the scene is built from (after any simplification).
        name: The file, as given.
        force: Lift the limit.
        exact: The file's mesh was kept as it is (``--bone-exact``), not simplified.

    Raises:
        ValueError: Naming the file, the count, the estimate and the remedies.
    """
    if count <= MAX_FACES or force:
        return
    remedy = (
        "drop --bone-exact to simplify the mesh within 0.01 mm"
        if exact
        else "it is this large even simplified within 0.01 mm: simplify the mesh further"
    )
    raise ValueError(
        f"--bone {name!r}: {count:,} triangles, more than the {MAX_FACES:,} a scene is built from "
        f"without --force (building its scene takes about {count / 1e5 * SECONDS_PER_100K_FACES:.0f} s "
        f"and {count / 1e5 * GB_PER_100K_FACES:.1f} GB); {remedy}, or add --force"
    )
