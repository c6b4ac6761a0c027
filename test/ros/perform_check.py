#!/usr/bin/env python3
"""rostest: perform_action against the simulated arm (perform.test, perform_reposition.test) or with no arm at
all (perform_no_driver.test).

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
# s (simulated) from the cancel to the zero command, "at once": this side reads both
# times from /clock, which ticks at the driver's 40 Hz, so a zero sent at once can
# read as 50 ms late on a busy machine (a fresh-clone run: 50.000000000004 ms)
ZERO_WITHIN = 0.1
STILL_TRAVEL = 0.002  # m over the 0.5 s after STOP_WITHIN


class PerformCheck(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.poses = []       # (stamp, position)
        self.commands = []    # (receive time, callerid, twist values)
        self.feedback = []    # (receive time, index, repositioning, progress)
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

    def on_feedback(self, feedback):
        with self.lock:
            self.feedback.append((rospy.get_time(), feedback.index, feedback.repositioning, feedback.progress))

    def run_goal(self, goal, timeout=120.0):
        self.client.send_goal(goal, feedback_cb=self.on_feedback)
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
        result = self.cancel('cancel')
        self.assertFalse(result.success)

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
        self.take_over()

    def take_over(self):
        """The operator commands the arm during the goal under way: aborted, a zero at once, the arm
        still; its result."""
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
        return result

    def check_reposition(self):
        """Lifts one after another from home: the hand soon reaches the top of the reach, and a lift is
        performed after a move to where it fits, reported as such, named lift by the classifier."""
        self.home()
        state, result = self.run_goal(PerformActionGoal(primitives=['lift', 'lift', 'lift']), timeout=180.0)
        for outcome in result.outcomes:
            print(f'{outcome.label}: {outcome.message} (recognized {outcome.recognized}); repositioned '
                  f'{outcome.repositioned}, {100 * outcome.reposition_distance:.0f} cm '
                  f'in {outcome.reposition_seconds:.1f} s')
        print(f'result: {result.message}; recognized {result.recognized}')
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.message)
        moved = [k for k, outcome in enumerate(result.outcomes) if outcome.repositioned]
        self.assertTrue(moved, 'no lift needed a repositioning')
        self.assertIn('after repositioning', result.message)
        samples = result.performed.samples
        for k, outcome in enumerate(result.outcomes):
            self.assertEqual(outcome.recognized, 'lift', f'lift {k + 1}: {outcome.message}')
            self.assertLess(outcome.tracking_error_max, 0.005)
        self.assertEqual(result.recognized, 'lift|lift|lift')
        for k in moved:
            outcome = result.outcomes[k]
            self.assertIn('repositioned first', outcome.message)
            self.assertGreater(outcome.reposition_distance, 0.015)
            self.assertGreater(outcome.reposition_seconds, 0.5)
            # its samples are apart from the primitive's: they end where the primitive's begin
            self.assertLess(outcome.reposition_start_index, outcome.reposition_end_index)
            self.assertLessEqual(outcome.reposition_end_index, outcome.start_index)
            if k:
                self.assertLessEqual(result.outcomes[k - 1].end_index, outcome.reposition_start_index)
            before = samples[outcome.reposition_start_index].tool_pose.position
            after = samples[outcome.start_index].tool_pose.position
            travel = np.linalg.norm([after.x - before.x, after.y - before.y, after.z - before.z])
            self.assertAlmostEqual(travel, outcome.reposition_distance, delta=0.01)
            with self.lock:
                flags = [moving for _, index, moving, _ in self.feedback if index == k]
            self.assertTrue(flags and flags[0] and not flags[-1], 'feedback: repositioning, then the lift')

    def check_reposition_cancel(self):
        """A cancel while the hand moves to a primitive's start: a zero at once, the arm still."""
        self.home()
        with self.lock:
            self.feedback.clear()
        self.client.send_goal(PerformActionGoal(primitives=['lift', 'lift', 'lift']), feedback_cb=self.on_feedback)
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and not rospy.is_shutdown():
            with self.lock:
                moving = [p for _, _, flag, p in self.feedback if flag]
            if len(moving) > 5 and moving[-1] > 0.1:
                break
            if self.client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE):
                self.fail(f'the goal ended before a repositioning: {self.client.get_result().message}')
            time.sleep(0.01)
        else:
            self.fail('no repositioning under way')
        result = self.cancel('cancel while repositioning')
        self.assertIn('stopped while repositioning: cancelled', result.message)

    def cancel(self, what):
        """Cancel the goal under way: preempted, a zero at once, the arm still; its result."""
        cancelled = rospy.get_time()
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(30.0)))
        result = self.client.get_result()
        print(f'{what}: state {self.client.get_state()}, {result.message}')
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.assert_zero_then_still(cancelled, what)
        return result

    def home(self):
        from jaco_msgs.srv import HomeArm
        home = rospy.ServiceProxy(f'{ARM}/in/home_arm', HomeArm)
        home.wait_for_service(30.0)
        home()
        self.wait_sim(1.0)

    def check_no_driver(self):
        _, result = self.run_goal(PerformActionGoal(primitives=['lift']), timeout=30.0)
        print(f'no driver: {result.message}')
        self.assertFalse(result.success)
        self.assertIn('no driver', result.message)

    def start_sweep(self):
        """A sweep from home: each check starts from the same pose (not where the last one left it)."""
        self.home()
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
