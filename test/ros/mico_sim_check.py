#!/usr/bin/env python3
"""rostest: the simulated arm answers as its driver does (either generation).

Runs on simulated time (the simulator publishes /clock), so speeds and
timings are measured in the simulation's seconds, whatever the machine's load.
"""
import importlib
import math
import threading
import time
import unittest

import actionlib
import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from lfd_actions.arm import driver_profiles, kinematics


# The driver stops 0.25 s after the last twist arrives; on a loaded machine the last one sent
# can arrive well after it was sent (the checker and the simulator share two cores with the
# rest of make test). Motion this long after the send is a fault.
STOPPED_WITHIN = 0.5


def xyz(stamped_pose):
    """A PoseStamped's position as an array (m)."""
    p = stamped_pose.pose.position
    return np.array([p.x, p.y, p.z])


class Recorder:
    """Keeps every message of a topic, and the (simulated) time it was made.

    That is the message's own stamp when it has one (``clock`` or
    ``header.stamp``), else the time it arrived: a busy machine delays
    deliveries, not stamps, so rates are counted by stamp.
    """

    def __init__(self, topic, kind):
        self.lock = threading.Lock()
        self.messages = []
        self.stamps = []
        self.subscriber = rospy.Subscriber(topic, kind, self.on_message, queue_size=1000)

    def on_message(self, message):
        if hasattr(message, 'clock'):
            made = message.clock.to_sec()
        elif hasattr(message, 'header'):
            made = message.header.stamp.to_sec()
        else:
            made = rospy.get_time()
        with self.lock:
            self.messages.append(message)
            self.stamps.append(made)

    def rate(self, start, end):
        with self.lock:
            count = sum(1 for t in self.stamps if start <= t < end)
        return count / (end - start)

    def since(self, stamp):
        with self.lock:
            return [m for m in self.messages if m.header.stamp >= stamp]

    def last(self):
        with self.lock:
            return self.messages[-1] if self.messages else None


class MicoSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.profile = driver_profiles.profile(rospy.get_param('~driver', 'jaco'))
        cls.node = rospy.get_param('~node', '/' + cls.profile.node_name)
        package = 'jaco_msgs' if cls.profile.generation == 'jaco' else 'kinova_msgs'
        cls.msgs = importlib.import_module(package + '.msg')
        cls.srvs = importlib.import_module(package + '.srv')
        cls.poses = Recorder(f'{cls.node}/{cls.profile.tool_pose_topic}', PoseStamped)
        cls.joints = Recorder(cls.profile.joint_states_topic(cls.node), JointState)
        if cls.profile.generation == 'jaco':
            cls.velocity = rospy.Publisher(f'{cls.node}/{cls.profile.velocity_topic}', TwistStamped,
                                           queue_size=1)
        else:
            cls.velocity = rospy.Publisher(f'{cls.node}/{cls.profile.velocity_topic}',
                                           cls.msgs.PoseVelocity, queue_size=1)
        cls.fingers = actionlib.SimpleActionClient(f'{cls.node}/{cls.profile.fingers_action}',
                                                   cls.msgs.SetFingersPositionAction)
        assert cls.fingers.wait_for_server(rospy.Duration(30)), 'no fingers action server'
        rospy.wait_for_service(f'{cls.node}/{cls.profile.home_service}', 30)
        deadline = rospy.Time.now() + rospy.Duration(10)
        while (cls.velocity.get_num_connections() == 0 or cls.poses.last() is None) \
                and rospy.Time.now() < deadline:
            rospy.sleep(0.05)

    # --- helpers ---------------------------------------------------------------------

    def send(self, linear, angular=(0.0, 0.0, 0.0)):
        if self.profile.generation == 'jaco':
            message = TwistStamped()
            message.header.stamp = rospy.Time.now()
            (message.twist.linear.x, message.twist.linear.y, message.twist.linear.z) = linear
            (message.twist.angular.x, message.twist.angular.y, message.twist.angular.z) = angular
        else:
            message = self.msgs.PoseVelocity(*(list(linear) + list(angular)))
        self.velocity.publish(message)

    def settled_time(self, quiet=0.3, timeout=5.0):
        """Simulated time once it has stood still for ``quiet`` s of wall time.

        On a busy machine this checker may still be reading /clock ticks the
        simulator sent before it paused; reading the time at once could take
        one of those for the paused time.
        """
        deadline = time.monotonic() + timeout
        last, since = rospy.get_time(), time.monotonic()
        while time.monotonic() < deadline:
            time.sleep(0.05)
            now = rospy.get_time()
            if now != last:
                last, since = now, time.monotonic()
            elif time.monotonic() - since >= quiet:
                return now
        self.fail(f'simulated time still moving {timeout:g} s after the pause (at {last:.3f} s)')

    def drive(self, linear, seconds, angular=(0.0, 0.0, 0.0)):
        """Publish a twist at the driver's command rate for ``seconds``; returns the last send time."""
        rate = rospy.Rate(self.profile.command_rate)
        end = rospy.Time.now() + rospy.Duration(seconds)
        while rospy.Time.now() < end:
            self.send(linear, angular)
            last = rospy.Time.now()
            rate.sleep()
        return last

    def position(self):
        return xyz(self.poses.last())

    def wait_until_still(self, quiet=0.3, tolerance=0.001, timeout=10.0):
        """Wait (at most ``timeout`` s of wall time) until the hand has moved less than
        ``tolerance`` m over the last ``quiet`` s of simulated time; whether it did."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            recent = self.poses.since(rospy.Time.now() - rospy.Duration(quiet))
            if len(recent) >= 0.5 * quiet * self.profile.status_rate:
                if max(np.linalg.norm(xyz(p) - xyz(recent[0])) for p in recent) < tolerance:
                    return True
            time.sleep(0.05)
        return False

    def home(self):
        home = rospy.ServiceProxy(f'{self.node}/{self.profile.home_service}', self.srvs.HomeArm)
        return home().homearm_result

    def finger_goal(self, counts):
        goal = self.msgs.SetFingersPositionGoal()
        goal.fingers.finger1, goal.fingers.finger2, goal.fingers.finger3 = counts
        self.fingers.send_goal(goal)
        self.assertTrue(self.fingers.wait_for_result(rospy.Duration(20)), 'no finger result')
        return self.fingers.get_state(), self.fingers.get_result(), self.fingers.get_goal_status_text()

    # --- tests -----------------------------------------------------------------------

    def test_0_every_topic_at_the_driver_rate(self):
        profile, node = self.profile, self.node
        effort_type = JointState if profile.generation == 'jaco' else self.msgs.JointAngles
        recorders = {
            'joint states': (Recorder(profile.joint_states_topic(node), JointState), profile.status_rate),
            profile.tool_pose_topic: (Recorder(f'{node}/{profile.tool_pose_topic}', PoseStamped),
                                      profile.status_rate),
            profile.finger_topic: (Recorder(f'{node}/{profile.finger_topic}', self.msgs.FingerPosition),
                                   profile.status_rate),
            profile.effort_topic: (Recorder(f'{node}/{profile.effort_topic}', effort_type), profile.status_rate),
            '/clock': (Recorder('/clock', Clock), profile.status_rate),
        }
        # The fingers' (and kinova's angles') messages have no stamp and are counted as they
        # arrive: a delivery held up at one end of the window moves messages across it. Over
        # 6 s, 5% is 0.3 s of such a difference between the two ends.
        rospy.sleep(0.5)
        start = rospy.get_time()
        rospy.sleep(6.0)
        end = rospy.get_time()
        rospy.sleep(1.0)  # messages stamped before ``end`` still on their way
        for topic, (recorder, expected) in recorders.items():
            rate = recorder.rate(start, end)
            self.assertAlmostEqual(rate, expected, delta=0.05 * expected, msg=f'{topic} at {rate:.1f} Hz')
            recorder.subscriber.unregister()

    def test_1_joint_states_and_tool_pose(self):
        message = self.joints.last()
        self.assertIsNotNone(message, 'no joint states')
        self.assertEqual(list(message.name), self.profile.joint_names)
        self.assertEqual(len(message.position), len(self.profile.joint_names))
        pose = self.poses.last()
        self.assertEqual(pose.header.frame_id, self.profile.base_frame)
        arm = np.array(message.position[:6])
        if self.profile.generation == 'kinova':
            arm = kinematics.raw_to_joint(arm)
        position, _ = kinematics.forward_kinematics(arm)
        np.testing.assert_allclose(position, self.position(), atol=0.01)

    def test_2_home_answers_and_arrives(self):
        self.drive((0.0, 0.08, 0.0), 1.0)
        result = self.home()
        self.assertEqual(result, self.profile.home_result)
        arm = np.array(self.joints.last().position[:6])
        if self.profile.generation == 'kinova':
            arm = kinematics.raw_to_joint(arm)
        error = kinematics.wrap_near(arm, kinematics.HOME_JOINTS) - kinematics.HOME_JOINTS
        self.assertLess(np.max(np.abs(error)), 0.01)

    def test_3_fingers_close_open_and_clamp(self):
        closed, opened = self.profile.finger_closed, self.profile.finger_open
        tolerance = 0.02 * (closed - opened)
        state, result, _ = self.finger_goal((closed, closed, 0.0))
        self.assertEqual(state, actionlib.GoalStatus.SUCCEEDED)
        self.assertAlmostEqual(result.fingers.finger1, closed, delta=tolerance)
        self.assertAlmostEqual(result.fingers.finger2, closed, delta=tolerance)
        state, result, _ = self.finger_goal((opened, opened, 0.0))
        self.assertEqual(state, actionlib.GoalStatus.SUCCEEDED)
        self.assertAlmostEqual(result.fingers.finger1, opened, delta=tolerance)
        state, result, text = self.finger_goal((closed + 5000.0, closed, 0.0))
        self.assertEqual(state, actionlib.GoalStatus.SUCCEEDED)
        self.assertAlmostEqual(result.fingers.finger1, closed, delta=tolerance)
        self.assertIn('clamped', text)
        state, _, text = self.finger_goal((math.nan, closed, 0.0))
        self.assertEqual(state, actionlib.GoalStatus.ABORTED)
        self.assertIn('NaN', text)
        finger = self.last_finger_position()
        self.assertAlmostEqual(finger.finger1, closed, delta=tolerance)
        self.assertEqual(finger.finger3, 0.0)

    def last_finger_position(self):
        return rospy.wait_for_message(f'{self.node}/{self.profile.finger_topic}', self.msgs.FingerPosition, 5)

    def test_4_constant_twist_moves_at_that_speed_then_stops(self):
        speed = 0.05  # within what the arm can do along x from home (joint speed limits)
        self.drive((speed, 0.0, 0.0), 0.5)  # get going
        start = rospy.Time.now()
        last_command = self.drive((speed, 0.0, 0.0), 2.0)
        poses = self.poses.since(start)
        self.assertGreater(len(poses), 40)
        times = np.array([p.header.stamp.to_sec() for p in poses])
        positions = np.array([xyz(p) for p in poses])
        velocity = (positions[-1] - positions[0]) / (times[-1] - times[0])
        self.assertAlmostEqual(velocity[0], speed, delta=0.1 * speed, msg=f'velocity {velocity}')
        self.assertLess(np.linalg.norm(velocity[1:]), 0.1 * speed, f'velocity {velocity}')
        # Silence: the driver stops 0.25 s after the last command *arrives*; allow 0.5 s after
        # it was sent, for its delivery on a loaded machine (the timeout itself is checked to the
        # step in test/unit/arm/test_simulation.py).
        rospy.sleep(1.5)
        after = self.poses.since(last_command + rospy.Duration(STOPPED_WITHIN))
        travel = np.linalg.norm(xyz(after[-1]) - xyz(after[0]))
        self.assertLess(travel, 0.002, f'still moving {STOPPED_WITHIN:g} s after the last command')
        moving = self.poses.since(last_command + rospy.Duration(0.15))
        moved = moving[3].pose.position.x - moving[0].pose.position.x
        self.assertGreater(moved, 0.0, 'stopped before the 0.25 s timeout')

    def test_5_zero_twist_stops_at_once(self):
        self.drive((0.0, 0.0, 0.06), 1.0)
        self.send((0.0, 0.0, 0.0))
        stop = rospy.Time.now()
        rospy.sleep(1.0)
        after = self.poses.since(stop + rospy.Duration(STOPPED_WITHIN))
        self.assertLess(abs(after[-1].pose.position.z - after[0].pose.position.z), 0.002)

    def test_6_bad_velocities_are_refused_and_the_node_lives(self):
        before = self.position()
        for bad in ((math.nan, 0.0, 0.0), (1e6, 0.0, 0.0), (0.0, math.inf, 0.0)):
            self.drive(bad, 0.3)
        rospy.sleep(0.3)
        np.testing.assert_allclose(self.position(), before, atol=0.002)
        stamp = rospy.Time.now()
        rospy.sleep(0.5)
        self.assertTrue(self.poses.since(stamp), 'the simulator stopped publishing')
        start = self.position()
        self.drive((0.0, 0.0, -0.05), 0.6)
        self.assertGreater(np.linalg.norm(self.position() - start), 0.01, 'no longer obeys good commands')

    def test_7_pause_and_reset(self):
        from std_srvs.srv import Empty, SetBool
        pause = rospy.ServiceProxy(f'{self.node}/pause', SetBool)
        self.assertTrue(pause(True).success)
        frozen = self.settled_time()
        time.sleep(0.5)  # wall time: simulated time stands still
        self.assertAlmostEqual(rospy.get_time(), frozen, delta=0.03)
        self.assertTrue(pause(False).success)
        rospy.sleep(0.2)
        self.assertGreater(rospy.get_time(), frozen)
        self.drive((0.0, 0.0, 0.05), 0.6)
        # A twist still on its way would move the arm after the reset: let the driver stop first.
        rospy.sleep(STOPPED_WITHIN)
        self.assertTrue(self.wait_until_still(), 'the arm did not stop after the last twist')
        rospy.ServiceProxy(f'{self.node}/reset', Empty)()
        rospy.sleep(0.5)
        arm = np.array(self.joints.last().position[:6])
        if self.profile.generation == 'kinova':
            arm = kinematics.raw_to_joint(arm)
        np.testing.assert_allclose(arm, kinematics.HOME_JOINTS, atol=0.01)


    def test_7b_a_pace_asked_while_running(self):
        from std_msgs.msg import Float64
        pace = rospy.Publisher(f'{self.node}/set_real_time_factor', Float64, queue_size=1, latch=True)
        factor = f'{self.node}/real_time_factor'

        def taken(value):
            deadline = time.monotonic() + 30.0
            while rospy.get_param(factor, None) != value:
                self.assertLess(time.monotonic(), deadline, f'{value} on set_real_time_factor not taken')
                time.sleep(0.05)

        pace.publish(Float64(0.5))
        taken(0.5)
        simulated, wall = rospy.get_time(), time.monotonic()
        time.sleep(2.0)
        speed = (rospy.get_time() - simulated) / (time.monotonic() - wall)
        self.assertLess(speed, 0.6, 'the simulator did not slow to half real time')
        self.assertGreater(speed, 0.05, 'the simulator stopped')
        pace.publish(Float64(-1.0))  # refused with a warning: the pace stays, the node lives
        time.sleep(0.5)
        self.assertEqual(rospy.get_param(factor), 0.5)
        pace.publish(Float64(1.0))
        taken(1.0)
        stamp = rospy.Time.now()
        rospy.sleep(0.5)
        self.assertTrue(self.poses.since(stamp), 'the simulator stopped publishing')

    def test_8_fingers_feedback_while_a_goal_runs(self):
        """The 2016 driver's action publishes the fingers' counts at 10 Hz while a goal runs;
        kinova-ros's publishes none (its publishFeedback is commented out)."""
        closed, opened = self.profile.finger_closed, self.profile.finger_open
        self.finger_goal((opened, opened, 0.0))
        feedback = []  # (stamp, finger1, finger2): the stamps the server put on them
        topic = rospy.Subscriber(f'{self.node}/{self.profile.fingers_action}/feedback',
                                 self.msgs.SetFingersPositionActionFeedback, lambda m: feedback.append(
                                     (m.header.stamp.to_sec(), m.feedback.fingers.finger1,
                                      m.feedback.fingers.finger2)), queue_size=100)
        rospy.sleep(0.5)
        goal = self.msgs.SetFingersPositionGoal()
        goal.fingers.finger1, goal.fingers.finger2 = closed, closed
        self.fingers.send_goal(goal)
        self.assertTrue(self.fingers.wait_for_result(rospy.Duration(20)))
        self.assertEqual(self.fingers.get_state(), actionlib.GoalStatus.SUCCEEDED)
        rospy.sleep(0.3)
        topic.unregister()
        if self.profile.generation == 'kinova':
            self.assertEqual(feedback, [], 'kinova-ros publishes no fingers feedback')
            return
        # closing from open takes about 1.2 s: a dozen at 10 Hz
        self.assertGreaterEqual(len(feedback), 8, feedback)
        counts = [f[1] for f in feedback]
        self.assertEqual(counts, sorted(counts), 'the fingers close: counts only grow')
        self.assertLess(counts[0], opened + 0.5 * (closed - opened))
        # stamped by actionlib with the simulator's rospy clock: /clock's time (40 Hz ticks) as it
        # comes back to the simulator's own subscriber, on a loaded machine a tick or two late
        gaps = np.diff([f[0] for f in feedback])
        self.assertLess(np.max(np.abs(gaps - 0.1)), 0.051, f'feedback every 0.1 s: {gaps}')
        self.assertAlmostEqual(float(np.mean(gaps)), 0.1, delta=0.01)

    def test_9_fingers_reach_their_goal_within_the_tolerance(self):
        """Each finger within ~fingers_tolerance counts (the 2016 driver as the lab ran it: 15)."""
        tolerance = rospy.get_param(f'{self.node}/fingers_tolerance', self.profile.finger_tolerance)
        self.assertLess(tolerance, 0.01 * (self.profile.finger_closed - self.profile.finger_open))
        self.finger_goal((self.profile.finger_open,) * 2 + (0.0,))
        for goal in (3000.0, 0.0):  # 0 is clamped to 100 on the 2016 interface
            wanted = max(goal, self.profile.finger_open)
            state, result, _ = self.finger_goal((goal, goal, 0.0))
            self.assertEqual(state, actionlib.GoalStatus.SUCCEEDED)
            for counts in (result.fingers.finger1, result.fingers.finger2):
                self.assertLessEqual(abs(counts - wanted), tolerance + 0.5, f'goal {goal:g} ended at {counts:g}')

    def test_9b_down_from_home_the_hand_stops_on_its_line(self):
        """The elbow (joint 3) reaches its limit 9 cm below home: the hand stops there, without
        sliding sideways in the 0.25 s the driver carries on after the last command."""
        self.home()
        start = self.position()
        last = self.drive((0.0, 0.0, -0.1), 1.0)
        rospy.sleep(0.8)
        after = self.poses.since(last)
        sideways = [np.hypot(p.pose.position.x - start[0], p.pose.position.y - start[1]) for p in after]
        self.assertLess(max(sideways), 0.002, f'{1000 * max(sideways):.1f} mm sideways after the last command')
        self.assertGreater(start[2] - self.position()[2], 0.08)

    def test_9c_along_minus_x_from_home_nearly_as_far_as_the_other_ways(self):
        """1 s of 0.1 m/s along -x from home: with the joint speeds the real arm reached, not 0.058 m."""
        self.home()
        start = self.position()
        last = self.drive((-0.1, 0.0, 0.0), 1.0)
        rospy.sleep(0.6)
        self.assertGreater(start[0] - self.position()[0], 0.08)
        after = self.poses.since(last)
        off = [np.hypot(p.pose.position.y - after[0].pose.position.y, p.pose.position.z - after[0].pose.position.z)
               for p in after]
        self.assertLess(max(off), 0.002, f'{1000 * max(off):.1f} mm off the line after the last command')
        if self.profile.joint_states_remapped:
            return
        published = dict(rospy.get_published_topics())
        self.assertNotIn('/joint_states', published, 'kinova_robot.launch leaves them on out/joint_state')
        self.assertIn(f'{self.node}/{self.profile.joint_state_topic}', published)


if __name__ == '__main__':
    rospy.init_node('mico_sim_check')
    rostest.rosrun('lfd_actions', 'mico_sim_check', MicoSimTest)
