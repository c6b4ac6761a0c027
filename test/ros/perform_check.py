#!/usr/bin/env python3
"""rostest: perform_action against the simulated arm (perform.test) or with no arm at all (perform_no_driver.test).

Private parameters: ``checks``, which of the checks below to run, in that
order. Everything is timed on the simulation's clock (the stamps of what the
simulator publishes), so a loaded machine slows the run but does not change
the figures; each check prints what it measured.
"""
import threading
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseStamped, TwistStamped

from lfd_actions.msg import Demonstration, DemonstrationSample, PerformActionAction, PerformActionGoal

ARM = '/mico_arm_driver'
STOP_WITHIN = 0.3   # s from the cancel to a still arm
ZERO_WITHIN = 0.05  # s from the cancel to the zero command ("at once": before the next tick)
STILL_TRAVEL = 0.002  # m over the 0.5 s after STOP_WITHIN


class PerformCheck(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.poses = []       # (stamp, position)
        self.commands = []    # (receive time, callerid, twist values)
        rospy.Subscriber(f'{ARM}/out/tool_position', PoseStamped, self.on_pose)
        rospy.Subscriber(f'{ARM}/in/cartesian_velocity', TwistStamped, self.on_command)
        self.operator = rospy.Publisher(f'{ARM}/in/cartesian_velocity', TwistStamped, queue_size=1)
        self.client = actionlib.SimpleActionClient('/perform_action', PerformActionAction)
        self.assertTrue(self.client.wait_for_server(rospy.Duration(60.0)), 'no perform_action server')

    def on_pose(self, message):
        p = message.pose.position
        with self.lock:
            self.poses.append((message.header.stamp.to_sec(), np.array([p.x, p.y, p.z])))

    def on_command(self, message):
        t, a = message.twist.linear, message.twist.angular
        with self.lock:
            self.commands.append((rospy.get_time(), message._connection_header.get('callerid', ''),
                                  (t.x, t.y, t.z, a.x, a.y, a.z)))

    def run_goal(self, goal, timeout=120.0):
        self.client.send_goal(goal)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(timeout)), 'no result in time')
        return self.client.get_state(), self.client.get_result()

    def wait_for_the_arm(self, span=1.0, timeout=60.0):
        """Tool poses over ``span`` s of the arm's clock first, as its operator would wait for
        the arm: until its first pose the server answers every goal "no driver" (on a loaded
        machine the server came up first, and a bad goal got that answer instead of its own)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end and not rospy.is_shutdown():
            with self.lock:
                if self.poses and self.poses[-1][0] - self.poses[0][0] >= span:
                    return
            time.sleep(0.05)
        self.fail(f'no tool poses over {span} s of the arm\'s clock within {timeout} s')

    def wait_sim(self, seconds):
        end = rospy.get_time() + seconds
        while rospy.get_time() < end and not rospy.is_shutdown():
            rospy.sleep(0.02)

    def travel(self, start, end):
        with self.lock:
            inside = [p for t, p in self.poses if start <= t <= end]
        self.assertGreater(len(inside), 2, f'no tool poses between {start:.2f} and {end:.2f}')
        return float(np.max(np.linalg.norm(np.array(inside) - inside[0], axis=1)))

    def assert_still_after(self, moment, what):
        self.wait_sim(STOP_WITHIN + 0.6)
        moved = self.travel(moment + STOP_WITHIN, moment + STOP_WITHIN + 0.5)
        print(f'{what}: the tool moved {1000 * moved:.2f} mm in the 0.5 s from {STOP_WITHIN} s after')
        self.assertLess(moved, STILL_TRAVEL, f'{what}: the arm is not still {STOP_WITHIN} s after')

    def ours_after(self, moment):
        with self.lock:
            return [(t, v) for t, caller, v in self.commands if t >= moment and caller == '/perform_action']

    # --- the checks --------------------------------------------------------------------

    def check_bad_input(self):
        nan_demo = Demonstration(label='lift', joint_names=[])
        for k in range(5):
            sample = DemonstrationSample(position=[0.0] * 8, velocity=[0.0] * 8, effort=[0.0] * 8)
            sample.stamp = rospy.Time(1 + k)
            sample.tool_pose.position.x = float('nan')
            sample.tool_pose.orientation.w = 1.0
            nan_demo.samples.append(sample)
        far = PerformActionGoal(primitives=['lift'], use_goal_pose=True)
        far.goal_pose.position.x, far.goal_pose.position.z, far.goal_pose.orientation.w = 2.0, 0.3, 1.0
        cases = [('unknown label', PerformActionGoal(primitives=['juggle']), 'no stored demonstrations'),
                 ('no primitives', PerformActionGoal(), 'no primitives'),
                 ('NaN demonstration', PerformActionGoal(demonstration=nan_demo), 'NaN'),
                 ('goal pose out of reach', far, 'out of reach'),
                 ('speed', PerformActionGoal(primitives=['lift'], speed_scale=-1.0), 'speed_scale')]
        for name, goal, expected in cases:
            started = rospy.get_time()
            _, result = self.run_goal(goal)
            print(f'{name}: success {result.success}, message: {result.message}')
            self.assertFalse(result.success, name)
            self.assertIn(expected, result.message, name)
            moving = [v for _, v in self.ours_after(started) if any(x != 0.0 for x in v)]
            self.assertEqual(moving, [], f'{name}: the server sent non-zero commands')
        self.assert_still_after(rospy.get_time(), 'after the bad goals')

    def check_perform(self):
        state, result = self.run_goal(PerformActionGoal(primitives=['lift']))
        print(f'lift: {result.message}, tracking {1000 * result.tracking_error_rms:.2f} mm rms, '
              f'{1000 * result.tracking_error_max:.2f} mm max, {len(result.performed.samples)} samples')
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        self.assertTrue(result.success)
        self.assertEqual(result.performed.label, 'lift')
        self.assertGreater(len(result.performed.samples), 40)
        self.assertLess(result.tracking_error_max, 0.02)
        rise = result.performed.samples[-1].tool_pose.position.z - result.performed.samples[0].tool_pose.position.z
        self.assertGreater(rise, 0.05, 'a lift must rise')

    def check_cancel(self):
        self.start_sweep()
        cancelled = rospy.get_time()
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(30.0)))
        result = self.client.get_result()
        print(f'cancel: state {self.client.get_state()}, {result.message}')
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.assertFalse(result.success)
        self.assert_zero_then_still(cancelled, 'cancel')

    def check_preempt(self):
        self.start_sweep()
        second = actionlib.SimpleActionClient('/perform_action', PerformActionAction)
        second.wait_for_server(rospy.Duration(10.0))
        second.send_goal(PerformActionGoal(primitives=['grasp']))
        self.assertTrue(self.client.wait_for_result(rospy.Duration(30.0)))
        print(f'preempted: state {self.client.get_state()}, {self.client.get_result().message}')
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.assertTrue(second.wait_for_result(rospy.Duration(60.0)))
        print(f'the second goal: {second.get_result().message}')
        self.assertEqual(second.get_state(), GoalStatus.SUCCEEDED)

    def check_operator(self):
        self.start_sweep()
        took_over = rospy.get_time()
        message = TwistStamped()
        message.header.stamp = rospy.Time.now()
        message.twist.linear.z = 0.05
        self.operator.publish(message)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(30.0)))
        result = self.client.get_result()
        print(f'operator: state {self.client.get_state()}, {result.message}')
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIn('operator', result.message)
        zero = TwistStamped()
        zero.header.stamp = rospy.Time.now()
        self.operator.publish(zero)  # the operator lets go
        self.assert_zero_then_still(took_over, 'operator')

    def check_no_driver(self):
        _, result = self.run_goal(PerformActionGoal(primitives=['lift']), timeout=30.0)
        print(f'no driver: {result.message}')
        self.assertFalse(result.success)
        self.assertIn('no driver', result.message)

    def start_sweep(self):
        """A sweep from home: each check starts from the same pose (not where the last one left it)."""
        from jaco_msgs.srv import HomeArm
        home = rospy.ServiceProxy(f'{ARM}/in/home_arm', HomeArm)
        home.wait_for_service(30.0)
        home()
        self.wait_sim(1.0)
        self.client.send_goal(PerformActionGoal(primitives=['sweep']))
        self.wait_moving()

    def wait_moving(self):
        deadline = rospy.get_time() + 20.0
        while rospy.get_time() < deadline:
            with self.lock:
                if len(self.poses) > 10 and np.linalg.norm(self.poses[-1][1] - self.poses[-10][1]) > 0.005:
                    return
            if self.client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                result = self.client.get_result()
                self.fail(f'the goal ended before the arm moved: {result.message if result else "no result"}')
            rospy.sleep(0.02)
        self.fail('the arm did not start moving')

    def assert_zero_then_still(self, moment, what):
        self.wait_sim(0.2)
        ours = self.ours_after(moment)
        zeros = [t for t, v in ours if all(x == 0.0 for x in v)]
        self.assertTrue(zeros, f'{what}: no zero command')
        print(f'{what}: zero command {1000 * (zeros[0] - moment):.0f} ms after')
        self.assertLess(zeros[0] - moment, ZERO_WITHIN)
        later = [v for t, v in ours if t > zeros[0] and any(x != 0.0 for x in v)]
        self.assertEqual(later, [], f'{what}: non-zero commands after the zero')
        self.assert_still_after(moment, what)

    def test_perform(self):
        checks = rospy.get_param('~checks')
        if 'no_driver' not in checks:
            self.wait_for_the_arm()
        for name in checks:
            getattr(self, 'check_' + name)()


if __name__ == '__main__':
    rospy.init_node('perform_check')
    rostest.rosrun('lfd_actions', 'perform_check', PerformCheck)
