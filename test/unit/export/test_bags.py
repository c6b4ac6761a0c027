"""lfd_actions.export.bags: a bag's topics found by name and type, its streams paired and converted."""
import numpy as np
import pytest

from lfd_actions.drivers import DRIVERS
from lfd_actions.export.bags import (BagStreams, JointStates, ToolPoses, camera_name, find_topics,
                                     pair_nearest, recording_from_streams)
from lfd_actions.record.recording import SampleConverter

JACO = {'/joint_states': 'sensor_msgs/JointState', '/mico_arm_driver/out/joint_efforts': 'sensor_msgs/JointState',
        '/mico_arm_driver/out/tool_position': 'geometry_msgs/PoseStamped',
        '/mico_arm_driver/out/finger_position': 'jaco_msgs/FingerPosition',
        '/mico_arm_driver/in/cartesian_velocity': 'geometry_msgs/TwistStamped',
        '/mico_arm_driver/fingers/finger_positions/goal': 'jaco_msgs/SetFingersPositionActionGoal',
        '/xtion_camera/rgb/image_raw': 'sensor_msgs/Image',
        '/xtion_camera/depth_registered/points': 'sensor_msgs/PointCloud2'}
KINOVA = {'/m1n6s200_driver/out/joint_state': 'sensor_msgs/JointState',
          '/m1n6s200_driver/out/joint_torques': 'kinova_msgs/JointAngles',
          '/m1n6s200_driver/out/tool_pose': 'geometry_msgs/PoseStamped',
          '/m1n6s200_driver/in/cartesian_velocity': 'kinova_msgs/PoseVelocity',
          '/m1n6s200_driver/fingers_action/finger_positions/goal': 'kinova_msgs/SetFingersPositionActionGoal'}


def test_the_topics_of_either_driver_are_found():
    jaco = find_topics(JACO, 'a.bag')
    assert (jaco.driver, jaco.joint_states, jaco.tool_pose) == ('jaco', '/joint_states',
                                                                '/mico_arm_driver/out/tool_position')
    assert jaco.velocity == '/mico_arm_driver/in/cartesian_velocity'
    assert jaco.finger_goal == '/mico_arm_driver/fingers/finger_positions/goal'
    assert jaco.cameras == {'xtion_camera': '/xtion_camera/rgb/image_raw'}
    kinova = find_topics(KINOVA, 'b.bag')
    assert (kinova.driver, kinova.joint_states) == ('kinova', '/m1n6s200_driver/out/joint_state')
    assert kinova.velocity and kinova.finger_goal and kinova.cameras == {}
    namespaced = find_topics({'/lab/' + t.lstrip('/'): k for t, k in JACO.items()}, 'c.bag')
    assert namespaced.joint_states == '/lab/joint_states'
    arm_only = find_topics({t: k for t, k in JACO.items() if 'in/' not in t and 'goal' not in t}, 'd.bag')
    assert arm_only.velocity is None and arm_only.finger_goal is None
    assert camera_name('cam/image_raw') == 'cam' and camera_name('/a/b/rgb/image_color') == 'a_b'


def test_a_bag_without_arm_topics_says_what_it_lacks_and_holds():
    with pytest.raises(ValueError) as raised:
        find_topics({'/xtion_camera/rgb/image_raw': 'sensor_msgs/Image',
                     '/mico_arm_driver/out/joint_efforts': 'sensor_msgs/JointState'}, 'cam.bag')
    message = str(raised.value)
    assert message.startswith('cam.bag: no arm topics') and 'joint states' in message and 'tool pose' in message
    assert '/xtion_camera/rgb/image_raw (sensor_msgs/Image)' in message
    with pytest.raises(ValueError, match='holds no topics'):
        find_topics({}, 'empty.bag')


