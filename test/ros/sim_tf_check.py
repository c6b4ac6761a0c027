#!/usr/bin/env python3
"""rostest: robot_state_publisher, fed the simulator's joint states, publishes every link."""
import threading
import unittest

import rospy
import rostest
from tf2_msgs.msg import TFMessage
from urdf_parser_py.urdf import URDF


class SimTfTest(unittest.TestCase):
    def test_every_link_has_a_transform(self):
        robot = URDF.from_parameter_server()
        root = robot.get_root()
        expected = {link.name for link in robot.links} - {root}
        seen = set()
        parents = {}
        lock = threading.Lock()

        def on_tf(message):
            with lock:
                for transform in message.transforms:
                    seen.add(transform.child_frame_id)
                    parents[transform.child_frame_id] = transform.header.frame_id

        rospy.Subscriber('/tf', TFMessage, on_tf)
        rospy.Subscriber('/tf_static', TFMessage, on_tf)
        deadline = rospy.Time.now() + rospy.Duration(20)
        while rospy.Time.now() < deadline and not expected <= seen:
            rospy.sleep(0.1)
        with lock:
            self.assertEqual(expected - seen, set(), 'links without a transform')
            # Each transform hangs off the link the URDF names as parent.
            for joint in robot.joints:
                self.assertEqual(parents[joint.child], joint.parent)
        self.assertIn(rospy.get_param('~tool_link'), seen)


if __name__ == '__main__':
    rospy.init_node('sim_tf_check')
    rostest.rosrun('lfd_actions', 'sim_tf_check', SimTfTest)
