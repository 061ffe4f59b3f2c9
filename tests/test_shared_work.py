"""Work done once or only when needed, against the full computations they replace (issue: speed)."""

from __future__ import annotations

import numpy as np
import pytest

from puu_pin import Design


@pytest.fixture(scope="module")
def scene():
    from puu_pin.collision import build_scene, load_bone

    return build_scene(Design(), load_bone())


def _eager_slider_table(scene, step):
    """The reference: every entry computed up front, as the table was built before it went lazy."""
    import coal

    from puu_pin.collision.bone_model import coal_distance, distance_request
    from puu_pin.collision.sliders import slider_pose

    geometry, dims = scene.bone, scene.dims
    d = np.arange(-scene.design.stroke - step, scene.design.stroke + 1.5 * step, step)
    box = coal.Box(*(2 * dims.slider_half_extents))
    Rb, tb = geometry.bone.rotation, geometry.bone.translation
    table = np.empty((3, d.size))
    centres = np.empty((3, d.size, 3))
    for leg in range(3):
        for j, dj in enumerate(d):
            rot, pos = slider_pose(dims, leg, float(dj))
            centres[leg, j] = pos
            table[leg, j] = coal_distance(
                box, Rb.T @ rot, (pos - tb) @ Rb, geometry.bvh, distance_request(), coal.DistanceResult()
            )
    outside = table > 0.0
    values = table[outside]
    values[geometry.bone.contains(centres[outside])] *= -1.0
    table[outside] = values
    return float(d[0]), table


def test_lazy_slider_table_equals_the_full_table(scene):
    from puu_pin.collision.sliders import slider_table

    step = 0.002
    d0, reference = _eager_slider_table(scene, step)
    lazy = slider_table(scene.design, scene.dims, scene.bone, step=step)
    assert lazy.computed == 0 and lazy.d0 == d0
    rng = np.random.default_rng(5)
    stroke = scene.design.stroke
    for leg in range(3):
        d = rng.uniform(-stroke, stroke, 7)
        lower, upper = lazy.bounds(leg, d)
        # The bounds the full table gives, by its own arithmetic.
        pos = (d - d0) / step
        j = np.rint(pos).astype(np.int64)
        slack = np.abs(pos - j) * step + 1e-12
        np.testing.assert_array_equal(lower, reference[leg, j] - slack)
        np.testing.assert_array_equal(upper, reference[leg, j] + slack)
    assert 0 < lazy.computed <= 21 < reference.size  # only the entries read were computed
    outside = lazy.bounds(0, np.array([-1.0, 1.0]))  # off the table: no bound, nothing computed
    assert np.all(outside[0] == -np.inf) and np.all(outside[1] == np.inf)
    np.testing.assert_array_equal(lazy.distance, reference)  # the rest on demand, the same values
    assert lazy.computed == reference.size
