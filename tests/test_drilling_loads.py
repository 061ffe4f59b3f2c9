import math

import numpy as np
import pytest

from puu_pin import Design
from puu_pin import dynamics as dy
from puu_pin.dynamics import loads as dl
from puu_pin.dynamics.trajectory import Feed, drilling_feed, minimum_jerk


def test_wrench_phases_direction_and_ramp(robot):
    design = robot.design
    plan = Feed()
    traj = drilling_feed(design, plan)
    load = dl.DrillingLoad(thrust=25.0, torque=0.04)
    tool = dl.along(design, traj, load)
    k = tool.axis
    assert np.allclose(k, [0, 0, -1], atol=1e-15)
    # Zero before the entry and while backing out.
    assert np.all(tool.wrench[traj.in_phase("approach")] == 0.0)
    backing = traj.in_phase("retract") & (tool.tip_speed < 0)
    assert backing.sum() > 100 and np.all(tool.wrench[backing] == 0.0)
    # The depth reached is the plan's.
    drill = traj.in_phase("drill")
    assert tool.depth[drill].max() == pytest.approx(plan.depth - plan.feed_rate / 1000, abs=1e-12)
    engaged = tool.depth >= load.engagement(design)
    full = drill & engaged
    assert full.sum() > 500
    assert np.allclose(tool.wrench[full], [0, 0, 25.0, 0, 0, 0.04], atol=1e-12)  # up, against the feed
    ramp = drill & (tool.depth > 0) & ~engaged
    assert ramp.any()
    frac = tool.depth[ramp] / load.engagement(design)
    assert np.allclose(tool.wrench[ramp, 2], 25.0 * frac, rtol=1e-12)
    assert load.engagement(design) == pytest.approx(design.bit_radius / math.tan(math.radians(59)))


def test_thrust_and_torque_map_to_actuators_by_virtual_power(robot_2r1t):
    # At alpha = beta = 0 a common slider motion is a pure z translation, so by virtual power
    # the thrust changes the sum of the actuator forces by -thrust; the torque about the
    # vertical axis is carried by the structure (the platform cannot turn about z there).
    design = robot_2r1t.design
    traj = drilling_feed(design)
    tool = dl.along(design, traj, dl.DrillingLoad(thrust=30.0, torque=0.05))
    loaded = dy.inverse_dynamics_pose(
        robot_2r1t.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, tool.wrench
    )
    free = dy.inverse_dynamics_pose(robot_2r1t.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot)
    delta = loaded.force - free.force
    assert np.allclose(delta.sum(axis=1), -tool.wrench[:, 2], rtol=0, atol=1e-10)
    only_torque = np.zeros_like(tool.wrench)
    only_torque[:, 5] = tool.wrench[:, 5]
    torque = dy.inverse_dynamics_pose(
        robot_2r1t.mechanism, traj.coords, traj.coords_dot, traj.coords_ddot, only_torque
    )
    assert np.max(np.abs(torque.force - free.force)) < 1e-10
    # ... but it loads the closures.
    assert np.max(np.abs(torque.closure_wrench - free.closure_wrench)) > 1e-3


def test_spin_reverses_the_torque_and_validation():
    design = Design()
    w = dl.DrillingLoad.constant(spin=-1).wrench(design, [1.0], [True], [0.0, 0.0, -1.0])
    assert w[0, 5] == pytest.approx(-dl.CONSTANT_TORQUE)
    with pytest.raises(ValueError, match="thrust"):
        dl.DrillingLoad(thrust=-1.0, torque=0.0)
    with pytest.raises(ValueError, match="spin"):
        dl.DrillingLoad.constant(spin=0)
    with pytest.raises(TypeError):  # no silent constant: magnitudes are given, or come from default()
        dl.DrillingLoad()
    with pytest.raises(ValueError, match="entry"):
        dl.along(design, minimum_jerk([0, 0, 0.06], [0, 0, 0.05], 1.0, rate=10))


