"""Tip compliance: checked against the loaded equilibrium on the exact Pinocchio closure, the
Pinocchio joint screws, and the sum of per-leg stiffnesses."""

import numpy as np
import pinocchio as pin
import pytest

import puu_pin
from puu_pin.accuracy import (
    LegSection,
    compliance_from_geometry,
    nominal_geometry,
    passive_screws,
    tip_compliance,
)
from puu_pin.accuracy.compliance import leg_compliances
from puu_pin.description.names import LEG_JOINTS
from puu_pin.exceptions import AccuracyError

D0 = np.array([0.01, -0.005, 0.003])
K = np.array([1e7, 2e7, 1.5e7])
WRENCH = np.array([0.3, -0.2, 1.0, 0.01, 0.02, -0.015])


def _tip(robot, d):
    q = robot.configuration(d)
    fid = robot.model.getFrameId("drill_tip")
    pin.framesForwardKinematics(robot.model, robot.data, q)
    M = robot.data.oMf[fid]
    return M.translation.copy(), M.rotation.copy()


def _tip_jacobian(robot, d, h=1e-6):
    """d(tip twist)/d(d) by central differences on the exact closure (Newton in configuration)."""
    J = np.zeros((6, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        p1, R1 = _tip(robot, d + e)
        p0, R0 = _tip(robot, d - e)
        J[:3, j] = (p1 - p0) / (2 * h)
        J[3:, j] = pin.log3(R1 @ R0.T) / (2 * h)
    return J


def test_rigid_legs_match_spring_equilibrium_on_the_exact_closure(robot):
    # Static balance of the slider springs on the closed configurations: k (d - d0) = J(d)^T w
    # (virtual work), solved by fixed point; the tip then moved by p(d) - p(d0), log3(R R0^T).
    C = tip_compliance(robot, D0, actuator_stiffness=K)
    p0, R0 = _tip(robot, D0)
    d = D0.copy()
    for _ in range(6):
        d = D0 + _tip_jacobian(robot, d).T @ WRENCH / K
    p, R = _tip(robot, d)
    moved = np.concatenate([p - p0, pin.log3(R @ R0.T)])
    predicted = C @ WRENCH
    assert np.abs(moved - predicted).max() < 1e-3 * np.abs(predicted).max()
    assert np.abs(predicted).max() > 1e-8


def test_passive_screws_span_the_pinocchio_joint_axes(robot):
    q = robot.configuration(D0)
    model, data = robot.model, robot.data
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    tip = data.oMf[model.getFrameId("drill_tip")].translation
    J = passive_screws(nominal_geometry(robot.design, D0[None]))[0]
    for leg, names in enumerate(LEG_JOINTS):
        cols = []
        for name in names[1:]:
            jid = model.getJointId(name)
            s = pin.getJointJacobian(model, data, jid, pin.WORLD)[:, model.joints[jid].idx_v]
            cols.append(np.concatenate([s[:3] + np.cross(s[3:], tip), s[3:]]))
        P = np.array(cols).T
        # Same 4D span: projecting Pinocchio's screws on ours leaves nothing.
        coef, *_ = np.linalg.lstsq(J[leg], P, rcond=None)
        assert np.abs(J[leg] @ coef - P).max() < 1e-12
        assert np.linalg.matrix_rank(J[leg], tol=1e-9) == 4


def test_elastic_legs_equal_the_inverse_sum_of_leg_stiffnesses(robot):
    # Independent algebra: each elastic leg has a finite 6x6 stiffness K_i (the bordered inverse
    # with its free joints), the legs add in parallel, C = (sum K_i)^-1.
    g = nominal_geometry(robot.design, D0[None])
    section = LegSection.of(robot.design)
    C = compliance_from_geometry(g, K, section, (1e-8, 1e-5))[0]
    G = leg_compliances(g, K, section, (1e-8, 1e-5))[0]
    J = passive_screws(g)[0]
    total = np.zeros((6, 6))
    for i in range(3):
        M = np.block([[G[i], J[i]], [J[i].T, np.zeros((4, 4))]])
        total += np.linalg.inv(M)[:6, :6]
    np.testing.assert_allclose(C, np.linalg.inv(total), rtol=1e-6, atol=1e-6 * np.abs(C).max())


def test_beam_compliance_is_the_cantilever_and_stiff_legs_tend_to_rigid(robot_2r1t):
    s = LegSection.of(robot_2r1t.design)
    c = s.compliance()
    L, r, E = 0.070, 0.004, 70e9
    EI = E * np.pi * r**4 / 4
    assert c[0, 0] == pytest.approx(L**3 / (3 * EI), rel=1e-12)
    assert c[2, 2] == pytest.approx(L / (E * np.pi * r**2), rel=1e-12)
    assert np.all(np.linalg.eigvalsh(c) > 0)
    rigid = tip_compliance(robot_2r1t, D0, actuator_stiffness=K)
    stiff = tip_compliance(robot_2r1t, D0, actuator_stiffness=K, legs="elastic", youngs_modulus=1e22)
    # the difference falls as 1/E: 3.7e-9 of the largest entry at 1e21 Pa
    np.testing.assert_allclose(stiff, rigid, atol=1e-9 * np.abs(rigid).max())
    soft = tip_compliance(robot_2r1t, D0, actuator_stiffness=K, legs="elastic")
    assert np.all(np.linalg.eigvalsh(soft - rigid) > -1e-18)  # adding compliance only adds


def test_compliance_is_symmetric_and_batched_deflection_is_c_times_w(robot_2r1t):
    d = np.random.default_rng(3).uniform(-0.004, 0.004, (20, 3))
    C = robot_2r1t.tip_compliance(d, legs="elastic")
    assert C.shape == (20, 6, 6)
    np.testing.assert_allclose(C, np.swapaxes(C, 1, 2), atol=1e-14)
    w = np.random.default_rng(4).normal(size=(20, 6))
    out = robot_2r1t.tip_deflection(d, w, legs="elastic")
    np.testing.assert_allclose(out, np.einsum("nij,nj->ni", C, w), rtol=1e-12, atol=0)
    np.testing.assert_allclose(out[5], robot_2r1t.tip_deflection(d[5], w[5], legs="elastic"), rtol=1e-12)


def test_thrust_at_home_pushes_the_tip_back_along_the_drill(robot_2r1t):
    home = np.zeros(3)
    _, rot = _tip(robot_2r1t, home)
    axis = rot[:, 2]
    wrench = np.concatenate([-30.0 * axis, np.zeros(3)])
    for legs in ("rigid", "elastic"):
        dx = robot_2r1t.tip_deflection(home, wrench, legs=legs)
        assert dx[:3] @ axis < 0  # the tip gives way against the drill direction


# The batch's speed (poses/s against one pose a call) is bench/bench_accuracy.py's figure.


@pytest.mark.parametrize(
    ("options", "parameter"),
    [
        ({"actuator_stiffness": 0.0}, "actuator_stiffness"),
        ({"actuator_stiffness": float("nan")}, "actuator_stiffness"),
        ({"actuator_stiffness": [1e7, 1e7]}, "actuator_stiffness"),
        ({"legs": "soft"}, "legs"),
        ({"joint_compliance": (-1.0, 0.0)}, "joint_compliance"),
        ({"youngs_modulus": -1.0, "legs": "elastic"}, "youngs_modulus"),
    ],
)
def test_bad_stiffness_is_a_typed_error(robot_2r1t, options, parameter):
    with pytest.raises(AccuracyError) as info:
        robot_2r1t.tip_compliance(D0, **options)
    assert info.value.parameter == parameter


def test_bad_wrench_is_a_typed_error(robot_2r1t):
    with pytest.raises(AccuracyError, match="wrench"):
        robot_2r1t.tip_deflection(D0, np.zeros(5))
    with pytest.raises(AccuracyError, match="wrench"):
        robot_2r1t.tip_deflection(D0, np.full(6, np.nan))


def test_load_exposes_the_methods():
    assert callable(puu_pin.load().tip_compliance)


def test_a_deflection_outside_the_small_deflection_model_is_refused():
    """Before: 3.3e22 m under 1e30 N, and inf with a stiffness of 1e-300 N/m, returned as numbers."""
    from puu_pin.accuracy.compliance import MAX_DEFLECTION_RATIO
    from puu_pin.exceptions import DeflectionRangeError

    robot = puu_pin.load()
    limit = MAX_DEFLECTION_RATIO * robot.design.leg_length
    home = np.zeros(3)
    with pytest.raises(DeflectionRangeError, match="small-deflection model") as caught:
        robot.tip_deflection(home, [0, 0, -1e30, 0, 0, 0])
    assert caught.value.displacement > 1e20 and caught.value.limit == pytest.approx(limit)
    with pytest.raises(DeflectionRangeError, match="inf m"):
        robot.tip_deflection(home, [0, 0, -30, 0, 0, 0], actuator_stiffness=1e-300)
    # Rigid legs: the vertical deflection is the actuators' 30 N / (3 k), linear in 1 / k, so the
    # bound falls between the two stiffnesses around 30 / (3 limit).
    k_edge = 30.0 / (3 * limit)
    inside = robot.tip_deflection(home, [0, 0, -30, 0, 0, 0], actuator_stiffness=1.01 * k_edge)
    assert np.linalg.norm(inside[:3]) == pytest.approx(limit / 1.01, rel=1e-6)
    with pytest.raises(DeflectionRangeError):
        robot.tip_deflection(home, [0, 0, -30, 0, 0, 0], actuator_stiffness=0.99 * k_edge)
    # In a batch the error names the pose; on_large="nan" keeps the others.
    d = np.array([[0.0, 0.0, 0.0], [0.01, -0.01, 0.005]])
    wrench = np.array([[0, 0, -30, 0, 0, 0], [0, 0, -1e9, 0, 0, 0]], dtype=float)
    with pytest.raises(DeflectionRangeError, match="at pose index 1") as caught:
        robot.tip_deflection(d, wrench)
    assert caught.value.index == 1
    kept = robot.tip_deflection(d, wrench, on_large="nan")
    assert np.all(np.isnan(kept[1])) and np.array_equal(kept[0], robot.tip_deflection(d[0], wrench[0]))


def test_the_cli_refuses_a_stiffness_that_leaves_the_model_with_the_valid_range(tmp_path, capsys):
    """Before: --actuator-stiffness 1e-300 printed "tip moves inf um", exit 0."""
    from puu_pin.accuracy.compliance import MAX_DEFLECTION_RATIO
    from puu_pin.cli.main import main
    from puu_pin.process import forces

    assert main(["accuracy", "--actuator-stiffness", "1e-300", "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    # rigid legs at home: F / (3 k) reaches the bound at k = F / (3 limit), F the default thrust
    design = puu_pin.Design()
    thrust = float(forces(3e-3, 1000.0, 2 * design.bit_radius, "human_cortical")[0])
    least = thrust / (3 * MAX_DEFLECTION_RATIO * design.leg_length)
    assert len(err) == 1 and "--actuator-stiffness" in err[0] and f"at least {least:.3g} N/m" in err[0], err
    assert main(["accuracy", "--constant-load", "--actuator-stiffness", "1e-300"]) == 2
    assert "at least 1.43e+04 N/m" in capsys.readouterr().err  # the former 30 N
    assert not (tmp_path / "a").exists()
