#!/usr/bin/env python3
"""rostest: publish Demonstration messages and check what arrives."""
import threading
import unittest

import numpy as np
import rospy
import rostest

from lfd_actions.dataset import read_dataset
from lfd_actions.msg import Demonstration as DemonstrationMsg
from lfd_actions.nodes.conversions import demonstration_from_msg, demonstration_to_msg


class DemonstrationTopicTest(unittest.TestCase):
    def test_demonstrations_arrive_intact(self):
        demos = read_dataset(rospy.get_param('~dataset')).demonstrations[:3]
        received = []
        done = threading.Event()

        def on_message(message):
            received.append(message)
            if len(received) == len(demos):
                done.set()

        rospy.Subscriber('demonstration', DemonstrationMsg, on_message)
        publisher = rospy.Publisher('demonstration', DemonstrationMsg, queue_size=10)
        deadline = rospy.Time.now() + rospy.Duration(10)
        while publisher.get_num_connections() == 0 and rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        for demo in demos:
            publisher.publish(demonstration_to_msg(demo))
        self.assertTrue(done.wait(20), f'only {len(received)} of {len(demos)} arrived')
        for demo, message in zip(demos, received):
            self.assertEqual(message.header.frame_id, 'mico_link_base')
            again = demonstration_from_msg(message)
            self.assertEqual(again.label, demo.label)
            self.assertEqual(len(again), len(demo))
            # times travel as integer nanoseconds; everything else exactly
            np.testing.assert_allclose(again.times, demo.times, rtol=0, atol=1e-6)
            np.testing.assert_array_equal(again.samples[:, 1:], demo.samples[:, 1:])

    def test_wrong_joint_count_is_refused(self):
        demo = read_dataset(rospy.get_param('~dataset')).demonstrations[0]
        message = demonstration_to_msg(demo)
        message.joint_names = message.joint_names[:6]
        with self.assertRaisesRegex(ValueError, 'expected 8 joints'):
            demonstration_from_msg(message)


if __name__ == '__main__':
    rospy.init_node('demonstration_topic_check')
    rostest.rosrun('lfd_actions', 'demonstration_topic', DemonstrationTopicTest)
