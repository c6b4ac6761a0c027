#!/usr/bin/env python3
"""rostest: perform_action's perform_task server against the simulated arm (perform_task.test).

The programs are written by hand (as a person edits one): steps without a
demonstrated path, so each takes the shape of its label's stored
demonstrations, with goals in the frames of the objects the simulator puts
in TF (``block_1``, ``block_2``, ``bowl`` of its default scene). The timing
checks are perform_check's (on the simulation's clock).
"""
import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from lfd_actions.msg import PerformTaskAction, PerformTaskGoal
from perform_check import PerformCheck

DOWN = '[0.7071, 0.7071, 0.0, 0.0]'  # the hand pointing down, as the scripted operator grasps


def step(label, frame, position, fingers='none'):
    return (f'- label: {label}\n  frame: {frame}\n  goal: {{position: {position}, orientation: {DOWN}}}\n'
            f'  fingers: {fingers}\n  duration: 3.0\n  tolerance: {{position: 0.01, orientation: 0.2}}\n')


OVER_BLOCKS = ('task: tour\nsteps:\n' + step('push', 'block_1', '[0.0, 0.0, 0.15]')
               + step('push', 'block_2', '[0.0, 0.0, 0.15]') + step('push', 'block_1', '[0.0, 0.0, 0.15]')
               + step('push', 'block_2', '[0.0, 0.0, 0.15]'))


class PerformTaskCheck(PerformCheck):
    def setUp(self):
        super().setUp()
        self.tasks = actionlib.SimpleActionClient('/perform_task', PerformTaskAction)
        self.assertTrue(self.tasks.wait_for_server(rospy.Duration(60.0)), 'no perform_task server')

    def run_task(self, text, timeout=180.0):
        self.tasks.send_goal(PerformTaskGoal(program=text, source='check.yaml'))
        self.assertTrue(self.tasks.wait_for_result(rospy.Duration(timeout)), 'no result in time')
        return self.tasks.get_state(), self.tasks.get_result()

    def check_task_bad_input(self):
        cases = [('not YAML', 'task: [\n', 'check.yaml:2: not YAML'),
                 ('unknown label', 'task: t\nsteps:\n' + step('juggle', 'block_1', '[0, 0, 0.15]'),
                  "check.yaml:3: step 1: no primitive 'juggle' is known"),
                 ('object not in TF', 'task: t\nsteps:\n' + step('push', 'cup', '[0, 0, 0.15]'),
                  'cup is not in the scene'),
                 ('out of reach', 'task: t\nsteps:\n' + step('lift', 'bowl', '[0, 0, 0.9]'),
                  'step 1 (lift to bowl) is out of reach')]
        for name, text, expected in cases:
            started = rospy.get_time()
            state, result = self.run_task(text)
            print(f'{name}: state {state}, {result.message}')
            self.assertEqual(state, GoalStatus.ABORTED, name)
            self.assertFalse(result.success, name)
            self.assertIn('refused: ', result.message, name)
            self.assertIn(expected, result.message, name)
            moving = [v for _, v in self.ours_after(started) if any(x != 0.0 for x in v)]
            self.assertEqual(moving, [], f'{name}: the server sent non-zero commands')
        self.assert_still_after(rospy.get_time(), 'after the bad programs')

    def check_task_perform(self):
        from tf2_msgs.msg import TFMessage
        frames = {}
        while 'block_1' not in frames:
            frames.update({t.child_frame_id: t for t in rospy.wait_for_message('/tf', TFMessage, 30.0).transforms})
        block = frames['block_1'].transform.translation
        text = 'task: over\nsteps:\n' + step('push', 'block_1', '[0.0, 0.0, 0.15]') + \
            step('lift', 'base', '[0.3, -0.1, 0.3]')
        state, result = self.run_task(text)
        print(f'perform: {result.message}; ' + '; '.join(f'{s.label} to {s.frame}: {s.message}' for s in result.steps))
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        self.assertEqual([s.success for s in result.steps], [True, True])
        over = result.steps[0].goal.position
        np.testing.assert_allclose([over.x, over.y, over.z], [block.x, block.y, block.z + 0.15], atol=0.002)
        with self.lock:
            here = self.poses[-1][1]
        np.testing.assert_allclose(here, [0.3, -0.1, 0.3], atol=0.012)

    def start_tour(self):
        self.home()
        self.tasks.send_goal(PerformTaskGoal(program=OVER_BLOCKS, source='tour.yaml'))
        self.client = self.tasks  # perform_check's wait_moving, cancel and take_over watch this goal
        self.wait_moving()

    def check_task_cancel(self):
        self.start_tour()
        result = self.cancel('cancel')
        self.assertIn('cancelled', result.message)
        self.assertTrue(any(s.message == 'not performed: cancelled' for s in result.steps))

    def check_task_operator(self):
        self.start_tour()
        result = self.take_over()
        self.assertIn('the operator took over', result.message)


if __name__ == '__main__':
    rospy.init_node('perform_task_check')
    rostest.rosrun('lfd_actions', 'perform_task_check', PerformTaskCheck)
