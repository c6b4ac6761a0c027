"""capture_all.sh when the ROS master dies under a running capture.

rosbag keeps recording what it is already connected to; stopped afterwards,
the bag is closed (or, if the recorder died too, reindexed) and the script
says which.
"""
import glob
import os
import signal
import subprocess
import time

from rosmaster import PrivateMaster


def test_roscore_killed_under_a_capture_leaves_a_readable_bag(ros_workspace, tmp_path):
    import rosbag
    master = PrivateMaster()
    publisher = master.start('rostopic', 'pub', '-r', '40', 'joint_states', 'sensor_msgs/JointState',
                             '{name: [mico_joint_1], position: [1.0]}', stdout=subprocess.DEVNULL)
    capture = master.start('rosrun', 'lfd_actions', 'capture_all.sh', '-o', str(tmp_path),
                           '--no-camera', stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 30
        while not glob.glob(str(tmp_path / 'capture_*.bag.active')) and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(2)
        master.stop()  # roscore and its rosout go away, with SIGTERM as on a shutdown
        time.sleep(2)
        capture.send_signal(signal.SIGINT)
        output, _ = capture.communicate(timeout=300)
    finally:
        for process in (publisher, capture):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        master.stop()
    assert capture.returncode == 0, output
    assert 'closed cleanly' in output or 'was not closed cleanly; reindexed into' in output, output
    assert not glob.glob(str(tmp_path / '*.active'))
    bags = glob.glob(str(tmp_path / 'capture_*.bag'))
    assert len(bags) == 1
    with rosbag.Bag(bags[0]) as bag:
        counts = {t.lstrip('/'): i.message_count for t, i in bag.get_type_and_topic_info().topics.items()}
    # it kept recording after the master had gone (2 s before, 2 s after, at 40 Hz)
    assert counts.get('joint_states', 0) > 120, (counts, output)
