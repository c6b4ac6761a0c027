#!/usr/bin/env python3
"""rostest: capture_all.sh --no-camera against the simulated driver, stopped by SIGINT.

The bag must be closed (no .active left), open with rosbag (which reads its
index), be lz4-compressed and hold messages of every arm topic of the 2016
driver: finger position, joint efforts, joint states and tool position.
"""
import glob
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import rosbag
import rospy
import rostest

TOPICS = ('joint_states', 'mico_arm_driver/out/finger_position',
          'mico_arm_driver/out/joint_efforts', 'mico_arm_driver/out/tool_position')


def default_sigint():
    # A shell started with SIGINT ignored cannot trap it; whoever started us may ignore it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


class CaptureTest(unittest.TestCase):
    def setUp(self):
        self.directory = tempfile.mkdtemp(prefix='lfd_capture_')

    def tearDown(self):
        shutil.rmtree(self.directory, ignore_errors=True)

    def wait_for_recording(self, timeout=30.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            active = glob.glob(os.path.join(self.directory, 'capture_*.bag.active'))
            if active and os.path.getsize(active[0]) > 4096:
                return
            time.sleep(0.2)
        self.fail('capture_all.sh did not start recording')

    def test_sigint_leaves_an_indexed_bag_of_the_arm_topics(self):
        rospy.wait_for_message('/joint_states', rospy.AnyMsg, 30)
        capture = subprocess.Popen(['rosrun', 'lfd_actions', 'capture_all.sh', '--no-camera',
                                    '-o', self.directory], stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, text=True, preexec_fn=default_sigint)
        try:
            self.wait_for_recording()
            time.sleep(3.0)
            capture.send_signal(signal.SIGINT)
            output, _ = capture.communicate(timeout=60)
        finally:
            if capture.poll() is None:
                capture.kill()
        self.assertEqual(capture.returncode, 0, output)
        self.assertIn('closed cleanly', output)
        self.assertEqual(glob.glob(os.path.join(self.directory, '*.active')), [])
        bags = glob.glob(os.path.join(self.directory, 'capture_*.bag'))
        self.assertEqual(len(bags), 1, output)
        with rosbag.Bag(bags[0]) as bag:  # opening a bag reads its index
            info = bag.get_type_and_topic_info().topics
            counts = {topic.lstrip('/'): info[topic].message_count for topic in info}
            self.assertEqual(bag.get_compression_info().compression, 'lz4')
            self.assertGreater(bag.get_end_time() - bag.get_start_time(), 2.0)
        self.assertEqual(sorted(counts), sorted(TOPICS))
        for topic in TOPICS:
            self.assertGreater(counts[topic], 40, f'{topic}: {counts[topic]} messages in 3 s at 40 Hz')
        self.assertNotIn('published nothing', output)


if __name__ == '__main__':
    rospy.init_node('capture_check')
    rostest.rosrun('lfd_actions', 'capture_check', CaptureTest)
