"""The MICO's kinematics: driver conventions, DH chain, Jacobian, damped least squares."""
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from lfd_actions import rotations
from lfd_actions.arm import kinematics as kin

RNG = np.random.default_rng(4)


def random_joints(n):
    joints = RNG.uniform(-math.pi, math.pi, (n, 6))
    joints[:, 1] = RNG.uniform(-3.5, 0.4, n)
    joints[:, 2] = RNG.uniform(-3.8, 0.7, n)
    return joints


def test_joint_state_convention_is_the_2016_drivers():
    raw_degrees = np.array([275.3, 167.6, 57.4, 240.8, 82.8, 75.8])
    joints = kin.raw_to_joint(np.radians(raw_degrees))
    expected = [180 - 275.3, 167.6 - 270, 90 - 57.4, 180 - 240.8, 180 - 82.8, 270 - 75.8]
    np.testing.assert_allclose(np.degrees(joints), expected, atol=1e-9)
    np.testing.assert_allclose(kin.joint_to_raw(joints), np.radians(raw_degrees), atol=1e-12)


def test_limits_in_joint_state_convention():
    # raw joint 2 is 50..310 deg, raw joint 3 35..325 deg; the others turn freely
    np.testing.assert_allclose(np.degrees(kin.JOINT_LOWER[1:3]), [50 - 270, 90 - 325])
    np.testing.assert_allclose(np.degrees(kin.JOINT_UPPER[1:3]), [310 - 270, 90 - 35])
    assert np.all(np.isinf(kin.JOINT_LOWER[[0, 3, 4, 5]]))


def _dh(theta, d, a, alpha):
    rz = np.eye(4)
    rz[:2, :2] = [[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]]
    tz = np.eye(4)
    tz[2, 3] = d
    tx = np.eye(4)
    tx[0, 3] = a
    rx = np.eye(4)
    rx[1:3, 1:3] = [[math.cos(alpha), -math.sin(alpha)], [math.sin(alpha), math.cos(alpha)]]
    return rz @ tz @ tx @ rx


@pytest.mark.parametrize('joints', random_joints(5))
def test_forward_kinematics_is_the_documented_dh_table(joints):
    q = kin.joint_to_raw(joints)
    aa = math.radians(30)
    ratio = math.sin(aa) / math.sin(2 * aa)
    rows = [(-q[0], 0.2755, 0, math.pi / 2), (q[1] - math.pi / 2, 0, 0.29, math.pi),
            (q[2] + math.pi / 2, -0.007, 0, math.pi / 2), (q[3], -(0.1233 + ratio * 0.0741), 0, 2 * aa),
            (q[4] - math.pi, -(ratio * (0.0741 + 0.0741)), 0, 2 * aa),
            (q[5] + math.pi / 2, -(ratio * 0.0741 + 0.160), 0, math.pi)]
    expected = np.eye(4)
    for row in rows:
        expected = expected @ _dh(*row)
    position, quaternion = kin.forward_kinematics(joints)
    np.testing.assert_allclose(position, expected[:3, 3], atol=1e-12)
    np.testing.assert_allclose(rotations.quaternion_to_matrix(quaternion), expected[:3, :3], atol=1e-12)


@pytest.mark.parametrize('joints', random_joints(5))
def test_jacobian_matches_finite_differences(joints):
    step = 1e-6
    base = kin.tool_transform(joints)
    numeric = np.empty((6, 6))
    for i in range(6):
        moved = kin.tool_transform(joints + step * np.eye(6)[i])
        numeric[:3, i] = (moved[:3, 3] - base[:3, 3]) / step
        numeric[3:, i] = rotations.rotation_vector(moved[:3, :3] @ base[:3, :3].T) / step
    np.testing.assert_allclose(kin.jacobian(joints), numeric, atol=1e-5)


@pytest.mark.parametrize('joints', random_joints(4))
def test_quaternions_round_trip(joints):
    rotation = kin.tool_transform(joints)[:3, :3]
    quaternion = rotations.matrix_to_quaternion(rotation)
    assert quaternion[3] >= 0 and abs(np.linalg.norm(quaternion) - 1) < 1e-12
    np.testing.assert_allclose(rotations.quaternion_to_matrix(quaternion), rotation, atol=1e-12)


def test_rotation_vector_inverts_rotation_angle():
    for angle in (1e-4, 0.3, 2.0, math.pi - 1e-3):
        axis = RNG.normal(size=3)
        axis /= np.linalg.norm(axis)
        skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        rotation = np.eye(3) + math.sin(angle) * skew + (1 - math.cos(angle)) * skew @ skew
        np.testing.assert_allclose(rotations.rotation_vector(rotation), angle * axis, atol=1e-6)


