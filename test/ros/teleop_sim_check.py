#!/usr/bin/env python3
"""rostest: a pad (sensor_msgs/Joy, as joy_node sends it) drives the simulated arm through xbox_teleop.

The ``teleop_sim*.test`` files run ``sim.launch`` (mico_sim and, on
simulated time, /clock) and ``teleop.launch`` without a joystick driver;
this node plays the pad. Private parameters:

``driver``  ``jaco`` or ``kinova``: which simulated driver to watch.
``checks``  which of the checks below to run, in that order (default: all).

Everything is measured in the simulation's seconds, on the stamps of what
the simulator publishes, so a loaded machine slows the run down but does
not change the figures; each check prints what it measured.

Times are taken from the Joy messages this node publishes: "release" is the
first all-centred Joy, "Joy loss" the last Joy with the stick held.
"Still" means that, from 0.3 s after a release, the tool stays within
``STILL_TRAVEL`` of where it was for the next 0.5 s; after a Joy loss the
teleop's zero must come within 0.3 s and the arm be still by 0.4 s (see
``STILL_AFTER_JOY_LOSS`` for why not 0.3 s).
"""
import importlib
import threading
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Joy, JointState
from std_msgs.msg import String
from std_srvs.srv import Empty

from lfd_actions.arm import driver_profiles, kinematics

TELEOP = '/xbox_teleop'
JOY_RATE = 20.0          # Hz, joy_node's autorepeat in teleop.launch
STOP_WITHIN = 0.3        # s: the bound from the last Joy to a still arm
STILL_TRAVEL = 0.002     # m: what "still" allows over the 0.5 s after STOP_WITHIN
STILL_SPEED = 0.005      # m/s: below this the tool counts as stopped (the reported stop time)
# After a Joy loss the teleop commands zero 0.25 s (its ~joy_timeout) plus at most one tick
# (25 ms at 40 Hz) after the last Joy: that part is held to STOP_WITHIN. The arm then brakes
# as after a release: 0.075 s from the simulator's top speed (0.2 m/s, its joint acceleration
# limit of 10 rad/s^2), so at full stick it is still 0.35 s after the last Joy, not 0.3 s.
# The arm is held to STOP_WITHIN plus 0.1 s of braking; the figures are printed.
STILL_AFTER_JOY_LOSS = STOP_WITHIN + 0.1
HOME_JOINT_TOLERANCE = 0.01  # rad

# The wired layout (config/xbox360.config.yaml): 8 axes, 11 buttons.
AXES = 8
BUTTONS = 11
LEFT_LEFT, LEFT_UP, RIGHT_UP, DPAD_Y = 0, 1, 4, 7
TRIGGERS = (2, 5)
RB, BACK, START, GUIDE = 5, 6, 7, 8


def pad(axes=None, buttons=()):
    """Joy axes and buttons: everything centred (triggers at rest) but the given ones."""
    values = [0.0] * AXES
    for trigger in TRIGGERS:
        values[trigger] = 1.0
    for index, value in (axes or {}).items():
        values[index] = float(value)
    pressed = [0] * BUTTONS
    for index in buttons:
        pressed[index] = 1
    return values, pressed


NEUTRAL = pad()
STICK_UP = pad({LEFT_UP: 1.0})


class Stream:
    """(time, value) of every message on a topic; the time is the header stamp if there is one."""

    def __init__(self, topic, kind, value=lambda m: m, stamped=True):
        self.lock = threading.Lock()
        self.items = []
        self.value = value
        self.stamped = stamped
        self.subscriber = rospy.Subscriber(topic, kind, self.on_message, queue_size=500)

    def on_message(self, message):
        if self.stamped and hasattr(message, 'header'):
            stamp = message.header.stamp.to_sec()
        else:
            stamp = rospy.get_time()
        with self.lock:
            self.items.append((stamp, self.value(message)))

    def between(self, start, end=float('inf')):
        with self.lock:
            return [(t, v) for t, v in self.items if start <= t <= end]

    def last(self):
        with self.lock:
            return self.items[-1] if self.items else None


def twist_values(message):
    if hasattr(message, 'twist_linear_x'):  # kinova_msgs/PoseVelocity
        return np.array([message.twist_linear_x, message.twist_linear_y, message.twist_linear_z,
                         message.twist_angular_x, message.twist_angular_y, message.twist_angular_z])
    twist = getattr(message, 'twist', message)
    return np.array([twist.linear.x, twist.linear.y, twist.linear.z,
                     twist.angular.x, twist.angular.y, twist.angular.z])


