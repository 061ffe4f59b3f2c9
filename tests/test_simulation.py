import numpy as np
import pytest

from puu_pin import dynamics as dy
from puu_pin.dynamics import simulation as sim
from puu_pin.dynamics.trajectory import drilling_feed, minimum_jerk


def test_computed_torque_tracks_the_drilling_feed_with_closed_loops(robot_2r1t):
    traj = drilling_feed(robot_2r1t.design)  # 2 s at 1 kHz
    wrench = np.zeros((len(traj), 6))
    wrench[traj.in_phase("drill"), 2] = 30.0  # thrust of the bone on the tool, up
    ctl = sim.ComputedTorque(robot_2r1t.mechanism, traj, kp=2500.0, kd=100.0, tool_wrench=wrench)
    offset = np.array([1e-3, 0.0, -1e-3])
    res = sim.simulate(
        robot_2r1t.mechanism, traj.t, ctl.reference.d[0] + offset, ctl.reference.d_dot[0], ctl, ctl.wrench
    )
    assert res.closure_error.max() < 1e-8
    error = np.abs(res.d - ctl.reference.d)
    # Critically damped error dynamics, omega = 50 rad/s: e(t) = e0 (1 + omega t) exp(-omega t).
    for k in (20, 50, 100):
        t = traj.t[k]
        expected = 1e-3 * (1 + 50 * t) * np.exp(-50 * t)
        assert error[k, 0] == pytest.approx(expected, rel=0.05)
    assert error[500:].max() < 5e-6  # the zero-order hold of the forces is all that is left


def test_constant_force_conserves_the_generalized_energy(robot):
    # With f constant, K + V - f . d is a first integral of the closed-loop dynamics.
    d0 = np.array([0.004, -0.003, 0.002])
    f = robot.inverse_dynamics(d0, np.zeros(3), np.zeros(3)) * np.array([1.003, 0.997, 1.0])
    t = np.linspace(0.0, 0.15, 151)  # short: the 3T platform is unstable under constant forces
    res = sim.simulate(robot, t, d0, np.array([0.005, -0.005, 0.0]), f)  # a Robot works too
    kinetic, potential = dy.energies(robot.mechanism, res.q, res.q_dot)
    energy = kinetic + potential - res.d @ f
    motion = np.ptp(kinetic) + np.ptp(potential)
    assert motion > 5e-5  # it does move
    assert np.ptp(energy) < 1e-8 * motion
    assert res.closure_error.max() < 1e-10


def test_forward_reproduces_the_inverse_dynamics_accelerations(robot_2r1t):
    z0 = robot_2r1t.design.home_height
    traj = minimum_jerk([0, 0, z0], [0.2, -0.15, z0 - 0.01], 0.5, rate=1000)
    ref = dy.inverse_dynamics_pose(robot_2r1t.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot)
    stepper = sim._Stepper(robot_2r1t.mechanism, 0.0, 0.0)
    for k in (0, 123, 250, 400):
        a = stepper.acceleration(ref.q[k], ref.q_dot[k], ref.force[k], None)
        assert np.max(np.abs(a - ref.q_ddot[k])) < 1e-9 * max(1.0, np.max(np.abs(ref.q_ddot[k])))


def test_baumgarte_gains_are_applied(robot_2r1t):
    z0 = robot_2r1t.design.home_height
    traj = minimum_jerk([0, 0, z0], [0.35, -0.3, z0 - 0.03], 0.4, rate=1000)
    ref = dy.inverse_dynamics_pose(robot_2r1t.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot)
    run = lambda kp, kd: sim.simulate(  # noqa: E731
        robot_2r1t.mechanism, traj.t, ref.d[0], ref.d_dot[0], ref.force, kp=kp, kd=kd, method="euler"
    ).closure_error.max()
    free, corrected = run(0.0, 0.0), run(1e4, 200.0)
    assert free > 1e-5  # semi-implicit Euler drifts off the closure
    assert corrected < 0.3 * free


def test_bad_input(robot_2r1t):
    mech = robot_2r1t.mechanism
    t = np.linspace(0, 0.01, 11)
    with pytest.raises(ValueError, match="method"):
        sim.simulate(mech, t, np.zeros(3), np.zeros(3), np.zeros(3), method="midpoint")
    with pytest.raises(ValueError, match="increasing"):
        sim.simulate(mech, t[::-1], np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match="force"):
        sim.simulate(mech, t, np.zeros(3), np.zeros(3), np.zeros((5, 3)))
    bad = np.zeros((11, 6))
    bad[4, 0] = np.inf
    with pytest.raises(ValueError, match="sample 4"):
        sim.simulate(mech, t, np.zeros(3), np.zeros(3), np.zeros(3), tool_wrench=bad)