def test_pairing_takes_the_nearest_within_the_slop():
    others = np.array([0.0, 0.1, 0.2, 0.3])
    assert pair_nearest(np.array([0.004, 0.096, 0.15, 0.31, 0.5]), others, 0.01).tolist() == [0, 1, -1, 3, -1]
    assert pair_nearest(np.array([1.0]), np.array([1.005]), 0.01).tolist() == [0]
    assert pair_nearest(np.array([1.0]), np.zeros(0), 0.01).tolist() == [-1]


def streams(driver, n=30, stamps=True):
    t = 100.0 + np.arange(n) * 0.025
    names = ([f'mico_joint_{i}' for i in range(1, 7)] + ['mico_joint_finger_1', 'mico_joint_finger_2']
             if driver == 'jaco' else [f'm1n6s200_joint_{i}' for i in range(1, 7)] +
             ['m1n6s200_joint_finger_1', 'm1n6s200_joint_finger_2', 'm1n6s200_joint_finger_tip_1',
              'm1n6s200_joint_finger_tip_2'])
    rng = np.random.default_rng(1)
    positions = [tuple(rng.uniform(1, 3, len(names))) for _ in range(n)]
    joints = JointStates(t + 0.001, t if stamps else np.zeros(n), [names] * n, positions,
                         [tuple(np.zeros(len(names)))] * n, [()] * n)
    q = rng.normal(size=(n, 4))
    poses = ToolPoses(t + 0.002, t + 0.003 if stamps else np.zeros(n), rng.normal(size=(n, 3)),
                      q / np.linalg.norm(q, axis=1, keepdims=True))
    return BagStreams('x.bag', driver, joints, poses, twist_times=t[::4], twists=rng.normal(size=(len(t[::4]), 6)),
                      finger_times=t[[5]], finger_counts=np.array([[3000.0, 3600.0]]))


@pytest.mark.parametrize('driver', ['jaco', 'kinova'])
@pytest.mark.parametrize('stamps', [True, False])
def test_streams_become_the_recorders_samples_and_commands(driver, stamps):
    s = streams(driver, stamps=stamps)
    recording, notes = recording_from_streams(s, 'lift')
    assert notes == [] and len(recording.demo) == 30 and recording.demo.label == 'lift'
    converter = SampleConverter(driver)
    for i in range(30):
        expected = converter.row(s.joint_states.times[i], s.joint_states.names[i], s.joint_states.positions[i],
                                 s.joint_states.velocities[i], [], s.tool_poses.positions[i],
                                 s.tool_poses.orientations[i])
        assert np.array_equal(recording.demo.samples[i], expected)  # timed by the bag, paired by stamps
    commands = recording.commands
    assert np.array_equal(commands.twists, s.twists) and np.array_equal(commands.twist_times, s.twist_times)
    jaco, kinova = DRIVERS['jaco'], DRIVERS['kinova']
    per_count = jaco.rad_per_count if driver == 'jaco' else \
        jaco.finger_closed * jaco.rad_per_count / kinova.finger_closed
    np.testing.assert_allclose(commands.finger_goals, [[3000 * per_count, 3600 * per_count]], rtol=1e-12)
    assert commands.hold == (0.25 if driver == 'jaco' else 0.02)


def test_what_cannot_be_paired_is_counted_or_refused():
    s = streams('jaco')
    s.tool_poses.stamps[10:] += 5.0  # the tool pose's clock jumped: nothing pairs from there on
    recording, notes = recording_from_streams(s)
    assert len(recording.demo) == 10 and notes == ['20 of 30 joint states had no tool pose within 0.01 s']
    s.tool_poses.stamps[:] += 5.0
    with pytest.raises(ValueError, match='0 joint state.s. paired'):
        recording_from_streams(s)
    empty = streams('jaco')
    empty.tool_poses = ToolPoses(np.zeros(0), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 4)))
    with pytest.raises(ValueError, match='0 tool poses: nothing to export'):
        recording_from_streams(empty)
    with pytest.raises(ValueError, match='not a single token'):
        recording_from_streams(streams('jaco'), 'two words')
