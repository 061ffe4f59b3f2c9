import numpy as np
import pytest
import trimesh

from puu_pin.drilling import line_from_ct, line_from_mesh
from puu_pin.exceptions import InvalidValueError


class SlabVolume:
    """A fake CT: 1800 HU for 2 < z' < 5 mm and 14 < z' < 17 mm, 400 HU between, 0 elsewhere."""

    def __init__(self):
        self.calls = 0

    def sample(self, points):
        self.calls += 1
        z = -np.asarray(points)[:, 2] * 1e3  # depth below the image origin [mm]
        hu = np.zeros(len(z))
        hu[(z > 2) & (z < 5)] = 1800.0
        hu[(z > 14) & (z < 17)] = 1800.0
        hu[(z >= 5) & (z <= 14)] = 400.0
        return hu


def test_ct_line_finds_the_cortices_through_the_registration():
    reg = np.eye(4)
    reg[:3, 3] = [0.01, -0.02, 0.03]  # image -> robot: a translation
    entry = np.array([0.01, -0.02, 0.03])
    target = entry + np.array([0, 0, -0.020])
    line = line_from_ct(SlabVolume(), entry, target, step=0.1e-3, registration=reg)
    segs = line.segments()
    assert len(segs) == 1  # 400 HU is bone (above the 200 HU threshold)
    assert segs[0][0] == pytest.approx(2e-3, abs=0.1e-3)
    assert line.far_exit == pytest.approx(17e-3, abs=0.1e-3)
    thrust, _ = line.layer_forces(2e-3, 1000, 3.2e-3)
    mid = 0.5 * (line.edges[1:] + line.edges[:-1])
    inner = (mid > 6e-3) & (mid < 13e-3)
    outer = (mid > 3e-3) & (mid < 4e-3)
    assert np.allclose(thrust[inner], thrust[outer][0] * (400 / 1800) ** 2)
    # a threshold above the inner density splits the line into two cortices
    from puu_pin.process import DensityRelation

    two = line_from_ct(SlabVolume(), entry, target, 0.1e-3, reg, DensityRelation(bone_threshold_hu=500))
    assert len(two.segments()) == 2
    assert two.far_entry == pytest.approx(14e-3, abs=0.1e-3)


def test_ct_line_rejects_a_broken_scan():
    class Broken:
        def sample(self, points):
            return np.full(len(points), np.nan)

    with pytest.raises(InvalidValueError, match="inside the scan"):
        line_from_ct(Broken(), [0, 0, 0], [0, 0, -0.01])

    class Hot(SlabVolume):
        def sample(self, points):
            return np.full(len(points), 9000.0)

    with pytest.raises(InvalidValueError, match="hu"):
        line_from_ct(Hot(), [0, 0, 0], [0, 0, -0.01])
    with pytest.raises(InvalidValueError, match="registration"):
        line_from_ct(SlabVolume(), [0, 0, 0], [0, 0, -0.01], registration=np.eye(3))


def test_mesh_line_splits_a_solid_tube_into_two_cortices():
    mesh = trimesh.creation.cylinder(radius=0.010, height=0.1, sections=64)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # axis along y
    entry, target = [0.0, 0.0, 0.010], [0.0, 0.0, -0.010]
    line = line_from_mesh(mesh, entry, target, cortical_thickness=2e-3)
    segs = line.segments()
    assert len(segs) == 2
    assert segs[0][0] == pytest.approx(0.0, abs=1e-9)
    assert segs[0][1] == pytest.approx(2e-3, abs=1e-9)
    assert segs[1] == pytest.approx((18e-3, 20e-3), abs=1e-9)
    assert line.far_exit == pytest.approx(0.020, abs=1e-9)
    filled = line_from_mesh(mesh, entry, target, 2e-3, inner="cancellous")
    assert len(filled.segments()) == 1
    with pytest.raises(InvalidValueError, match="crosses"):
        line_from_mesh(mesh, [0.5, 0, 0.01], [0.5, 0, -0.01])
    with pytest.raises(InvalidValueError, match="inner"):
        line_from_mesh(mesh, entry, target, inner="wood")


def test_engagement_ramps_over_the_point():
    mesh = trimesh.creation.box(extents=[0.02, 0.02, 0.004])  # a 4 mm plate, z in [-2, 2] mm
    line = line_from_mesh(mesh, [0, 0, 0.002], [0, 0, -0.002], cortical_thickness=0.01)
    values = np.where(line.in_bone(), 1.0, 0.0)
    s = np.array([-1e-3, 0.0, 0.5e-3, 1e-3, 3e-3, 4e-3, 4.5e-3, 5e-3, 6e-3])
    got = line.engaged(s, values, 1e-3)
    assert np.allclose(got, [0, 0, 0.5, 1, 1, 1, 0.5, 0, 0], atol=1e-9)


def test_simulate_process_matches_engaged():
    # the loop's scalar overlap (drilling.loop.engagement) equals BoneLine.engaged's integral
    from puu_pin.drilling.line import BoneLine
    from puu_pin.drilling.loop import engagement

    line = BoneLine(
        np.zeros(3),
        np.array([0, 0, -1.0]),
        0.004,
        np.array([-0.01, 0, 0.001, 0.003, 0.004, 0.014]),
        (None, "human_cortical", "cancellous", "human_cortical", None),
    )
    f, q = line.layer_forces(2e-3, 1000, 3.2e-3)
    b = np.full(f.size, 0.7)
    process = engagement(line.edges, 1e-3, 2e-3, f, q, b, b)
    s = np.linspace(-0.002, 0.006, 81)
    for values, out in ((f, 0), (q, 1)):
        ref = line.engaged(s, values, 1e-3)
        got = [process(sk, 2e-3)[out] for sk in s]  # at the commanded feed: (v / feed) ** b = 1
        assert got == pytest.approx(ref, abs=1e-9 * values.max())
    # at half the feed every layer's force scales by 0.5 ** b; a tip that stops cuts nothing
    assert process(2e-3, 1e-3)[0] == pytest.approx(0.5**0.7 * line.engaged(2e-3, f, 1e-3), rel=1e-12)
    assert process(2e-3, 0.0) == (0.0, 0.0) and process(2e-3, -1e-3) == (0.0, 0.0)


def test_a_blurred_far_edge_puts_the_surface_at_half_strength():
    class Blurred:
        def sample(self, points):
            z = -np.asarray(points)[:, 2] * 1e3
            # cortex 2..5 mm at 1800 HU, its far edge falling linearly to 0 HU between 5 and 6 mm
            return np.where(z < 2, 0.0, np.where(z <= 5, 1800.0, np.clip(1800.0 * (6 - z), 0.0, 1800.0)))

    line = line_from_ct(Blurred(), [0, 0, 0], [0, 0, -0.006], step=0.05e-3)
    # 200 HU bounds the stretch of bone (5.89 mm); the force (density^2) halves at 1800 / sqrt(2) HU
    assert line.segments()[-1][1] == pytest.approx(6e-3 - 200 / 1800 * 1e-3, abs=0.06e-3)
    assert line.far_exit == pytest.approx(6e-3 - 1e-3 / np.sqrt(2), abs=0.06e-3)
