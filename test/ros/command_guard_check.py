#!/usr/bin/env python3
"""rostest: command_guard in front of the simulated driver, fed stamped commands and requests.

``command_guard.test`` runs ``sim.launch`` on simulated time and
``command_guard``; this node plays a remote operator whose clock is off, a
late finger goal and a late home request, then a fresh operator. Everything
is judged in the simulation's seconds. Private parameter ``driver``.
"""
import importlib
import re
import threading
import unittest

import actionlib
import numpy as np

import rospy
import rostest
from actionlib_msgs.msg import GoalID, GoalStatus, GoalStatusArray
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, TwistStamped

from lfd_actions.arm import driver_profiles
from lfd_actions.srv import StampedHome

GUARD = '/command_guard'
RATE = 40.0   # Hz, as the teleop sends to the 2016 driver
STILL = 0.003  # m


class Stream:
    """Every message on a topic, with the simulated time it arrived."""

    def __init__(self, topic, kind):
        self.lock = threading.Lock()
        self.items = []
        self.subscriber = rospy.Subscriber(topic, kind, self.on_message, queue_size=500)

    def on_message(self, message):
        with self.lock:
            self.items.append((rospy.get_time(), message))

    def since(self, start):
        with self.lock:
            return [m for t, m in self.items if t >= start]


class CommandGuardTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.profile = driver_profiles.profile(rospy.get_param('~driver', 'jaco'))
        node = '/' + cls.profile.node_name
        cls.msgs = importlib.import_module(
            ('jaco_msgs' if cls.profile.generation == 'jaco' else 'kinova_msgs') + '.msg')
        cls.poses = Stream(f'{node}/{cls.profile.tool_pose_topic}', PoseStamped)
        cls.fingers = Stream(f'{node}/{cls.profile.finger_topic}', cls.msgs.FingerPosition)
        cls.diagnostics = Stream('/diagnostics', DiagnosticArray)
        cls.statuses = Stream(f'{GUARD}/finger_positions/status', GoalStatusArray)
        cls.commands = rospy.Publisher(f'{GUARD}/cartesian_velocity', TwistStamped, queue_size=10)
        cls.goals = rospy.Publisher(f'{GUARD}/finger_positions/goal',
                                    cls.msgs.SetFingersPositionActionGoal, queue_size=10)
        rospy.wait_for_service(f'{GUARD}/home_arm', 60.0)
        cls.home = rospy.ServiceProxy(f'{GUARD}/home_arm', StampedHome)
        cls.client = actionlib.SimpleActionClient(f'{GUARD}/finger_positions',
                                                  cls.msgs.SetFingersPositionAction)
        assert cls.client.wait_for_server(rospy.Duration(60.0)), 'no fingers action on the guard'
        deadline = rospy.get_time() + 60.0
        while (cls.commands.get_num_connections() == 0 or cls.goals.get_num_connections() == 0
               or not cls.poses.since(0) or not cls.fingers.since(0)) \
                and rospy.get_time() < deadline:
            rospy.sleep(0.05)
        assert cls.commands.get_num_connections() > 0, 'the guard never subscribed'
        while rospy.get_time() < 5.0:   # stamps 3 s in the past must stay positive
            rospy.sleep(0.1)

    def send(self, seconds, offset=0.0, velocity=(0.0, 0.1, 0.0)):
        """Commands at RATE for ``seconds``, stamped ``offset`` s off the simulated clock."""
        rate = rospy.Rate(RATE)
        end = rospy.get_time() + seconds
        while rospy.get_time() < end and not rospy.is_shutdown():
            message = TwistStamped()
            message.header.stamp = rospy.Time.now() + rospy.Duration(offset)
            message.twist.linear.x, message.twist.linear.y, message.twist.linear.z = velocity
            self.commands.publish(message)
            rate.sleep()

    def position(self):
        p = self.poses.since(0)[-1].pose.position
        return np.array([p.x, p.y, p.z])

    def finger(self):
        return self.fingers.since(0)[-1].finger1

    def guard_status(self, since):
        return [s for array in self.diagnostics.since(since) for s in array.status
                if s.name == GUARD]

    def test_1_clock_offset_is_reported_and_nothing_moves(self):
        for offset in (-2.0, 1.5):   # the operator's clock behind, then ahead
            start, before = rospy.get_time(), self.position()
            self.send(2.0, offset=offset)
            rospy.sleep(0.5)
            travel = np.linalg.norm(self.position() - before)
            errors = [s for s in self.guard_status(start) if s.level == DiagnosticStatus.ERROR]
            print(f'[command_guard] offset {offset:+g} s: tool moved {travel * 1000:.2f} mm; '
                  f'reported: {errors[-1].message if errors else None!r}', flush=True)
            self.assertLess(travel, STILL)
            self.assertTrue(errors, f'no ERROR on /diagnostics for a clock {offset:+g} s off')
            values = {v.key: v.value for v in errors[-1].values}
            self.assertAlmostEqual(float(values['clock_offset']), -offset, delta=0.1)
            self.assertIn('clock', errors[-1].message)
            self.assertIn('chrony', errors[-1].message)

    def test_2_fresh_commands_move_the_arm_and_the_report_clears(self):
        before = self.position()
        self.send(1.0)
        travel = np.linalg.norm(self.position() - before)
        print(f'[command_guard] fresh commands: tool moved {travel * 1000:.1f} mm', flush=True)
        self.assertGreater(travel, 0.03)
        rospy.sleep(2.5)   # the guard's report stays for 2 s after the last refusal
        since = rospy.get_time()
        rospy.sleep(1.5)
        statuses = self.guard_status(since)
        self.assertTrue(statuses and statuses[-1].level == DiagnosticStatus.OK, statuses)

    def assert_age_near(self, text, age):
        """The refusal names the request's age: each node's simulated clock lags /clock a little."""
        found = re.search(r'sent (\d+\.\d+) s ago', text)
        self.assertIsNotNone(found, text)
        self.assertAlmostEqual(float(found.group(1)), age, delta=0.2, msg=text)

    def test_3_a_late_finger_goal_is_rejected_a_fresh_one_runs(self):
        closed = self.finger()
        goal = self.msgs.SetFingersPositionActionGoal()
        goal.header.stamp = rospy.Time.now() - rospy.Duration(3.0)
        goal.goal_id = GoalID(stamp=goal.header.stamp, id='late-finger-goal')
        goal.goal.fingers = self.msgs.FingerPosition(self.profile.finger_open,
                                                     self.profile.finger_open, 0.0)
        start = rospy.get_time()
        self.goals.publish(goal)
        deadline = start + 10.0
        verdict = None
        while verdict is None and rospy.get_time() < deadline:
            for array in self.statuses.since(start):
                for status in array.status_list:
                    if status.goal_id.id == 'late-finger-goal' and status.status != GoalStatus.PENDING:
                        verdict = status
            rospy.sleep(0.05)
        self.assertIsNotNone(verdict, 'the guard never answered the late finger goal')
        self.assertEqual(verdict.status, GoalStatus.REJECTED, verdict)
        self.assert_age_near(verdict.text, 3.0)
        rospy.sleep(1.0)
        self.assertAlmostEqual(self.finger(), closed, delta=50)   # the late goal did nothing
        fresh = self.msgs.SetFingersPositionGoal()
        fresh.fingers = self.msgs.FingerPosition(self.profile.finger_open, self.profile.finger_open,
                                                 0.0)
        self.client.send_goal(fresh)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(20.0)))
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED)
        span = self.profile.finger_closed - self.profile.finger_open
        self.assertAlmostEqual(self.finger(), self.profile.finger_open, delta=0.03 * span)

    def test_4_a_late_home_request_is_refused_a_fresh_one_runs(self):
        late = self.home(rospy.Time.now() - rospy.Duration(3.0))
        self.assertFalse(late.success)
        self.assert_age_near(late.message, 3.0)
        fresh = self.home(rospy.Time.now())
        self.assertTrue(fresh.success, fresh.message)
        self.assertEqual(fresh.message, self.profile.home_result)


if __name__ == '__main__':
    rospy.init_node('command_guard_check')
    rostest.rosrun('lfd_actions', 'command_guard_check', CommandGuardTest)