def test_rotation_matrix_is_the_inverse_of_rotation_vector():
    assert np.array_equal(rotations.rotation_matrix(np.zeros(3)), np.eye(3))
    for angle in (1e-4, 0.3, 2.0, math.pi - 1e-3):
        axis = RNG.normal(size=3)
        vector = angle * axis / np.linalg.norm(axis)
        rotation = rotations.rotation_matrix(vector)
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(rotation) == pytest.approx(1.0)
        np.testing.assert_allclose(rotations.rotation_vector(rotation), vector, atol=1e-6)


def test_damped_least_squares_is_exact_away_from_singularities():
    jac = kin.jacobian(kin.HOME_JOINTS)
    twist = np.array([0.1, -0.05, 0.02, 0.0, 0.1, 0.0])
    np.testing.assert_allclose(jac @ kin.damped_least_squares(jac, twist), twist, atol=1e-12)


def test_damped_least_squares_stays_bounded_at_a_singularity():
    # Tilting the shoulder (joint 2) from home brings the wrist over the base
    # axis, where joint 1 and the others can no longer move the tool sideways.
    joints = kin.HOME_JOINTS.copy()

    def floor(angle):
        joints[1] = angle
        return kin.manipulability_floor(joints)

    joints[1] = minimize_scalar(floor, bounds=(0.0, 1.5), method='bounded',
                                options={'xatol': 1e-12}).x
    assert kin.manipulability_floor(joints) < 1e-6
    jac = kin.jacobian(joints)
    twist = np.array([0.0, 0.0, 0.0, 0.3, 0.3, 0.3])
    rates = kin.damped_least_squares(jac, twist)
    assert np.all(np.isfinite(rates)) and np.max(np.abs(rates)) < 20.0
    undamped = np.linalg.lstsq(jac, twist, rcond=None)[0]
    assert np.linalg.norm(rates) <= np.linalg.norm(undamped) + 1e-9


def test_resolve_twist_scales_all_rates_to_the_speed_limits():
    fast = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 3.0])  # 3 rad/s about z: far beyond 36 deg/s
    rates, scale = kin.resolve_twist(kin.HOME_JOINTS, fast, 0.005)
    assert scale < 1.0
    assert np.all(np.abs(rates) <= kin.MAX_JOINT_SPEED + 1e-12)
    jac = kin.jacobian(kin.HOME_JOINTS)
    np.testing.assert_allclose(jac @ rates, fast * scale, atol=1e-9)


def test_resolve_twist_locks_a_joint_at_its_limit():
    joints = kin.HOME_JOINTS.copy()
    joints[1] = kin.JOINT_UPPER[1] - 0.001
    jac = kin.jacobian(joints)
    towards_limit = jac[:, 1] * 0.2  # the twist joint 2 alone would make
    rates, _ = kin.resolve_twist(joints, towards_limit, 0.005)
    assert rates[1] <= 0.0


def test_wrap_near_picks_the_nearest_turn():
    np.testing.assert_allclose(kin.wrap_near([0.1, 6.0], np.array([6.3, 0.0])),
                               [0.1 + 2 * math.pi, 6.0 - 2 * math.pi])


def test_bad_raw_angle_count_is_refused():
    with pytest.raises(ValueError, match='expected 6 raw joint angles'):
        kin.raw_frames([0.0] * 5)


def test_the_frames_are_the_chain_of_dh_transforms():
    rng = np.random.default_rng(3)
    for raw in rng.uniform(-2 * math.pi, 2 * math.pi, (50, 6)):
        expected = [np.eye(4)]
        for q, (a, d, alpha, sign, offset) in zip(raw, kin.DH_TABLE):
            expected.append(expected[-1] @ kin.dh_transform(sign * q + offset, d, a, alpha))
        for got, want in zip(kin.raw_frames(raw), expected):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_with_a_joint_locked_the_tool_keeps_its_line():
    """Joint 3 at its limit: the other five cannot make the twist, and the rates give up
    speed along it rather than move the tool across it."""
    joints = kin.HOME_JOINTS.copy()
    joints[2] = kin.JOINT_UPPER[2] - 0.001
    down = np.array([0.0, 0.0, -0.1, 0.0, 0.0, 0.0])
    rates, _ = kin.resolve_twist(joints, down, 0.005)
    assert rates[2] == 0.0
    achieved = kin.jacobian(joints) @ rates
    across = np.linalg.norm(achieved[:3] - achieved[:3] @ [0, 0, 1] * np.array([0, 0, 1]))
    assert across < 0.01 * np.linalg.norm(achieved[:3]) + 1e-4, achieved
    plain = kin.damped_least_squares(np.delete(kin.jacobian(joints), 2, axis=1), down)
    assert np.linalg.norm((np.delete(kin.jacobian(joints), 2, axis=1) @ plain)[:2]) > 0.005  # it would drift
