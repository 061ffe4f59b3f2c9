import numpy as np
import pinocchio as pin
from conftest import coords_kw, random_coordinates
from scipy.linalg import subspace_angles

from puu_pin.description.mechanism import constraint_jacobian


def test_jacobian_against_central_differences_of_ik(robot):
    coords = random_coordinates(robot, 200, seed=31)
    jac = robot.jacobians(coords)
    h = 1e-6
    fd = np.stack(
        [
            (
                robot.ik(check_limits=False, **coords_kw(robot, coords + h * e))
                - robot.ik(check_limits=False, **coords_kw(robot, coords - h * e))
            )
            / (2 * h)
            for e in np.eye(3)
        ],
        axis=-1,
    )
    rel = np.linalg.norm(fd - jac.J, axis=(1, 2)) / np.linalg.norm(jac.J, axis=(1, 2))
    assert rel.max() < 1e-6
    # A d_dot = B v, with A diagonal (the legs' vertical rise).
    np.testing.assert_allclose(jac.A @ jac.J, jac.B, atol=1e-15)
    assert np.all(jac.A[:, [0, 0, 1, 1, 2, 2], [1, 2, 0, 2, 0, 1]] == 0)


def test_jacobian_inverse_against_central_differences_of_fk(robot):
    coords = random_coordinates(robot, 20, seed=32, span=0.7)
    d = robot.ik(**coords_kw(robot, coords))
    jac = robot.jacobians(coords)
    h = 1e-7
    for k in range(len(d)):
        fd = np.stack(
            [
                (
                    robot.fk(d[k] + h * e).coordinates(robot.coordinates)
                    - robot.fk(d[k] - h * e).coordinates(robot.coordinates)
                )
                / (2 * h)
                for e in np.eye(3)
            ],
            axis=-1,
        )
        inv = np.linalg.inv(jac.J[k])
        assert np.linalg.norm(fd - inv) / np.linalg.norm(inv) < 1e-6


def test_twist_map_and_null_space_of_pinocchio_closure(robot):
    fid = robot.model.getFrameId("platform")
    rng = np.random.default_rng(33)
    for c in random_coordinates(robot, 10, seed=34):
        d = robot.ik(**coords_kw(robot, c))
        jac = robot.jacobians(c)
        v = rng.normal(size=3) * np.array([0.5, 0.5, 0.01])
        q, q_dot = robot.configuration_velocity(d, jac.J[0] @ v)
        pin.forwardKinematics(robot.model, robot.data, q, q_dot)
        twist = pin.getFrameVelocity(robot.model, robot.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(twist.vector, jac.twist[0] @ v, atol=1e-12)
        # The free motions of the closure are exactly the ones the coordinates generate.
        Jc = constraint_jacobian(robot.mechanism, q)
        _, s, vt = np.linalg.svd(Jc)
        null = vt[12:].T
        generated = np.column_stack([robot.configuration_velocity(d, jac.J[0][:, j])[1] for j in range(3)])
        assert s[11] > 1e-6
        assert np.max(subspace_angles(null, generated)) < 1e-10
