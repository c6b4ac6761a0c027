"""The bag exporter: conversions on real ROS message objects, and export_bag on a bag, nothing lost."""
import csv
import json
import struct
import subprocess

import numpy as np
import pytest

from lfd_actions.record.bag_export import (
    ArrayLengths, ElementCsvWriter, TopicCsvWriter, cloud_to_array, exact_seconds, flatten_message,
    image_to_array, points_to_pcd, topic_file_name, variable_arrays)


@pytest.fixture
def messages(ros_workspace):
    import genpy
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState, PointCloud2, PointField
    return genpy, PoseStamped, JointState, PointCloud2, PointField


def transforms(genpy, frames, stamp):
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
    message = TFMessage()
    for index, frame in enumerate(frames):
        t = TransformStamped()
        t.header.stamp, t.header.frame_id, t.child_frame_id = genpy.Time.from_sec(stamp), 'mico_link_base', frame
        t.transform.translation.x, t.transform.rotation.w = 0.1 * index, 1.0
        message.transforms.append(t)
    return message


def test_flatten_names_nested_fields_and_writes_times_exactly(messages):
    genpy, PoseStamped, JointState, _, _ = messages
    state = JointState(name=['a', 'b'], position=[1.0, 2.0], velocity=[], effort=[0.5, 0.25])
    state.header.stamp = genpy.Time(1798135389, 764043001)
    columns = dict(flatten_message(state))
    assert columns['header.stamp'] == '1798135389.764043001'  # a float would keep 7 digits after the point
    assert columns['name.1'] == 'b' and columns['position.0'] == 1.0 and columns['effort.1'] == 0.25
    assert exact_seconds(-2, 500000000) == '-1.500000000'
    pose = PoseStamped()
    pose.pose.orientation.w = 1.0
    assert dict(flatten_message(pose))['pose.orientation.w'] == 1.0
    assert variable_arrays(state) == ['name', 'position', 'velocity', 'effort']


def test_variable_lengths_get_the_longest_columns_and_a_count(messages, tmp_path):
    """Columns are fixed by the whole topic (the first pass), so nothing falls outside them."""
    _, _, JointState, _, _ = messages
    states = [JointState(name=['a', 'b'], position=[1.0, 2.0]), JointState(name=['a'], position=[3.0]),
              JointState(name=['a', 'b', 'c'], position=[4.0, 5.0, 6.0])]
    lengths = ArrayLengths(variable_arrays(states[0]))
    for state in states:
        lengths.add(state)
    path = tmp_path / 'states.csv'
    with open(path, 'w', newline='') as handle:
        writer = TopicCsvWriter(handle, lengths.lengths())
        for second, state in enumerate(states):
            writer.write((second, 0), state)
    rows = list(csv.DictReader(open(path)))
    assert writer.rows == 3 and writer.dropped == 0
    assert [r['position.len'] for r in rows] == ['2', '1', '3']
    assert [r['position.2'] for r in rows] == ['', '', '6.0'] and rows[2]['name.2'] == 'c'
    assert 'velocity.len' not in rows[0] and 'velocity.0' not in rows[0]  # always empty: no columns


def test_tf_from_two_publishers_is_the_same_file_whatever_came_first(messages, tmp_path):
    genpy = messages[0]
    seven = transforms(genpy, [f'mico_link_{i}' for i in range(7)], 10.0)
    three = transforms(genpy, ['block_1', 'block_2', 'bowl'], 10.01)
    files = []
    for order in ([seven, three], [three, seven]):
        path = tmp_path / f'tf{len(files)}.csv'
        long_path = tmp_path / f'tf{len(files)}.transforms.csv'
        with open(path, 'w', newline='') as handle, open(long_path, 'w', newline='') as long_handle:
            writer, elements = TopicCsvWriter(handle), ElementCsvWriter(long_handle, 'transforms')
            for message in order:
                writer.write((1, 0), message)
                elements.write((1, 0), message)
        files.append((path.read_text().splitlines(), long_path.read_text().splitlines()))
    (main_a, long_a), (main_b, long_b) = files
    assert main_a[0] == main_b[0] == 'bag_time,transforms' and sorted(main_a) == sorted(main_b)
    cells = [json.loads(row['transforms']) for row in csv.DictReader(iter(main_a))]
    assert sorted(len(c) for c in cells) == [3, 7]
    assert cells[0][6]['child_frame_id'] == 'mico_link_6'
    assert cells[0][6]['transform.translation.x'] == 0.6000000000000001
    assert long_a[0] == long_b[0] and len(long_a) == len(long_b) == 1 + 10
    assert long_a[0].startswith('bag_time,row,index,header.seq,header.stamp,header.frame_id,child_frame_id')


@pytest.mark.parametrize('encoding, data, expected', [
    ('rgb8', bytes([1, 2, 3, 4, 5, 6]), [[[1, 2, 3], [4, 5, 6]]]),
    ('bgr8', bytes([1, 2, 3, 4, 5, 6]), [[[3, 2, 1], [6, 5, 4]]]),
    ('mono8', bytes([7, 9]), [[7, 9]]),
])
def test_images_become_rgb_arrays(encoding, data, expected):
    step = len(data)
    assert image_to_array(encoding, 1, 2, step, data).tolist() == expected


