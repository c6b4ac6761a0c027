"""capture_all.sh against a real ROS master and real publishers.

(The rostest test/ros/capture.test does the same with the simulator.)
"""
import glob
import os
import signal
import subprocess
import time

import pytest

from rosmaster import PrivateMaster

IMAGE = ('{height: 2, width: 2, encoding: rgb8, step: 6, '
         'data: [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255]}')


@pytest.fixture
def master(ros_workspace):
    master = PrivateMaster()
    publishers = [
        master.start('rostopic', 'pub', '-r', '40', 'joint_states', 'sensor_msgs/JointState',
                     '{name: [mico_joint_1], position: [1.0]}', stdout=subprocess.DEVNULL),
        master.start('rostopic', 'pub', '-r', '5', 'xtion_camera/rgb/image_raw', 'sensor_msgs/Image',
                     IMAGE, stdout=subprocess.DEVNULL),
    ]
    yield master
    for process in publishers:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    master.stop()


def capture(master, directory, *arguments):
    return master.start('rosrun', 'lfd_actions', 'capture_all.sh', '-o', str(directory), *arguments,
                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def wait_for_messages(directory, timeout=120):
    """Until the recording bag exists and has grown past its header."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        active = glob.glob(os.path.join(str(directory), 'capture_*.bag.active'))
        if active and os.path.getsize(active[0]) > 4096:
            return active[0]
        time.sleep(0.2)
    raise AssertionError('no bag is being recorded')


def test_sigint_closes_the_bag_and_reports_it(master, tmp_path):
    import rosbag
    recorder = capture(master, tmp_path)
    wait_for_messages(tmp_path)
    time.sleep(2)
    recorder.send_signal(signal.SIGINT)
    output, _ = recorder.communicate(timeout=300)
    assert recorder.returncode == 0, output
    assert not glob.glob(str(tmp_path / '*.active'))
    bags = glob.glob(str(tmp_path / 'capture_*.bag'))
    assert len(bags) == 1 and 'closed cleanly' in output
    with rosbag.Bag(bags[0]) as bag:  # opening reads the index
        counts = {t.lstrip('/'): i.message_count for t, i in bag.get_type_and_topic_info().topics.items()}
        assert bag.get_compression_info().compression == 'lz4'
    assert counts['joint_states'] > 20 and counts['xtion_camera/rgb/image_raw'] > 0
    # the silent topics are named, not silently missing
    for topic in ('mico_arm_driver/out/tool_position', 'xtion_camera/depth_registered/points'):
        assert f'{topic}   <- published nothing' in output


def test_a_killed_recorder_leaves_a_bag_that_is_reindexed(master, tmp_path):
    recorder = capture(master, tmp_path, '--no-camera')
    wait_for_messages(tmp_path)
    time.sleep(1)
    # the recorder process dies without closing its bag (as when its machine fails)
    subprocess.run(['pkill', '-KILL', '-f', f'record .*-o {tmp_path}/capture'], check=True)
    output, _ = recorder.communicate(timeout=300)
    assert 'was not closed cleanly; reindexed into' in output, output
    assert recorder.returncode == 0
    assert len(glob.glob(str(tmp_path / 'capture_*.bag'))) == 1
    assert not glob.glob(str(tmp_path / '*.active'))


def test_duration_stops_by_itself_and_export_writes_csv_and_png(master, tmp_path):
    recorder = capture(master, tmp_path, '--duration', '3')
    output, _ = recorder.communicate(timeout=300)
    assert recorder.returncode == 0, output
    bag = glob.glob(str(tmp_path / 'capture_*.bag'))[0]
    exported = tmp_path / 'exported'
    result = subprocess.run(['rosrun', 'lfd_actions', 'capture_all.sh', '--export', bag,
                             '-o', str(exported), '--images'], env=master.env,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    header = (exported / 'joint_states.csv').read_text().splitlines()[0]
    assert header.startswith('bag_time,header.seq,header.stamp') and 'position.0' in header
    from PIL import Image
    png = sorted((exported / 'xtion_camera__rgb__image_raw').glob('*.png'))[0]
    assert Image.open(png).getpixel((0, 0)) == (255, 0, 0)
    assert Image.open(png).getpixel((1, 1)) == (255, 255, 255)


@pytest.mark.parametrize('arguments, message', [
    (['--driver', 'ur5'], 'must be jaco or kinova'),
    (['--split-size', 'big'], 'whole number of MB'),
    (['--duration', 'soon'], 'must look like'),
    (['--bogus'], "unknown argument '--bogus'"),
    (['--images'], 'go with --export'),
    (['--export', '/no/such.bag'], 'no such bag'),
])
def test_bad_arguments_get_usage_and_exit_2(ros_workspace, arguments, message):
    result = subprocess.run(['rosrun', 'lfd_actions', 'capture_all.sh', *arguments],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 2
    assert message in result.stderr and '--help' in result.stderr


def test_no_master_is_reported(ros_workspace, tmp_path):
    environment = dict(os.environ, ROS_MASTER_URI='http://localhost:1')
    result = subprocess.run(['rosrun', 'lfd_actions', 'capture_all.sh', '-o', str(tmp_path)],
                            capture_output=True, text=True, timeout=300, env=environment)
    assert result.returncode == 1 and 'no ROS master' in result.stderr
