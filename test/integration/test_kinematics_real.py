"""Ground truth: the real arm's recorded tool poses, from its recorded joint positions.

Each real sample holds the joint positions the 2016 driver published and the
tool pose it reported. Three independent models must reproduce the pose:
the DH chain of ``lfd_actions.arm.kinematics``, ``urdf/mico.urdf`` in PyBullet,
and the same URDF composed from urdf_parser_py's parse. Target: 2 mm and
0.01 rad median, 1 cm and 0.05 rad at worst.

``extra_set.csv`` is left out: its samples repeat five grasps of
``test_set_1.csv``, but with the tool pose written one column late (a 0
before x, the last quaternion component lost), so its pose columns are not
a pose. The stale first sample of a demonstration (taken seconds before the
others) is left out too: its joints and pose were not recorded together.
"""
import os

import numpy as np
import pytest

from lfd_actions.rotations import quaternion_to_matrix, rotation_angle
from lfd_actions.arm import kinematics as kin
from lfd_actions.classify.features import stale_first_sample
from lfd_actions.dataset import read_dataset

FILES = ('test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'actions_group_test.csv')
EVERY = 4  # every fourth sample: about 5000 poses
URDF = os.path.join(os.path.dirname(__file__), '..', '..', 'urdf', 'mico.urdf')


@pytest.fixture(scope='module')
def real_samples(real_data):
    rows = []
    for name in FILES:
        for demo in read_dataset(os.path.join(real_data, name)):
            first = 1 if stale_first_sample(demo.times) else 0
            rows.append(demo.samples[first::EVERY])
    samples = np.concatenate(rows)
    assert len(samples) > 4000
    return samples[:, 1:19:3], samples[:, 25:28], samples[:, 28:32]


def errors(positions, rotations, recorded_positions, recorded_quaternions):
    position_errors = np.linalg.norm(positions - recorded_positions, axis=1)
    angle_errors = np.array([rotation_angle(r, quaternion_to_matrix(q))
                             for r, q in zip(rotations, recorded_quaternions)])
    return position_errors, angle_errors


def check(position_errors, angle_errors):
    summary = (f'position median {np.median(position_errors) * 1000:.3f} mm, worst '
               f'{position_errors.max() * 1000:.2f} mm; orientation median {np.median(angle_errors):.5f} rad, '
               f'worst {angle_errors.max():.4f} rad')
    assert np.median(position_errors) < 0.002, summary
    assert np.median(angle_errors) < 0.01, summary
    assert position_errors.max() < 0.01, summary
    assert angle_errors.max() < 0.05, summary
    return summary


def test_dh_chain_reproduces_the_recorded_tool_pose(real_samples):
    joints, recorded_positions, recorded_quaternions = real_samples
    transforms = [kin.tool_transform(j) for j in joints]
    summary = check(*errors(np.array([t[:3, 3] for t in transforms]), [t[:3, :3] for t in transforms],
                            recorded_positions, recorded_quaternions))
    print('DH chain:', summary)


def test_forward_kinematics_gives_the_drivers_quaternion(real_samples):
    # out/tool_position's orientation is DH frame 6 itself: no fixed rotation.
    joints, _, recorded_quaternions = real_samples
    for j, recorded in zip(joints[::50], recorded_quaternions[::50]):
        _, quaternion = kin.forward_kinematics(j)
        assert min(np.linalg.norm(quaternion - recorded), np.linalg.norm(quaternion + recorded)) < 0.01


def test_urdf_in_pybullet_reproduces_the_recorded_tool_pose(real_samples):
    import pybullet
    joints, recorded_positions, recorded_quaternions = real_samples
    client = pybullet.connect(pybullet.DIRECT)
    try:
        robot = pybullet.loadURDF(URDF, useFixedBase=True, physicsClientId=client)
        index = {pybullet.getJointInfo(robot, i, physicsClientId=client)[1].decode(): i
                 for i in range(pybullet.getNumJoints(robot, physicsClientId=client))}
        tool = [i for i in range(pybullet.getNumJoints(robot, physicsClientId=client))
                if pybullet.getJointInfo(robot, i, physicsClientId=client)[12] == b'mico_end_effector'][0]
        arm = [index[f'mico_joint_{i}'] for i in range(1, 7)]
        positions, rotations = [], []
        for j in joints:
            for joint, angle in zip(arm, j):
                pybullet.resetJointState(robot, joint, float(angle), physicsClientId=client)
            link = pybullet.getLinkState(robot, tool, computeForwardKinematics=True, physicsClientId=client)
            positions.append(link[4])
            rotations.append(quaternion_to_matrix(link[5]))
    finally:
        pybullet.disconnect(physicsClientId=client)
    summary = check(*errors(np.array(positions), rotations, recorded_positions, recorded_quaternions))
    print('URDF in PyBullet:', summary)


def test_urdf_through_urdf_parser_py_reproduces_the_recorded_tool_pose(real_samples, urdf_forward_kinematics):
    joints, recorded_positions, recorded_quaternions = real_samples
    transforms = [urdf_forward_kinematics(URDF, {f'mico_joint_{i + 1}': j[i] for i in range(6)},
                                          'mico_end_effector') for j in joints]
    summary = check(*errors(np.array([t[:3, 3] for t in transforms]), [t[:3, :3] for t in transforms],
                            recorded_positions, recorded_quaternions))
    print('URDF through urdf_parser_py:', summary)


def joint_rates(real_data, names):
    """|d joint / dt| of every pair of consecutive real samples (rad/s), the stale first left out."""
    rates = []
    for name in names:
        for demo in read_dataset(os.path.join(real_data, name)):
            first = 1 if stale_first_sample(demo.times) else 0
            times = np.asarray(demo.times)[first:]
            joints = np.unwrap(np.asarray(demo.joint_positions)[first:, :6], axis=0)
            steps = np.diff(times)
            fine = steps > 0.01  # repeated stamps carry no rate
            rates.append(np.abs(np.diff(joints, axis=0)[fine] / steps[fine, None]))
    return np.concatenate(rates)


def test_the_joint_speed_limits_are_the_real_arms(real_data):
    """The limits (60 deg/s for joints 1-3, 63 for 4-6) were read off test_set_1, test_set_2,
    demo_set and extra_set (99.9th percentile of each group); checked here on the others.
    Kinova's documented 36 and 48 deg/s were exceeded by 4% of their samples."""
    held = joint_rates(real_data, ('test_set_3.csv', 'actions_group_test.csv'))
    assert len(held) > 10000
    over = np.any(held > kin.MAX_JOINT_SPEED, axis=1).mean()
    assert over < 0.001, f'{100 * over:.2f}% of the held-out samples beyond the limits'
    documented = np.radians([36.0, 36.0, 36.0, 48.0, 48.0, 48.0])
    assert np.any(held > documented, axis=1).mean() > 0.02