def test_row_padding_is_skipped_and_16_bit_depth_kept():
    data = struct.pack('<HH', 1000, 2000) + b'\0\0' + struct.pack('<HH', 3, 4) + b'\0\0'
    assert image_to_array('16UC1', 2, 2, 6, data).tolist() == [[1000, 2000], [3, 4]]


def test_unknown_encoding_and_short_data_are_refused():
    with pytest.raises(ValueError, match='not supported'):
        image_to_array('yuv422', 1, 1, 2, b'\0\0')
    with pytest.raises(ValueError, match='too short'):
        image_to_array('rgb8', 2, 2, 6, b'\0' * 6)


def test_point_clouds_become_pcd(messages):
    _, _, _, PointCloud2, PointField = messages
    fields = [PointField('x', 0, PointField.FLOAT32, 1), PointField('y', 4, PointField.FLOAT32, 1),
              PointField('z', 8, PointField.FLOAT32, 1), PointField('rgb', 12, PointField.UINT32, 1)]
    data = struct.pack('<fffI', 1.0, 2.0, 3.0, 0xFF0000) + struct.pack('<fffI', -1.0, 0.5, 0.25, 7)
    points = cloud_to_array(fields, 16, 2, 1, data)
    assert np.allclose(points['x'], [1.0, -1.0]) and list(points['rgb']) == [0xFF0000, 7]
    pcd = points_to_pcd(points).splitlines()
    assert 'FIELDS x y z rgb' in pcd and 'POINTS 2' in pcd and pcd[-1] == '-1.0 0.5 0.25 7'


def test_topic_file_names():
    assert topic_file_name('/xtion_camera/rgb/image_raw') == 'xtion_camera__rgb__image_raw'
    assert topic_file_name('joint_states') == 'joint_states'


def test_export_bag_round_trip_keeps_every_value(messages, tmp_path):
    """export_bag as the docs give it, on a bag of what lost values before: joint states of
    varying length, /tf from two publishers, an action's status list growing to 70 goals."""
    import rosbag
    from actionlib_msgs.msg import GoalStatus, GoalStatusArray
    from sensor_msgs.msg import Image
    genpy, _, JointState, _, _ = messages
    bag_path = tmp_path / 'capture.bag'
    states, statuses = [], []
    with rosbag.Bag(str(bag_path), 'w') as bag:
        for k in range(6):
            count = 8 if k % 2 else 10
            state = JointState(name=[f'j{i}' for i in range(count)], position=[k + i / 10 for i in range(count)])
            state.header.stamp = genpy.Time(100 + k, 123456789)
            states.append(state)
            bag.write('joint_states', state, genpy.Time(100 + k, 5))
            bag.write('/tf', transforms(genpy, [f'l{i}' for i in range(7 if k % 2 else 3)], 100 + k),
                      genpy.Time(100 + k, 6))
            status = GoalStatusArray(status_list=[GoalStatus(status=3, text=f'goal {g}') for g in range(k * 14)])
            statuses.append(status)
            bag.write('/mico_arm_driver/fingers/finger_positions/status', status, genpy.Time(100 + k, 7))
        bag.write('camera', Image(encoding='yuv422', height=1, width=2, step=4, data=b'\0' * 4),
                  genpy.Time(107, 0))
    out = tmp_path / 'out'
    result = subprocess.run(['rosrun', 'lfd_actions', 'export_bag', '-o', str(out), '--images', str(bag_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    # the one thing that truly cannot be exported, and only that, is warned about
    assert result.stderr.strip().splitlines() == [
        "warning: camera: 1 could not be written (image encoding 'yuv422' is not supported (supported: "
        "16UC1, 32FC1, 8UC1, bgr8, bgra8, mono16, mono8, rgb8, rgba8)); the CSV has them by size"], result.stderr
    rows = list(csv.DictReader(open(out / 'joint_states.csv')))
    for row, state in zip(rows, states):
        count = int(row['position.len'])
        assert [row[f'name.{i}'] for i in range(count)] == list(state.name)
        assert [float(row[f'position.{i}']) for i in range(count)] == list(state.position)
        assert row['header.stamp'] == exact_seconds(state.header.stamp.secs, state.header.stamp.nsecs)
    tf_rows = list(csv.DictReader(open(out / 'tf.csv')))
    assert [len(json.loads(r['transforms'])) for r in tf_rows] == [3, 7, 3, 7, 3, 7]
    long_rows = list(csv.DictReader(open(out / 'tf.transforms.csv')))
    assert len(long_rows) == 30 and long_rows[-1]['child_frame_id'] == 'l6' and long_rows[-1]['row'] == '5'
    status_rows = list(csv.DictReader(open(out / 'mico_arm_driver__fingers__finger_positions__status.csv')))
    kept = [json.loads(r['status_list']) for r in status_rows]
    assert [len(k) for k in kept] == [len(s.status_list) for s in statuses] and kept[-1][69]['text'] == 'goal 69'
    assert 'camera' in result.stdout and (out / 'camera.csv').exists()
