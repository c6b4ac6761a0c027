"""What each driver generation publishes, from the simulator's state."""
import math

import numpy as np
import pytest

from lfd_actions.arm import driver_profiles, kinematics as kin


def test_profiles_by_name():
    assert driver_profiles.profile('jaco').node_name == 'mico_arm_driver'
    assert driver_profiles.profile('kinova').node_name == 'm1n6s200_driver'
    with pytest.raises(ValueError, match='jaco, kinova'):
        driver_profiles.profile('gen3')


def test_jaco_joint_names_and_topics():
    jaco = driver_profiles.JACO
    assert jaco.joint_names == [f'mico_joint_{i}' for i in range(1, 7)] + ['mico_joint_finger_1',
                                                                        'mico_joint_finger_2']
    assert (jaco.tool_pose_topic, jaco.fingers_action, jaco.status_rate) == \
        ('out/tool_position', 'fingers/finger_positions', 40.0)
    assert jaco.base_frame == 'mico_link_base'


def test_kinova_joint_names_and_topics():
    kinova = driver_profiles.KINOVA
    assert len(kinova.joint_names) == 10 and kinova.joint_names[-1] == 'm1n6s200_joint_finger_tip_2'
    assert (kinova.tool_pose_topic, kinova.fingers_action, kinova.effort_topic, kinova.status_rate) == \
        ('out/tool_pose', 'fingers_action/finger_positions', 'out/joint_torques', 100.0)


@pytest.mark.parametrize('profile, closed_angle', [(driver_profiles.JACO, 7200 * 0.7 / 5000),
                                                   (driver_profiles.KINOVA, math.radians(80.0))])
def test_finger_counts_and_angles(profile, closed_angle):
    assert profile.counts_to_angle(profile.finger_closed) == pytest.approx(closed_angle)
    assert profile.angle_to_counts(closed_angle) == pytest.approx(profile.finger_closed)
    assert profile.finger_counts([closed_angle, 0.0]) == pytest.approx((profile.finger_closed, 0.0, 0.0))


def test_finger_goals_are_clamped_and_reported():
    counts, notes = driver_profiles.JACO.clamp_counts([9000.0, 0.0])
    np.testing.assert_array_equal(counts, [7200.0, 100.0])
    assert notes == ['finger1 9000 clamped to 7200', 'finger2 0 clamped to 100']
    counts, notes = driver_profiles.KINOVA.clamp_counts([3000.0, 6800.0])
    assert notes == [] and list(counts) == [3000.0, 6800.0]
    with pytest.raises(ValueError, match='NaN'):
        driver_profiles.JACO.clamp_counts([math.nan, 0.0])


def test_jaco_publishes_the_2016_angles_and_raw_rates():
    positions = np.concatenate([kin.HOME_JOINTS, [0.5, 0.6]])
    rates = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.0, 0.0])
    efforts = np.arange(8.0)
    published, velocities, torques = driver_profiles.JACO.joint_state(positions, rates, efforts)
    np.testing.assert_allclose(published, positions)
    # the real recordings: velocity is d(raw angle)/dt, opposite in sign to dj/dt but for joint 2
    np.testing.assert_allclose(velocities, [-0.1, 0.2, -0.3, -0.4, -0.5, -0.6, 0.0, 0.0])
    np.testing.assert_allclose(torques, [0, 1, -2, -3, -4, -5, 0, 0])


def test_kinova_publishes_raw_angles_and_finger_tips():
    positions = np.concatenate([kin.HOME_JOINTS, [0.5, 0.6]])
    published, velocities, _ = driver_profiles.KINOVA.joint_state(positions, np.zeros(8), np.zeros(8))
    np.testing.assert_allclose(published[:6], kin.HOME_RAW, atol=1e-12)
    assert published[6:] == [0.5, 0.6, 0.0, 0.0]
    assert len(velocities) == 10


def test_a_finger_goal_is_reached_or_stalls():
    jaco = driver_profiles.JACO
    goal = driver_profiles.FingerGoal(jaco, [9000.0, 7200.0], 0.0, 0.0, [0.014, 0.014])
    assert goal.notes == ['finger1 9000 clamped to 7200']
    closed = jaco.counts_to_angle(7200)
    assert goal.check(0.1, [0.3, 0.3]) == ''
    assert goal.check(0.2, [closed - jaco.counts_to_angle(16.0), closed]) == ''  # 16 counts short
    assert goal.check(0.3, [closed - jaco.counts_to_angle(14.0), closed]) == 'reached'
    blocked = driver_profiles.FingerGoal(jaco, [7200.0, 7200.0], 5000.0, 1.0, [0.5, 0.5])
    assert 'finger3 ignored' in blocked.notes[0]
    assert blocked.check(1.3, [0.6, 0.6]) == ''  # moving
    assert blocked.check(1.7, [0.6, 0.6]) == ''  # still for 0.4 s
    assert blocked.check(1.9, [0.6, 0.6]) == 'stalled'  # still for 0.6 s: holding something
    with pytest.raises(ValueError, match='NaN'):
        driver_profiles.FingerGoal(jaco, [math.nan, 0.0], 0.0, 0.0, [0.0, 0.0])


@pytest.mark.parametrize('profile, counts', [(driver_profiles.JACO, 15.0), (driver_profiles.KINOVA, 64.0)])
def test_a_finger_goal_is_reached_within_the_drivers_tolerance(profile, counts):
    """15 counts as the lab's mico_arm.launch sets it (the 2016 driver's default is 2); 64 as
    kinova-ros defaults it (6400 * 0.01). 1% of the range (72 counts) used to end goals early."""
    goal = driver_profiles.FingerGoal(profile, [3000.0, 3000.0], 0.0, 0.0, [0.0, 0.0])
    just_in, just_out = profile.counts_to_angle(3000.0 + counts - 0.5), profile.counts_to_angle(3000.0 + counts + 0.5)
    assert goal.reached([just_in, just_in]) and not goal.reached([just_out, just_in])
    strict = driver_profiles.FingerGoal(profile, [3000.0, 3000.0], 0.0, 0.0, [0.0, 0.0], tolerance=2.0)
    assert not strict.reached([just_in, just_in])
    assert strict.reached([profile.counts_to_angle(3001.5)] * 2)
    with pytest.raises(ValueError, match='tolerance'):
        driver_profiles.FingerGoal(profile, [3000.0, 3000.0], 0.0, 0.0, [0.0, 0.0], tolerance=-1.0)


def test_where_clients_find_the_joint_states():
    """The 2016 lab's launch remaps them to /joint_states; kinova_robot.launch leaves them on
    the driver's out/joint_state and remaps robot_state_publisher instead."""
    assert driver_profiles.JACO.joint_states_topic('/mico_arm_driver') == 'joint_states'
    assert driver_profiles.KINOVA.joint_states_topic('/m1n6s200_driver') == '/m1n6s200_driver/out/joint_state'
    assert driver_profiles.KINOVA.joint_states_topic('m1n6s200_driver') == 'm1n6s200_driver/out/joint_state'
    assert driver_profiles.JACO.fingers_feedback and not driver_profiles.KINOVA.fingers_feedback
