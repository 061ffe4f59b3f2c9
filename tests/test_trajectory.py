import numpy as np
import pytest

import puu_pin
from puu_pin.dynamics.trajectory import PHASES, Feed, Trajectory, drilling_feed, minimum_jerk, quintic


def test_quintic_meets_its_boundary_conditions():
    rng = np.random.default_rng(0)
    for _ in range(5):
        T = rng.uniform(0.1, 3.0)
        b = rng.normal(size=(6, 3))
        pos, vel, acc = quintic(np.array([0.0, T]), T, *b)
        assert np.allclose(pos, [b[0], b[3]], atol=1e-12)
        assert np.allclose(vel, [b[1], b[4]], atol=1e-11)
        assert np.allclose(acc, [b[2], b[5]], atol=1e-10)


def test_minimum_jerk_derivatives_and_peak_speed():
    start, goal = np.array([0.1, -0.2, 0.06]), np.array([-0.1, 0.3, 0.05])
    h = 1e-6
    t = np.array([0.2, 0.5, 0.8])
    traj = minimum_jerk(start, goal, 1.0, t=np.stack([t - h, t, t + h], -1).ravel())
    p = traj.coords.reshape(3, 3, 3)
    v = traj.coords_dot.reshape(3, 3, 3)
    assert np.allclose((p[:, 2] - p[:, 0]) / (2 * h), v[:, 1], rtol=1e-7, atol=1e-9)
    assert np.allclose(
        (v[:, 2] - v[:, 0]) / (2 * h), traj.coords_ddot.reshape(3, 3, 3)[:, 1], rtol=1e-6, atol=1e-7
    )
    # Peak speed of a minimum-jerk motion is 15/8 of the mean speed, at mid-time.
    assert np.allclose(v[1, 1], 1.875 * (goal - start), rtol=1e-12)
    grid = minimum_jerk(start, goal, 0.5, rate=100)
    assert len(grid) == 51 and grid.t[-1] == pytest.approx(0.5)
    assert np.allclose(grid.coords[[0, -1]], [start, goal], atol=1e-15)


def test_drilling_feed_phases_and_continuity(robot):
    design = robot.design
    plan = Feed()
    traj = drilling_feed(design, plan)
    assert len(traj) == 2001 and traj.duration == pytest.approx(2.0)
    drill = traj.in_phase("drill")
    assert np.allclose(traj.coords_dot[drill, 2], -plan.feed_rate, atol=1e-15)
    assert np.allclose(traj.coords_ddot[drill], 0.0)
    assert np.allclose(traj.coords[:, :2], 0.0) and np.allclose(traj.coords_dot[:, :2], 0.0)
    z0 = design.home_height
    assert traj.coords[0, 2] == pytest.approx(z0) and traj.coords[-1, 2] == pytest.approx(z0)
    assert traj.meta["entry_tip_m"][2] == pytest.approx(z0 - plan.approach - design.drill_offset)
    # Position, velocity and acceleration are continuous at both phase changes.
    eps = 1e-9
    for tc in (traj.meta["drill_start_s"], traj.meta["drill_end_s"]):
        s = drilling_feed(design, plan, t=np.array([tc - eps, tc + eps]))
        assert abs(s.coords[1, 2] - s.coords[0, 2]) < 1e-11
        assert abs(s.coords_dot[1, 2] - s.coords_dot[0, 2]) < 1e-8
        assert abs(s.coords_ddot[1, 2] - s.coords_ddot[0, 2]) < 1e-5
    assert set(np.unique(traj.phase)) <= set(range(len(PHASES)))


def test_drilling_feed_rejects_a_tilted_2r1t_axis_and_bad_plans():
    with pytest.raises(ValueError, match="tilted"):
        drilling_feed(puu_pin.Design(), Feed(hold=(0.1, 0.0)))
    with pytest.raises(ValueError, match="feed_rate"):
        drilling_feed(puu_pin.Design(), Feed(feed_rate=0.0))
    traj = drilling_feed(puu_pin.Design(mobility="3T"), Feed(hold=(0.005, -0.004)))
    assert np.allclose(traj.coords[:, :2], [0.005, -0.004])
    assert np.allclose(traj.meta["entry_tip_m"][:2], [0.005, -0.004])


def test_trajectory_validates_its_arrays():
    t = np.linspace(0, 1, 5)
    ok = np.zeros((5, 3))
    with pytest.raises(ValueError, match="shape"):
        Trajectory(t, np.zeros((4, 3)), ok, ok, ("alpha", "beta", "z"), np.zeros(5, int))
    bad = ok.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="sample 3"):
        Trajectory(t, ok, bad, ok, ("alpha", "beta", "z"), np.zeros(5, int))
    with pytest.raises(ValueError, match="increasing"):
        Trajectory(t[::-1], ok, ok, ok, ("alpha", "beta", "z"), np.zeros(5, int))
    traj = Trajectory(t, ok, ok, ok, ("alpha", "beta", "z"), np.zeros(5, int))
    assert len(traj[1:3]) == 2
