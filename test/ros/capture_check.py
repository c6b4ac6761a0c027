#!/usr/bin/env python3
"""rostest: capture_all.sh --no-camera against the simulated driver, stopped by SIGINT.

The bag must be closed (no .active left), open with rosbag (which reads its
index), be lz4-compressed and hold messages of every arm topic of the 2016
driver: finger position, joint efforts, joint states and tool position, and
the commands sent meanwhile (velocity at 40 Hz, one finger goal). Then
``rosrun lfd_actions export_dataset BAG --format lerobot`` must give a
dataset whose every frame is the bag's: the joint state and tool pose paired
by stamps (nearest within 10 ms), held at 40 fps, and the command in force.
"""
import glob
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import actionlib
import numpy as np
import rosbag
import rospy
import rostest
from geometry_msgs.msg import TwistStamped
from jaco_msgs.msg import SetFingersPositionAction, SetFingersPositionGoal

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'integration'))
from capture_bags import expected_capture  # noqa: E402  (the rules, worked out from the bag's messages)

TOPICS = ('joint_states', 'mico_arm_driver/out/finger_position',
          'mico_arm_driver/out/joint_efforts', 'mico_arm_driver/out/tool_position')
COMMANDS = ('mico_arm_driver/in/cartesian_velocity', 'mico_arm_driver/fingers/finger_positions/goal')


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
            self.drive(1.5)
            time.sleep(1.5)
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
        self.assertEqual(sorted(counts), sorted(TOPICS + COMMANDS))
        for topic in TOPICS:
            self.assertGreater(counts[topic], 40, f'{topic}: {counts[topic]} messages in 3 s at 40 Hz')
        self.assertGreater(counts[COMMANDS[0]], 30)
        self.assertEqual(counts[COMMANDS[1]], 1)
        self.assertNotIn('published nothing', output)
        self.export_reads_back(bags[0])

    def wait_for_subscribers(self, publisher, count, timeout=60.0):
        """Until ``count`` subscribers (the driver and the recorder) are connected to ``publisher``.

        A new publisher's connections are made after it registers; a goal sent before the
        recorder connected was never in the bag (CI, 2026-12-25, on a busy machine).
        """
        deadline = time.monotonic() + timeout
        while publisher.get_num_connections() < count:
            if time.monotonic() > deadline:
                self.fail(f'{publisher.resolved_name}: {publisher.get_num_connections()} of {count} '
                          f'subscribers connected after {timeout:g} s')
            time.sleep(0.05)

    def drive(self, seconds):
        """Up at 3 cm/s for ``seconds`` at 40 Hz, and the fingers closed half way meanwhile."""
        fingers = actionlib.SimpleActionClient('/mico_arm_driver/fingers/finger_positions',
                                               SetFingersPositionAction)
        self.assertTrue(fingers.wait_for_server(rospy.Duration(10)))
        publisher = rospy.Publisher('/mico_arm_driver/in/cartesian_velocity', TwistStamped, queue_size=10)
        self.wait_for_subscribers(fingers.action_client.pub_goal, 2)
        self.wait_for_subscribers(publisher, 2)
        rate = rospy.Rate(40)
        for tick in range(int(seconds * 40)):
            twist = TwistStamped()
            twist.header.stamp = rospy.Time.now()
            twist.twist.linear.z = 0.03
            publisher.publish(twist)
            if tick == 10:
                goal = SetFingersPositionGoal()
                goal.fingers.finger1 = goal.fingers.finger2 = 3600.0
                fingers.send_goal(goal)
            rate.sleep()

    def export_reads_back(self, bag_path):
        import pyarrow.parquet as pq
        out = os.path.join(self.directory, 'dataset')
        done = subprocess.run(['rosrun', 'lfd_actions', 'export_dataset', bag_path, '--format', 'lerobot',
                               '-o', out, '--task', 'lift'], capture_output=True, text=True, timeout=120)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn('action: commands', done.stdout)
        data = {k: np.array(v) for k, v in
                pq.read_table(os.path.join(out, 'data', 'chunk-000', 'file-000.parquet')).to_pydict().items()}
        index, state, action, _ = expected_capture(bag_path)
        self.assertEqual(data['sample_index'].tolist(), index.tolist())
        self.assertTrue(np.array_equal(data['observation.state'], state.astype(np.float32)))
        self.assertTrue(np.array_equal(data['action'], action.astype(np.float32)))
        self.assertGreater(int(np.sum(data['action'][:, 2] == np.float32(0.03))), 40)


if __name__ == '__main__':
    rospy.init_node('capture_check')
    rostest.rosrun('lfd_actions', 'capture_check', CaptureTest)