def position_of(message):
    p = message.pose.position
    return np.array([p.x, p.y, p.z])


class TeleopSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.profile = driver_profiles.profile(rospy.get_param('~driver', 'jaco'))
        node = '/' + cls.profile.node_name
        cls.driver = node
        package = 'jaco_msgs' if cls.profile.generation == 'jaco' else 'kinova_msgs'
        cls.msgs = importlib.import_module(package + '.msg')
        velocity_type = TwistStamped if cls.profile.generation == 'jaco' else cls.msgs.PoseVelocity
        cls.poses = Stream(f'{node}/{cls.profile.tool_pose_topic}', PoseStamped, position_of)
        cls.joints = Stream(cls.profile.joint_states_topic(node), JointState, lambda m: np.array(m.position))
        cls.fingers = Stream(f'{node}/{cls.profile.finger_topic}', cls.msgs.FingerPosition,
                             lambda m: (m.finger1, m.finger2), stamped=False)
        # Arrival times (not stamps): when the driver hears the teleop.
        cls.commands = Stream(f'{node}/{cls.profile.velocity_topic}', velocity_type, twist_values,
                              stamped=False)
        cls.base = Stream('/cmd_vel', Twist, twist_values, stamped=False)
        cls.logs = Stream('/rosout', Log, lambda m: (m.name, m.level, m.msg), stamped=False)
        cls.mode = Stream(TELEOP + '/mode', String, lambda m: m.data, stamped=False)
        cls.joy = rospy.Publisher('/joy', Joy, queue_size=10)
        cls.reset_service = rospy.ServiceProxy(f'{node}/reset', Empty)
        rospy.wait_for_service(f'{node}/reset', 60.0)
        deadline = rospy.get_time() + 60.0
        while (cls.joy.get_num_connections() == 0 or cls.commands.subscriber.get_num_connections() == 0
               or cls.poses.last() is None or cls.mode.last() is None) and rospy.get_time() < deadline:
            rospy.sleep(0.05)
        assert cls.joy.get_num_connections() > 0, f'{TELEOP} never subscribed to /joy'
        assert cls.poses.last() is not None, f'no tool pose from {node}'

    # --- the pad -------------------------------------------------------------

    def send(self, state):
        axes, buttons = state
        message = Joy(axes=list(axes), buttons=list(buttons))
        message.header.stamp = rospy.Time.now()
        self.joy.publish(message)
        return rospy.get_time()

    def hold(self, state, seconds):
        """Publish ``state`` at JOY_RATE for ``seconds``; the times of the first and last message."""
        rate = rospy.Rate(JOY_RATE)
        first = last = self.send(state)
        end = first + seconds
        while not rospy.is_shutdown():
            rate.sleep()
            if rospy.get_time() >= end:
                break
            last = self.send(state)
        return first, last

    # --- the arm -------------------------------------------------------------

    def reset_arm(self):
        """The simulator's ~reset (home pose, fingers as at start), the pad at rest meanwhile."""
        self.hold(NEUTRAL, 0.3)
        self.reset_service()
        self.hold(NEUTRAL, 0.6)

    def position(self, at=None):
        """The tool position of the first pose stamped at or after ``at`` (default the latest)."""
        if at is None:
            return self.poses.last()[1]
        after = self.poses.between(at)
        self.assertTrue(after, f'no tool pose after t = {at:.3f}')
        return after[0][1]

    def wait_poses_until(self, stamp, timeout=10.0):
        deadline = rospy.get_time() + timeout
        while (self.poses.last() is None or self.poses.last()[0] < stamp) and rospy.get_time() < deadline:
            rospy.sleep(0.02)

    def stillness(self, since, after=STOP_WITHIN):
        """Travel of the tool in [since + after, since + after + 0.5] (m) and its stop time.

        The stop time is when the tool last went faster than STILL_SPEED
        (between two consecutive poses), relative to ``since``.
        """
        self.wait_poses_until(since + after + 0.55)
        window = self.poses.between(since + after, since + after + 0.5)
        self.assertGreater(len(window), 5, 'too few tool poses to judge')
        origin = window[0][1]
        travel = max(np.linalg.norm(p - origin) for _, p in window)
        track = self.poses.between(since - 0.1, since + after + 0.5)
        stop = -0.1
        for (t0, p0), (t1, p1) in zip(track, track[1:]):
            if t1 > t0 and np.linalg.norm(p1 - p0) / (t1 - t0) > STILL_SPEED:
                stop = t1 - since
        return travel, stop

    def speed_at(self, stamp, span=0.1):
        track = self.poses.between(stamp - span, stamp)
        self.assertGreater(len(track), 2, f'no tool poses before t = {stamp:.3f}')
        (t0, p0), (t1, p1) = track[0], track[-1]
        return np.linalg.norm(p1 - p0) / (t1 - t0)

    def first_zero_command(self, since):
        for t, values in self.commands.between(since):
            if not np.any(values):
                return t - since
        return None

    def teleop_logs(self, text, since, level=None):
        return [m for t, (name, lvl, m) in self.logs.between(since)
                if name == TELEOP and text in m and (level is None or lvl >= level)]

    def report(self, text):
        print(f'[teleop_sim {self.profile.generation}] {text}', flush=True)
        rospy.loginfo('teleop_sim_check: %s', text)

    # --- the checks ----------------------------------------------------------

    def test_1_push(self):
        """Left stick up moves the tool along +x; releasing it stops the tool within 0.3 s."""
        self.reset_arm()
        start, _ = self.hold(STICK_UP, 1.5)
        release, _ = self.hold(NEUTRAL, 1.0)
        moved = self.position(release) - self.position(start)
        self.report(f'push: 1.5 s of stick up moved the tool by {np.round(moved * 1000, 1)} mm')
        self.assertGreater(moved[0], 0.05, f'the tool moved {moved} m, expected > 5 cm along +x')
        self.assertLess(np.linalg.norm(moved[1:]), 0.05 * moved[0],
                        f'the tool moved {moved} m: not along x')
        travel, stop = self.stillness(release)
        zero = self.first_zero_command(release)
        self.report(f'release: zero command {zero:.3f} s after it, tool below {STILL_SPEED * 1000:g} mm/s '
                    f'{stop:.3f} s after it, then {travel * 1000:.2f} mm in 0.5 s')
        self.assertLess(travel, STILL_TRAVEL, f'the tool moved {travel * 1000:.2f} mm from {STOP_WITHIN} s '
                                              'after the release')

    def test_2_joy_loss(self):
        """The Joy publisher dies with the stick held: zero within 0.3 s of the last Joy, then a stop."""
        self.reset_arm()
        _, last = self.hold(STICK_UP, 1.5)
        speed = self.speed_at(last)
        travel, stop = self.stillness(last)
        zero = self.first_zero_command(last)
        late_travel, _ = self.stillness(last, STILL_AFTER_JOY_LOSS)
        self.report(f'Joy loss at {speed:.3f} m/s: zero command {zero:.3f} s after the last Joy, tool below '
                    f'{STILL_SPEED * 1000:g} mm/s {stop:.3f} s after it; {travel * 1000:.2f} mm in the 0.5 s '
                    f'from {STOP_WITHIN} s, {late_travel * 1000:.2f} mm from {STILL_AFTER_JOY_LOSS} s')
        self.assertGreater(speed, 0.02, 'the arm was not moving when the Joy stopped')
        self.assertIsNotNone(zero, 'the teleop never commanded zero after the Joy stopped')
        self.assertLessEqual(zero, STOP_WITHIN, 'the teleop commanded zero too late')
        self.assertGreater(zero, 0.2, 'the teleop stopped before its 0.25 s Joy timeout')
        self.assertLessEqual(stop, STILL_AFTER_JOY_LOSS, 'the arm stopped too late')
        self.assertLess(late_travel, STILL_TRAVEL, f'the tool moved {late_travel * 1000:.2f} mm from '
                                                   f'{STILL_AFTER_JOY_LOSS} s after the last Joy')
        self.assertTrue(self.teleop_logs('no Joy message', last), 'the teleop did not say the Joy stopped')
        self.hold(NEUTRAL, 0.3)

    def test_3_fingers(self):
        """D-pad up opens the simulated fingers fully, D-pad down closes them; the arm stays put."""
        self.reset_arm()
        profile = self.profile
        span = profile.finger_closed - profile.finger_open
        before = self.position()
        since = rospy.get_time()
        presses = (('up', 1.0, profile.finger_open), ('down', -1.0, profile.finger_closed),
                   ('up', 1.0, profile.finger_open))   # the simulated hand starts closed
        for name, direction, goal in presses:
            pressed = self.send(pad({DPAD_Y: direction}))
            self.hold(pad({DPAD_Y: direction}), 0.2)
            deadline = pressed + 5.0
            while rospy.get_time() < deadline:
                counts = self.fingers.last()[1]
                if abs(counts[0] - goal) <= 0.1 * span and abs(counts[1] - goal) <= 0.1 * span:
                    break
                self.hold(NEUTRAL, 0.1)
            self.hold(NEUTRAL, 0.3)       # let them settle on the goal
            counts = self.fingers.last()[1]
            angles = self.joints.last()[1][6:8]
            self.report(f'D-pad {name}: finger_position {counts[0]:.0f}, {counts[1]:.0f} counts '
                        f'(goal {goal:g}) after {rospy.get_time() - pressed:.2f} s; joint_states fingers '
                        f'{angles[0]:.3f}, {angles[1]:.3f} rad')
            for finger, value in enumerate(counts):
                self.assertLessEqual(abs(value - goal), 0.1 * span,
                                     f'D-pad {name}: finger{finger + 1} at {value:.0f} counts, goal {goal:g}')
            np.testing.assert_allclose(angles, profile.counts_to_angle([goal, goal]),
                                       atol=0.1 * float(profile.counts_to_angle(span)),
                                       err_msg=f'D-pad {name}: finger joints in the joint states')
        moved = np.linalg.norm(self.position() - before)
        self.assertLess(moved, STILL_TRAVEL, f'the D-pad moved the tool by {moved * 1000:.1f} mm')
        errors = self.teleop_logs('', since, Log.ERROR)
        self.assertEqual(errors, [], 'the teleop logged errors while the fingers worked')

    def arm_joints(self):
        arm = self.joints.last()[1][:6]
        if self.profile.generation == 'kinova':
            arm = kinematics.raw_to_joint(arm)
        return np.asarray(arm)

    def home_error(self):
        """Largest joint distance from the home pose (rad) and tool distance from its home position (m)."""
        arm = self.arm_joints()
        error = np.max(np.abs(kinematics.wrap_near(arm, kinematics.HOME_JOINTS) - kinematics.HOME_JOINTS))
        home_position, _ = kinematics.forward_kinematics(kinematics.HOME_JOINTS)
        return float(error), float(np.linalg.norm(self.position() - home_position))

    def hold_until_home(self, state, timeout):
        """Publish ``state`` until the arm is home (and has been for 0.25 s); seconds it took, or None."""
        start = rospy.get_time()
        home_since = None
        while rospy.get_time() < start + timeout:
            _, now = self.hold(state, 0.1)
            if self.home_error()[0] < HOME_JOINT_TOLERANCE:
                home_since = home_since or now
                if now - home_since >= 0.25:
                    return home_since - start
            else:
                home_since = None
        return None

    def test_4_home(self):
        """Guide homes the arm (joints and tool reach the home pose), once per press however long held."""
        self.reset_arm()
        since = rospy.get_time()
        guide = pad(buttons=[GUIDE])
        for press in (1, 2):
            self.hold(STICK_UP, 1.0)
            self.hold(NEUTRAL, 0.3)
            joints, tool = self.home_error()
            self.assertGreater(tool, 0.03, f'press {press}: the stick did not take the arm away from home')
            took = self.hold_until_home(guide, 15.0)
            joints, tool = self.home_error()
            self.report(f'Guide press {press}: home after {took or float("nan"):.2f} s; joints within '
                        f'{joints:.4f} rad, tool within {tool * 1000:.1f} mm of the home pose')
            self.assertIsNotNone(took, f'press {press}: the arm did not reach home '
                                       f'(joints off by {joints:.3f} rad)')
            self.assertLess(tool, 0.005, f'press {press}: the tool is {tool * 1000:.1f} mm from home')
            # Guide still held: the stick takes the arm away again, and no second home brings it back.
            self.hold((STICK_UP[0], guide[1]), 0.8)
            self.hold(guide, 1.5)
            joints, tool = self.home_error()
            self.assertGreater(tool, 0.02, f'press {press}: holding Guide homed the arm again')
            self.hold(NEUTRAL, 0.3)
        calls = self.teleop_logs('Guide: homing the arm', since)
        self.assertEqual(len(calls), 2, f'two Guide presses called home {len(calls)} times: {calls}')

    def mode_now(self):
        last = self.mode.last()
        return last[1] if last else None

    def switch_mode(self, expected):
        self.hold(NEUTRAL, 0.2)
        since = rospy.get_time()
        self.hold(pad(buttons=[BACK, START]), 1.0 + 0.5)
        self.hold(NEUTRAL, 0.2)
        self.assertEqual(self.mode_now(), expected, 'Back+Start held 1.5 s: ~mode')
        self.assertTrue(self.teleop_logs(f'{expected} mode', since),
                        f'no log line announcing {expected} mode')

    def test_5_base(self):
        """Base mode: the sticks no longer move the arm; cmd_vel gets the twist while RB is held."""
        self.reset_arm()
        self.assertEqual(self.mode_now(), 'arm')
        self.switch_mode('base')
        before = self.position()
        # Left stick up and half left (base forward and turn), right stick up (arm roll).
        sticks = pad({LEFT_UP: 1.0, LEFT_LEFT: 0.5, RIGHT_UP: 1.0})
        entered, _ = self.hold(sticks, 1.0)                       # no deadman
        self.assertFalse([v for _, v in self.base.between(entered) if np.any(v)],
                         'cmd_vel moved without the deadman')
        start, _ = self.hold((sticks[0], pad(buttons=[RB])[1]), 1.5)
        release, _ = self.hold(sticks, 0.6)                       # deadman let go, sticks still held
        # The ramp (1.5 m/s^2) is over by 0.3 s; the tick that sees RB let go may come late.
        settled = [v for t, v in self.base.between(start + 0.75, release - 0.05)]
        self.assertTrue(settled, 'nothing on cmd_vel while RB was held')
        # 0.4 m/s forward; the turn is 0.4 rad/s times 0.5 past the 0.2 deadzone, rescaled.
        wanted = [0.4, 0, 0, 0, 0, 0.4 * (0.5 - 0.2) / (1 - 0.2)]
        for values in settled:
            np.testing.assert_allclose(values, wanted, atol=1e-4, err_msg='cmd_vel while RB was held')
        # The tick that saw RB let go sends one zero; nothing follows it.
        after = self.base.between(release - 0.1)
        zeros = [i for i, (_, v) in enumerate(after) if not np.any(v)]
        self.assertTrue(zeros, 'no zero on cmd_vel when RB was let go')
        self.assertEqual(after[zeros[0] + 1:], [], 'cmd_vel still published after the zero')
        moved = np.linalg.norm(self.position() - before)
        arm = [v for _, v in self.commands.between(entered) if np.any(v)]
        self.report(f'base mode: {len(settled)} cmd_vel messages of {np.round(wanted, 3)} while RB was '
                    f'held; the tool moved {moved * 1000:.2f} mm, {len(arm)} non-zero arm commands')
        self.assertLess(moved, STILL_TRAVEL,
                        f'the sticks moved the arm by {moved * 1000:.1f} mm in base mode')
        self.assertFalse(arm, 'non-zero arm commands in base mode')
        self.switch_mode('arm')
        start, _ = self.hold(STICK_UP, 1.0)
        release, _ = self.hold(NEUTRAL, 0.5)
        moved = self.position(release) - self.position(start)
        self.assertGreater(moved[0], 0.03, f'back in arm mode, the stick moved the tool by {moved} m')


def selected_checks():
    """The checks named in ~checks (``test_<n>_<check>``), in order; all of them by default."""
    names = unittest.TestLoader().getTestCaseNames(TeleopSimTest)
    by_check = {name.split('_', 2)[2]: name for name in names}
    wanted = rospy.get_param('~checks', list(by_check))
    unknown = [check for check in wanted if check not in by_check]
    if unknown:
        raise ValueError(f'~checks names {unknown}; the checks are {list(by_check)}')
    return unittest.TestSuite(TeleopSimTest(by_check[check]) for check in wanted)


if __name__ == '__main__':
    rospy.init_node('teleop_sim_check')
    rostest.rosrun('lfd_actions', 'teleop_sim_check', '__main__.selected_checks')
