#!/usr/bin/env python3
"""rostest: the recorder keeps the poses of the TF frames it is told to watch with each demonstration.

``block_1`` and ``bowl`` come from the simulator's TF; ``marker_7`` from this
checker, as an AR marker seen by a camera: ``mico_link_base -> camera_link
-> marker_7``, both static, so the recorder must chain them. ``cup`` is
watched and never published: the stop's answer names it, and the saved
demonstration has the three others, where TF and ``~objects`` put them.
"""
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped, TwistStamped
from std_srvs.srv import Trigger

from lfd_actions.dataset import read_dataset
from lfd_actions.msg import SceneObjects
from lfd_actions.srv import SaveDemonstration

NODE = '/record_demonstration'


def static(parent, child, xyz):
    transform = TransformStamped()
    transform.header.stamp, transform.header.frame_id, transform.child_frame_id = rospy.Time.now(), parent, child
    transform.transform.translation.x, transform.transform.translation.y, transform.transform.translation.z = xyz
    transform.transform.rotation.w = 1.0
    return transform


class RecordObjectsCheck(unittest.TestCase):
    def test_the_watched_frames_are_kept_with_the_demonstration(self):
        broadcaster = tf2_ros.StaticTransformBroadcaster()
        broadcaster.sendTransform([static('mico_link_base', 'camera_link', (0.3, 0.0, 0.8)),
                                   static('camera_link', 'marker_7', (0.1, 0.2, -0.75))])
        for name in ('start', 'stop', 'save'):
            rospy.wait_for_service(f'{NODE}/{name}', 60)
        scene = rospy.wait_for_message('/mico_arm_driver/objects', SceneObjects, timeout=60.0)
        velocity = rospy.Publisher('/mico_arm_driver/in/cartesian_velocity', TwistStamped, queue_size=1)
        time.sleep(2.0)  # the recorder's TF listener hears the static frames
        self.assertTrue(rospy.ServiceProxy(f'{NODE}/start', Trigger)().success)
        end = time.monotonic() + 2.0
        while time.monotonic() < end:  # the hand rises a little: a demonstration of something
            command = TwistStamped()
            command.header.stamp = rospy.Time.now()
            command.twist.linear.z = 0.03
            velocity.publish(command)
            time.sleep(0.025)
        stopped = rospy.ServiceProxy(f'{NODE}/stop', Trigger)()
        print(stopped.message)
        self.assertTrue(stopped.success, stopped.message)
        self.assertIn('objects: block_1, bowl, marker_7 (never seen: cup)', stopped.message)
        saved = rospy.ServiceProxy(f'{NODE}/save', SaveDemonstration)('look', False)
        self.assertTrue(saved.success, saved.message)
        demo = read_dataset(rospy.get_param('~dataset'), strict=True).demonstrations[0]
        self.assertEqual(sorted(demo.objects), ['block_1', 'bowl', 'marker_7'])
        np.testing.assert_allclose(demo.objects['marker_7'].start[0], (0.4, 0.2, 0.05), atol=1e-6)
        block = [p.position for n, p in zip(scene.names, scene.poses) if n == 'block_1'][0]
        np.testing.assert_allclose(demo.objects['block_1'].start[0], (block.x, block.y, block.z), atol=0.002)
        self.assertLessEqual(demo.objects['block_1'].times[0], demo.times[-1])


if __name__ == '__main__':
    rospy.init_node('record_objects_check')
    rostest.rosrun('lfd_actions', 'record_objects_check', RecordObjectsCheck)
