#!/usr/bin/env python3
"""rostest: record.launch on the simulator records, refuses, publishes and saves demonstrations.

A scripted demonstration goes through the driver's velocity topic, as the
pad's commands would; the recorder is driven through its services and its
Joy button. What it saves must be in the dataset file (read strictly), with
its label, the same samples as published on ``demonstrations``, and in its
bag; the classifier started by the launch file must name it.
"""
import os
import shutil
import threading
import time
import unittest

import numpy as np
import rosbag
import rospy
import rostest
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import JointState, Joy
from std_srvs.srv import Trigger

from lfd_actions.dataset import read_dataset
from lfd_actions.msg import Demonstration as DemonstrationMsg
from lfd_actions.nodes.conversions import demonstration_from_msg
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest, SaveDemonstration

NODE = '/record_demonstration'
VELOCITY = '/mico_arm_driver/in/cartesian_velocity'


class RecordTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dataset = rospy.get_param('~dataset')
        cls.min_samples = rospy.get_param('~min_samples')
        cls.published = []
        cls.lock = threading.Lock()
        rospy.Subscriber('/demonstrations', DemonstrationMsg, cls.on_demonstration)
        cls.velocity = rospy.Publisher(VELOCITY, TwistStamped, queue_size=1)
        cls.joy = rospy.Publisher('/joy', Joy, queue_size=10)
        for name in ('start', 'stop', 'save'):
            rospy.wait_for_service(f'{NODE}/{name}', 60)
        cls.start = rospy.ServiceProxy(f'{NODE}/start', Trigger)
        cls.stop = rospy.ServiceProxy(f'{NODE}/stop', Trigger)
        cls.save = rospy.ServiceProxy(f'{NODE}/save', SaveDemonstration)
        cls.joint_stamps = []
        rospy.Subscriber('/joint_states', JointState, cls.on_joint_states)
        rospy.wait_for_message('/joint_states', rospy.AnyMsg, 30)
        deadline = time.monotonic() + 10
        while cls.velocity.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(os.path.dirname(cls.dataset), ignore_errors=True)

    @classmethod
    def on_joint_states(cls, message):
        with cls.lock:
            cls.joint_stamps.append(message.header.stamp.to_sec())

    def joint_states_seen(self):
        with self.lock:
            return len(self.joint_stamps)

    @classmethod
    def on_demonstration(cls, message):
        with cls.lock:
            cls.published.append(message)

    def lines(self):
        return len(read_dataset(self.dataset, strict=True)) if os.path.exists(self.dataset) else 0

    def move(self, z_speed, seconds, samples=0):
        """Twists at the pad's 40 Hz for ``seconds``, and on until the arm has published ``samples``
        joint states since (a simulator that falls behind on a busy machine publishes fewer), then one zero."""
        rate = rospy.Rate(40)
        first = self.joint_states_seen()
        start = time.monotonic()
        end, limit = start + seconds, start + 4 * seconds
        while time.monotonic() < end or (self.joint_states_seen() - first < samples and time.monotonic() < limit):
            message = TwistStamped()
            message.header.stamp = rospy.Time.now()
            message.twist.linear.z = z_speed
            self.velocity.publish(message)
            rate.sleep()
        self.velocity.publish(TwistStamped())

    def wait_published(self, count, timeout=10.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self.lock:
                if len(self.published) >= count:
                    return self.published[count - 1]
            time.sleep(0.05)
        self.fail(f'no demonstration number {count} on /demonstrations')

    def test_a_scripted_lift_is_saved_published_bagged_and_classified(self):
        before, seen = self.lines(), len(self.published)
        self.assertTrue(self.start().success)
        self.move(0.1, 2.5, samples=100)
        stopped = self.stop()
        self.assertTrue(stopped.success, stopped.message)
        self.assertIn('none dropped', stopped.message)  # the simulator pairs every message
        message = self.wait_published(seen + 1)
        self.assertEqual(message.label, '')  # not labelled yet when it stops
        self.assertEqual(message.header.frame_id, 'mico_link_base')
        # the classifier picked it up: an empty request classifies the latest. It
        # reaches the classifier's process on its own: on a busy machine after this one's.
        rospy.wait_for_service('/classify_action', 60)
        classify = rospy.ServiceProxy('/classify_action', ClassifyAction)
        deadline = time.monotonic() + 30.0
        guess = classify(ClassifyActionRequest())
        while not guess.success and 'none has arrived' in guess.message and time.monotonic() < deadline:
            time.sleep(0.1)
            guess = classify(ClassifyActionRequest())
        self.assertTrue(guess.success, guess.message)
        self.assertEqual(guess.label, 'lift')

        saved = self.save(label='lift', bag=True)
        self.assertTrue(saved.success, saved.message)
        self.assertEqual(saved.path, self.dataset)
        self.assertGreater(saved.samples, 80)
        self.assertEqual(self.lines(), before + 1)
        demo = read_dataset(self.dataset, strict=True).demonstrations[-1]
        self.assertEqual(demo.label, 'lift')
        self.assertEqual(len(demo), saved.samples)
        published = demonstration_from_msg(message)
        np.testing.assert_allclose(demo.samples, published.samples, rtol=1e-12, atol=1e-12)
        rise = demo.tool_positions[-1, 2] - demo.tool_positions[0, 2]
        self.assertGreater(rise, 0.15, f'the hand rose {rise:.3f} m')
        # every joint state the arm published meanwhile, at the arm's rate (40 Hz unless the machine is busy)
        with self.lock:
            during = [t for t in self.joint_stamps if demo.times[0] - 1e-6 <= t <= demo.times[-1] + 1e-6]
        self.assertEqual(len(demo), len(during))
        # its own bag: indexed, every paired message, at their stamps
        self.assertTrue(saved.bag_path.endswith('.bag') and os.path.isfile(saved.bag_path))
        with rosbag.Bag(saved.bag_path) as bag:
            topics = bag.get_type_and_topic_info().topics
            self.assertEqual(topics['/joint_states'].message_count, saved.samples)
            self.assertEqual(topics['/mico_arm_driver/out/tool_position'].message_count,
                             saved.samples)
            self.assertAlmostEqual(bag.get_start_time(), demo.times[0], places=6)
        # saved once only
        again = self.save(label='lift', bag=False)
        self.assertFalse(again.success)
        self.assertIn('saved already', again.message)
        self.assertEqual(self.lines(), before + 1)

    def test_refusals_come_with_their_reason(self):
        before = self.lines()
        idle = self.stop()
        self.assertFalse(idle.success)
        self.assertIn('not recording', idle.message)
        self.assertTrue(self.start().success)
        twice = self.start()
        self.assertFalse(twice.success)
        self.assertIn('already recording', twice.message)
        short = self.stop()  # well under min_samples
        self.assertFalse(short.success)
        self.assertIn(f'fewer than the {self.min_samples}', short.message)
        nothing = self.save(label='lift', bag=False)
        self.assertFalse(nothing.success)
        self.assertIn('nothing to save', nothing.message)
        # a bad label is refused and the demonstration waits for a good one
        self.assertTrue(self.start().success)
        self.move(-0.05, 2.0, samples=self.min_samples + 20)
        for label, reason in (('a,b', 'single token'), ('two words', 'whitespace'),
                              ('', 'needs a label')):
            refused = self.save(label=label, bag=False)
            self.assertFalse(refused.success)
            self.assertIn(reason, refused.message)
            self.assertEqual(refused.path, '')
        saved = self.save(label='push', bag=False)
        self.assertTrue(saved.success, saved.message)
        self.assertEqual(saved.bag_path, '')
        dataset = read_dataset(self.dataset, strict=True)
        self.assertEqual(len(dataset), before + 1)
        self.assertEqual(dataset.demonstrations[-1].label, 'push')

    def press(self, pressed):
        message = Joy(axes=[0.0] * 8, buttons=[1 if pressed else 0] + [0] * 10)
        message.header.stamp = rospy.Time.now()
        self.joy.publish(message)

    def test_the_pad_button_starts_and_stops_despite_bounces(self):
        deadline = time.monotonic() + 10
        while self.joy.get_num_connections() < 2 and time.monotonic() < deadline:  # recorder, teleop
            time.sleep(0.05)
        seen = len(self.published)
        for pressed in (True, False, True, False):  # a press that bounces
            self.press(pressed)
            time.sleep(0.05)
        self.move(0.05, 2.0, samples=self.min_samples + 20)
        for pressed in (True, True, False):  # a press, repeated while held
            self.press(pressed)
            time.sleep(0.05)
        message = self.wait_published(seen + 1)
        duration = (message.samples[-1].stamp - message.samples[0].stamp).to_sec()
        self.assertGreater(duration, 1.5, 'the bounce stopped the recording early')
        self.assertIn('not recording', self.stop().message)  # the hold did not start it again
        saved = self.save(label='lift', bag=False)
        self.assertTrue(saved.success, saved.message)
        self.assertEqual(saved.samples, len(message.samples))


if __name__ == '__main__':
    rospy.init_node('record_check')
    rostest.rosrun('lfd_actions', 'record_check', RecordTest)
