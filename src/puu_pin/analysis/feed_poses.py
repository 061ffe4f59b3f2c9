"""The IK and conditioning of a drilling plan's feed, computed once a feed.

A plan tries many base placements (yaws, heights; its direction map 600, of which 88 reach the
IK) whose feeds, in the base frame, are few (3 in the study's map): the poses (alpha = beta = 0,
the feed's heights) depend on the base height and the hole's depth alone, not on the yaw or the
direction. Their IK and 1/kappa are kept for the last :data:`FEED_CACHE_SIZE` feeds.
"""

from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np

from puu_pin.analysis.conditioning import condition_number
from puu_pin.design import Design
from puu_pin.kinematics import inverse as ik
from puu_pin.kinematics import velocity_maps

FEED_CACHE_SIZE = 16
"""Feeds whose IK and conditioning :func:`feed_poses` keeps (least recent out)."""

_cache: OrderedDict[tuple, tuple[ik.IKResult, np.ndarray | None]] = OrderedDict()
_lock = threading.Lock()  # a sweep's threads may plan at once


def feed_poses(design: Design, coords: np.ndarray) -> tuple[ik.IKResult, np.ndarray | None]:
    """The IK of poses (N, 3) (the design's independent coordinates, SI) and their 1/kappa (N,).

    1/kappa is None unless every pose is reachable (a plan refuses the feed then). Both read the
    design and the coordinates only: the key is the design (by value) and the coordinates' shape
    and bytes. The arrays handed out are read-only (shared by every placement of the feed).
    """
    coords = np.array(coords, dtype=float, order="C")
    key = (design, coords.shape, coords.tobytes())
    with _lock:
        hit = _cache.get(key)
        if hit is not None:
            _cache.move_to_end(key)
            return hit
    sol = ik.solve(design, **{n: coords[:, k] for k, n in enumerate(design.coordinates)})
    inv_kappa = None
    if sol.ok.all():
        inv_kappa = 1.0 / condition_number(design, velocity_maps(design, coords, sol.d).J)
    for value in (*vars(sol).values(), inv_kappa):
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    with _lock:
        _cache[key] = (sol, inv_kappa)
        while len(_cache) > FEED_CACHE_SIZE:
            _cache.popitem(last=False)
    return sol, inv_kappa


__all__ = ["FEED_CACHE_SIZE", "feed_poses"]
