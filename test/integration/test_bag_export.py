"""The bag exporter's conversions, on real ROS message objects."""
import struct

import numpy as np
import pytest

from lfd_actions.record.bag_export import (
    TopicCsvWriter, cloud_to_array, flatten_message, image_to_array, points_to_pcd, topic_file_name)


@pytest.fixture
def messages(ros_workspace):
    import genpy
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState, PointCloud2, PointField
    return genpy, PoseStamped, JointState, PointCloud2, PointField


def test_flatten_names_nested_fields_and_converts_times(messages):
    genpy, PoseStamped, JointState, _, _ = messages
    state = JointState(name=['a', 'b'], position=[1.0, 2.0], velocity=[], effort=[0.5, 0.25])
    state.header.stamp = genpy.Time(12, 500000000)
    columns = dict(flatten_message(state))
    assert columns['header.stamp'] == pytest.approx(12.5)
    assert columns['name.1'] == 'b' and columns['position.0'] == 1.0 and columns['effort.1'] == 0.25
    pose = PoseStamped()
    pose.pose.orientation.w = 1.0
    assert dict(flatten_message(pose))['pose.orientation.w'] == 1.0


def test_csv_writer_aligns_columns_by_name(messages, tmp_path):
    _, _, JointState, _, _ = messages
    path = tmp_path / 'states.csv'
    with open(path, 'w', newline='') as handle:
        writer = TopicCsvWriter(handle)
        writer.write(1.0, JointState(name=['a', 'b'], position=[1.0, 2.0]))
        writer.write(2.0, JointState(name=['a'], position=[3.0]))
        writer.write(3.0, JointState(name=['a', 'b', 'c'], position=[4.0, 5.0, 6.0]))
    rows = path.read_text().splitlines()
    assert rows[0] == 'bag_time,header.seq,header.stamp,header.frame_id,name.0,name.1,position.0,position.1'
    assert rows[2].endswith(',a,,3.0,')
    assert writer.rows == 3 and writer.dropped == 2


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
