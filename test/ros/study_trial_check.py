#!/usr/bin/env python3
"""rostest: a trial of study.launch appends its one row to the trials file, as expected.

Checks that the scene's objects are published (``~objects`` and TF), then waits
for the row and checks it: who, which controller and task, trial 1,
success as ``~success`` says, its seconds (within the time limit, and the
limit itself for a failure), the operator, and the extras: inputs, grasps,
path length, assistance (``~assist``) and input effort. With ``~assist``
blend, the teleop's assistance shows the scene's goals.
"""
import csv
import os
import time
import unittest

import rospy
import rostest

from lfd_actions.study.trials_file import HEADER


class StudyTrialCheck(unittest.TestCase):
    def test_the_assistance_has_the_scenes_goals(self):
        # With ~assist blend the teleop's assistance hears the hand and the objects through the
        # launch's topics and shows the block's grasp among its goals; with none it publishes nothing.
        from visualization_msgs.msg import MarkerArray
        topic = '/xbox_teleop/assist_goals'
        if rospy.get_param('~assist', 'none') == 'none':
            rospy.sleep(2.0)
            self.assertNotIn(topic, [name for name, _ in rospy.get_published_topics()])
            return
        texts = []
        deadline = time.monotonic() + 60.0
        while not any(t.startswith('grasp block_1') for t in texts) and time.monotonic() < deadline:
            message = rospy.wait_for_message(topic, MarkerArray, timeout=60.0)
            texts = [m.text for m in message.markers if m.text]
        self.assertTrue(any(t.startswith('grasp block_1') for t in texts), texts)

    def test_the_objects_are_published_and_in_tf(self):
        from tf2_msgs.msg import TFMessage

        from lfd_actions.msg import SceneObjects
        scene = rospy.wait_for_message('/mico_arm_driver/objects', SceneObjects, timeout=60.0)
        self.assertEqual(scene.names, ['block_1', 'bowl'])
        self.assertEqual(scene.header.frame_id, 'mico_link_base')
        self.assertEqual(len(scene.poses), 2)
        self.assertEqual(len(scene.held), 2)
        frames = {}
        deadline = time.monotonic() + 30.0
        while 'block_1' not in frames and time.monotonic() < deadline:
            message = rospy.wait_for_message('/tf', TFMessage, timeout=30.0)
            frames.update({t.child_frame_id: t for t in message.transforms})
        self.assertIn('block_1', frames)
        self.assertEqual(frames['block_1'].header.frame_id, 'mico_link_base')
        block = [p for n, p in zip(scene.names, scene.poses) if n == 'block_1'][0]
        self.assertAlmostEqual(block.position.z, 0.025, delta=0.003)  # standing on the table

    def test_the_row(self):
        path = rospy.get_param('~trials')
        success = rospy.get_param('~success')
        operator = rospy.get_param('~operator')
        deadline = time.monotonic() + 250.0
        rows = []
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if os.path.exists(path):
                with open(path, encoding='utf-8', newline='') as handle:
                    rows = list(csv.reader(handle))
                if len(rows) >= 2:
                    break
            time.sleep(0.5)
        self.assertEqual(len(rows), 2, f'{path}: expected the header and one row, got {rows}')
        self.assertEqual(tuple(rows[0]), HEADER)
        row = dict(zip(rows[0], rows[1]))
        self.assertEqual((row['participant'], row['task'], row['trial']), ('rostest', 'place_in_bowl', '1'))
        self.assertEqual(row['success'], '1' if success else '0', row)
        self.assertEqual(row['operator'], operator)
        self.assertEqual(row['assist'], rospy.get_param('~assist', 'none'))
        seconds, limit = float(row['seconds']), float(row['time_limit'])
        if success:
            self.assertEqual(row['controller'], 'xbox360')
            self.assertTrue(5.0 < seconds < limit, row)
            self.assertGreater(int(row['inputs']), 50)
            # One grasp places the block; on a busy machine the scripted operator may
            # miss and grasp again, as a person would (each counted).
            self.assertGreaterEqual(int(row['grasps']), 1, row)
            self.assertGreater(float(row['path_length']), 0.3)
            self.assertTrue(0.0 < float(row['input_effort']) < 3 * seconds, row)
        else:
            self.assertEqual(row['controller'], 'kinova_joystick')
            self.assertEqual(seconds, limit)
            self.assertEqual((row['inputs'], row['grasps'], row['path_length'], row['input_effort']),
                             ('0', '0', '0.000', '0.00'))
        os.unlink(path)


if __name__ == '__main__':
    rospy.init_node('study_trial_check')
    rostest.rosrun('lfd_actions', 'study_trial_check', StudyTrialCheck)
