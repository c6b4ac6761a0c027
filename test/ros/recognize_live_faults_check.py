#!/usr/bin/env python3
"""rostest: recognize_live survives bad input and an empty dataset, and recovers.

This checker plays the 2016 driver (joint_states and out/tool_position, from
a stored demonstration) next to recognize_live and classify_action, both on
a dataset file that does not exist yet. It checks that the node starts and
says why it is idle, ignores foreign joint names, NaN samples, stamps out of
order and joint states without a tool pose (with throttled warnings, still
publishing), says so when the stream stops, and names parts once a
demonstration is confirmed through classify_action.
"""
import os
import time
import unittest

import rospkg
import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import JointState

from lfd_actions.dataset import JOINT_NAMES, read_dataset
from lfd_actions.live.recogniser import EMPTY_DATASET
from lfd_actions.msg import LiveRecognition
from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest, ConfirmAction, ConfirmActionRequest

RATE = 40.0


class FaultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.states, cls.warnings = [], []
        rospy.Subscriber('recognize_live/state', LiveRecognition, cls.states.append)
        rospy.Subscriber('/rosout', Log, lambda m: cls.warnings.append(m.msg)
                         if m.name.endswith('recognize_live') and m.level >= Log.WARN else None)
        cls.joints = rospy.Publisher('joint_states', JointState, queue_size=50)
        cls.poses = rospy.Publisher('mico_arm_driver/out/tool_position', PoseStamped, queue_size=50)
        path = os.path.join(rospkg.RosPack().get_path('lfd_actions'), 'data', 'default_demonstrations.csv')
        cls.demo = next(d for d in read_dataset(path) if d.label == 'lift')
        cls.dataset = rospy.get_param('/faults_test/dataset')

    def wait(self, condition, timeout=30.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if self.states and condition(self.states[-1]):
                return self.states[-1]
            time.sleep(0.05)
        self.fail(f'timed out; last state {self.states[-1] if self.states else None}')

    def send(self, row, names=JOINT_NAMES, pose=True, stamp=None):
        stamp = stamp or rospy.Time.now()
        joints = JointState(name=list(names), position=list(row[1:25:3]), velocity=list(row[2:25:3]),
                            effort=list(row[3:25:3]))
        joints.header.stamp = stamp
        self.joints.publish(joints)
        if pose:
            message = PoseStamped()
            message.header.stamp, message.header.frame_id = stamp, 'mico_link_base'
            p, q = message.pose.position, message.pose.orientation
            p.x, p.y, p.z = row[25:28]
            q.x, q.y, q.z, q.w = row[28:32]
            self.poses.publish(message)

    def play(self, rows, **kwargs):
        for row in rows:
            self.send(row, **kwargs)
            time.sleep(1.0 / RATE)

    def samples_now(self):
        time.sleep(0.3)  # an update or more after the last message
        return self.states[-1].samples

    def test_faults_and_recovery(self):
        rows = self.demo.samples
        state = self.wait(lambda s: True)
        self.assertEqual((state.label, state.reason, state.dataset_size), ('idle', EMPTY_DATASET, 0))
        self.play(rows[:20])
        before = self.samples_now()
        self.assertGreaterEqual(before, 10)
        self.assertEqual(self.states[-1].reason, EMPTY_DATASET)

        # Short bursts of bad input, each followed by one good sample (a longer silence than
        # ~live max_gap would start the stream afresh): only the good ones count.
        foreign = [name.replace('mico_', 'ur5_') for name in JOINT_NAMES]
        nan = rows[60].copy()
        nan[4] = float('nan')
        old = rospy.Time.now() - rospy.Duration(5.0)
        bursts = [lambda: self.play(rows[20:30], names=foreign),
                  lambda: self.play([nan] * 10),
                  lambda: [self.send(rows[61], stamp=old) for _ in range(5)],   # out of order
                  lambda: self.play(rows[62:72], pose=False)]                   # no tool pose
        for number, burst in enumerate(bursts, start=1):
            burst()
            self.send(rows[72 + number])
            self.assertEqual(self.samples_now(), before + number)
        self.assertTrue(any('joint states ignored' in w for w in self.warnings), self.warnings)
        self.assertTrue(any('NaN' in w for w in self.warnings), self.warnings)
        self.assertTrue(any('out of order' in w for w in self.warnings), self.warnings)
        self.assertLessEqual(sum('joint states ignored' in w for w in self.warnings), 2)  # throttled

        # A confirmed demonstration (classify_action appends it to the shared file) is learned.
        rospy.wait_for_service('classify_action', timeout=60.0)
        classify = rospy.ServiceProxy('classify_action', ClassifyAction)
        confirm = rospy.ServiceProxy('confirm_action', ConfirmAction)
        answer = classify(ClassifyActionRequest(demonstration=demonstration_to_msg(self.demo)))
        self.assertFalse(answer.success)
        self.assertTrue(confirm(ConfirmActionRequest(label='lift', id=answer.id)).success)
        self.assertTrue(os.path.exists(self.dataset))
        self.wait(lambda s: s.dataset_size == 1, timeout=15.0)
        self.play(rows)
        self.assertIn('lift', {s.label for s in self.states[-len(rows) // 4:]})
        # The stream stopped: idle, and why.
        self.wait(lambda s: 'no samples for' in s.reason and s.label == 'idle', timeout=10.0)


if __name__ == '__main__':
    rospy.init_node('faults_check')
    rostest.rosrun('lfd_actions', 'recognize_live_faults_check', FaultsTest)
