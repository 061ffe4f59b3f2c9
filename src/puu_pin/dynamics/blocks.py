"""The batched inverse dynamics in blocks of samples, with the errors of one batch.

A long trajectory goes through the passes :data:`BLOCK` samples at a time. The temporaries of a
block (a few MB) come back from the allocator's free memory block after block, where those of
10 000 samples at once (about 27 MB of fresh pages a call) cost the kernel's page faults, about
2 us a sample (issue 22, fifth round; docs/performance.md).

The checks stay those of one batch over all the samples: every configuration's closure first,
then every sample's Type II condition, then what the task rows can fail (a singular task map).
A block that fails a later check first has the closures (and, for a task-map failure, the Type
II conditions) of the blocks after it checked, so the error raised, and the sample it names,
are the ones a single batch raises.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numpy as np

from puu_pin.dynamics.solver import SolverCache, check_closed, kinematic_pass, passive_inverse
from puu_pin.exceptions import KinematicsError, SingularPoseError

BLOCK = 512
"""Samples a block. On the 10 000-sample drilling feed (``resource.getrusage``'s minor faults a
call, process time): one batch 6 747 faults; blocks of 2048 about 5 300, of 1024 2 300-2 700,
of 512 300-1 300, and 512 as fast as 1024 or faster (17.6-18.1 us a sample against 17.9-20.3);
of 256 almost none, but 19-21 us (the numpy calls of a block cost more than the faults save)."""

T = TypeVar("T")


def closed_blocks(
    ws: SolverCache,
    Q: np.ndarray,
    platform: bool,
    tool: bool,
    max_condition: float,
    work: Callable[[slice, dict, tuple[np.ndarray, np.ndarray]], T],
) -> list[T]:
    """``work(rows, kin, (Jc_p^-1, condition))`` for each block of closed configurations, in order.

    ``kin`` is :func:`~puu_pin.dynamics.solver.kinematic_pass` of ``Q[rows]``; its closure is
    checked and its passive inverse taken (:func:`~puu_pin.dynamics.solver.passive_inverse`)
    before ``work`` runs, the sample indices in the errors counted from the first of ``Q``.

    Raises:
        KinematicsError: The first configuration that does not close.
        SingularPoseError: The first Type II sample, when every configuration closes; what
            ``work`` raises (a singular task map), when every sample passes both checks.
    """
    out = []
    n = Q.shape[0]
    for start in range(0, n, BLOCK):
        rows = slice(start, min(start + BLOCK, n))
        kin = kinematic_pass(ws, Q[rows], platform=platform, tool=tool)
        check_closed(kin["residual"], start)
        try:
            passive = passive_inverse(ws, kin["Jc"], max_condition, start)
        except SingularPoseError:
            _raise_earlier(ws, Q, rows.stop, max_condition, type_two=False)
            raise
        try:
            out.append(work(rows, kin, passive))
        except SingularPoseError:
            _raise_earlier(ws, Q, rows.stop, max_condition, type_two=True)
            raise
    return out


def _raise_earlier(ws: SolverCache, Q: np.ndarray, start: int, max_condition: float, type_two: bool) -> None:
    """Raise what one batch would have raised first among the samples from ``start`` on, if anything.

    Their closures (KinematicsError), then with ``type_two`` their Type II conditions.
    """
    blocks = range(start, Q.shape[0], BLOCK)
    try:
        for s in blocks:
            check_closed(kinematic_pass(ws, Q[s : s + BLOCK], platform=False, tool=False)["residual"], s)
        if type_two:
            for s in blocks:
                passive_inverse(
                    ws, kinematic_pass(ws, Q[s : s + BLOCK], False, False)["Jc"], max_condition, s
                )
    except (KinematicsError, SingularPoseError) as earlier:
        raise earlier from None