def test_the_default_load_is_the_process_model_at_the_feed_in_use():
    from puu_pin.process import DEFAULT_BONE, DEFAULT_SPEED_RPM, forces

    design = Design()
    diameter = 2 * design.bit_radius
    for rate in (None, 1e-3, 5e-3):
        load = dl.DrillingLoad.default(design, rate)
        feed = Feed().feed_rate if rate is None else rate
        thrust, torque = forces(feed, DEFAULT_SPEED_RPM, diameter, DEFAULT_BONE)
        assert (load.thrust, load.torque) == (pytest.approx(float(thrust)), pytest.approx(float(torque)))
        assert load.conditions == dl.CuttingConditions(DEFAULT_BONE, feed, DEFAULT_SPEED_RPM, diameter)
        assert "process model" in load.source and "macavelia2012" in load.source
    assert DEFAULT_BONE == "human_cortical" and DEFAULT_SPEED_RPM == 1000.0
    # the design's own bit: a thicker drill pushes harder
    assert dl.DrillingLoad.default(Design(bit_radius=2.5e-3)).thrust > dl.DrillingLoad.default(design).thrust
    # without a load, along() takes the trajectory's feed rate
    slow = Feed(feed_rate=1e-3)
    tool = dl.along(design, drilling_feed(design, slow))
    full = float(forces(1e-3, DEFAULT_SPEED_RPM, diameter)[0])
    assert tool.wrench[:, 2].max() == pytest.approx(full, rel=1e-12)
    # the former constant stays available, with its numbers
    constant = dl.DrillingLoad.constant()
    assert (constant.thrust, constant.torque, constant.conditions) == (30.0, 0.03, None)
    assert constant.as_dict() == {"thrust_N": 30.0, "torque_Nm": 0.03, "source": "constant"}
    assert "ASSUMPTION" in constant.source


def test_feed_dynamics_balances_the_process_thrust_by_the_statics(robot):
    # At constant feed (no acceleration) the rails carry nothing along z: the three actuators hold
    # the weight and the bone's push on the bit, whose size comes from the process model directly.
    import pinocchio as pin

    from puu_pin.process import forces

    plan = Feed(feed_rate=2e-3)
    feed = dy.feed_dynamics(robot.mechanism, plan, rate_hz=500.0)
    thrust = float(forces(2e-3, 1000.0, 2 * robot.design.bit_radius, "human_cortical")[0])
    assert (
        feed.load_dict()["thrust_N"] == pytest.approx(thrust)
        and feed.load_dict()["source"] == "process model"
    )
    full = feed.trajectory.in_phase("drill") & (feed.tool.depth >= feed.load.engagement(robot.design))
    assert full.sum() > 100
    weight = pin.computeTotalMass(robot.mechanism.model) * 9.81
    np.testing.assert_allclose(feed.result.force[full].sum(axis=1), weight - thrust, rtol=1e-9)
    old = dy.feed_dynamics(robot.mechanism, plan, rate_hz=500.0, load=dl.DrillingLoad.constant())
    np.testing.assert_allclose(old.result.force[full].sum(axis=1), weight - 30.0, rtol=1e-9)


def test_a_bit_too_wide_for_the_load_model_is_a_typed_error():
    # A sweep records a PuuPinError as a failed design; a plain ValueError would stop the sweep.
    from puu_pin.exceptions import PuuPinError

    assert dl.DrillingLoad.default(Design(bit_radius=4e-3)).thrust < dl.MAX_THRUST
    with pytest.raises(PuuPinError, match=r"drilling load .* at most 500 N"):
        dl.DrillingLoad.default(Design(bit_radius=5e-3))  # 552 N in human cortical bone at 3 mm/s
    with pytest.raises(PuuPinError, match="diameter"):
        dl.DrillingLoad.default(Design(bit_radius=7e-3))  # past the process model's 12 mm


def test_a_load_names_the_table_its_forces_come_from():
    from puu_pin.process import table_of

    assert table_of("human_cortical") == "macavelia2012" and table_of("bovine_cortical") == "orelaja2020"
    assert table_of("cancellous") == table_of(900.0) == "macavelia2012, scaled by density"
    load = dl.DrillingLoad.default(Design(), bone="bovine_cortical")
    assert load.as_dict()["table"] == "orelaja2020" and "orelaja2020" in load.source
