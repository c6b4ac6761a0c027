#!/usr/bin/env python3
"""rostest: xbox_teleop with assistance, against the simulator's place_in_bowl scene.

The ``assist_*.test`` files run ``mico_sim`` with the task's scene on
simulated time and ``xbox_teleop`` with ``~assist`` (and no acceleration
limit, so that the operator's own command is known exactly: the left stick
at 0.6 asks 0.3 m/s); this node plays the pad. Private parameters:

``assist``  the teleop's ``~assist``: ``blend`` or ``none``.
``velocity``  the topic the commands are read on (the driver's, or behind a command_guard).
``checks``  which of the checks below to run, in that order.

* ``nobody``: assistance on and nobody at the pad (once the stick is let go
  of, no Joy for 2 s, then the pad at rest for 2 s): no command that moves,
  and the tool stays put;
* ``bends`` (blend): the stick held towards the block, 30 degrees off (+x
  and down): the commands turn towards it, never faster than the operator's,
  and the wrist comes round with the hand (``~assist_carry_turn``);
* ``against`` (blend): then the stick pulled back: the first command that
  answers it is exactly the operator's, and so are all after it;
* ``identical`` (none): the stick held towards the block gives exactly the
  operator's command on every tick, as the teleop did before assistance.
"""
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from sensor_msgs.msg import Joy
from visualization_msgs.msg import MarkerArray

from lfd_actions.drivers import driver_facts
from teleop_sim_check import LEFT_UP, NEUTRAL, Stream, TeleopSimTest, pad, position_of, twist_values

RT = 5
TOWARDS = pad({LEFT_UP: 0.6, RT: 0.0})  # +x and down: the block is ahead and below, 30 deg off that
STICK = float(np.float32(0.6))  # sensor_msgs/Joy's axes are float32
# What the teleop makes of it: ~scale 0.6 times the deflection past the 0.2 deadzone, rescaled.
OPERATOR = np.array([0.6 * (STICK - 0.2) / 0.8, 0.0, -0.6 * 0.3 / 0.8, 0.0, 0.0, 0.0])
CARRY_TURN = 0.5  # rad/s: xbox_teleop's ~assist_carry_turn
AWAY = pad({LEFT_UP: -0.6})
AWAY_COMMAND = np.array([-0.6 * (STICK - 0.2) / 0.8, 0.0, 0.0, 0.0, 0.0, 0.0])


class AssistSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.profile = driver_facts('jaco')
        node = '/' + cls.profile.node_name
        cls.assist = rospy.get_param('~assist', 'blend')
        topic = rospy.get_param('~velocity', f'{node}/{cls.profile.velocity_topic}')
        cls.commands = Stream(topic, TwistStamped, twist_values, stamped=False)
        cls.poses = Stream(f'{node}/{cls.profile.tool_pose_topic}', PoseStamped, position_of)
        cls.markers = Stream('/xbox_teleop/assist_goals', MarkerArray,
                             lambda m: [(k.ns, k.text) for k in m.markers], stamped=False)
        cls.joy = rospy.Publisher('/joy', Joy, queue_size=10)
        deadline = rospy.get_time() + 60.0
        while (cls.joy.get_num_connections() == 0 or cls.poses.last() is None) and rospy.get_time() < deadline:
            rospy.sleep(0.05)
        assert cls.joy.get_num_connections() > 0, 'xbox_teleop never subscribed to /joy'
        rospy.sleep(1.5)  # the scene settles; the teleop hears the objects

    send = TeleopSimTest.send  # the pad played as teleop_sim_check.py plays it
    hold = TeleopSimTest.hold  # (the times of the first and the last message)

    def test_checks(self):
        for check in rospy.get_param('~checks'):
            getattr(self, f'check_{check}')()

    def check_nobody(self):
        self.hold(NEUTRAL, 0.5)  # the stick let go of (the teleop's one zero), the arm come to rest
        rospy.sleep(0.5)
        start = rospy.get_time()
        before = self.poses.last()[1]
        rospy.sleep(2.0)
        self.hold(NEUTRAL, 2.0)
        moving = [v for t, v in self.commands.between(start) if np.any(v)]
        travel = max(np.linalg.norm(p - before) for _, p in self.poses.between(start))
        print(f'nobody at the pad, assistance {self.assist}: {len(moving)} moving commands, tool travel '
              f'{travel * 1000:.2f} mm over 4 s')
        self.assertEqual(moving, [])
        self.assertLess(travel, 0.002)

    def check_bends(self):
        # 1.2 s: the hand stops short of the block (about 0.4 m on), in the air and with the block
        # still ahead, so that the stick pulled back is against the way (past the goal, the way
        # back agrees with it; on the block, the arm settles in contact for seconds)
        start, _ = self.hold(TOWARDS, 1.2)
        got = [v for t, v in self.commands.between(start) if np.any(v)]
        self.assertGreater(len(got), 20)  # 30 to 50 arrive (through a command_guard the fewest)
        bent = [v for v in got if not np.allclose(v, OPERATOR, atol=1e-9)]
        for v in got:
            self.assertLessEqual(np.linalg.norm(v[:3]), np.linalg.norm(OPERATOR[:3]) + 1e-9)
            self.assertLessEqual(np.linalg.norm(v[3:]), CARRY_TURN + 1e-9)  # the wrist comes round, no faster
        turned = [v for v in got if np.any(v[3:])]
        goals = [text for _, markers in self.markers.between(start) for ns, text in markers if text]
        print(f'towards the block: {len(bent)} of {len(got)} commands bent, {len(turned)} turn the wrist; '
              f'last {np.round(got[-1], 3)}; the tool at {np.round(self.poses.last()[1], 3)}; '
              f'goals shown: {goals[-1:] or "none"}')
        self.assertGreater(len(bent), len(got) / 3)
        self.assertGreater(len(turned), len(got) / 3)  # the hand driven alone, the wrist comes round with it
        self.assertTrue(any(text.startswith('grasp block_1') for text in goals))

    def check_against(self):
        start = self.send(AWAY)
        self.hold(AWAY, 1.0)
        answers = [v for t, v in self.commands.between(start) if v[0] < 0]
        print(f'against it: the first answer {np.round(answers[0], 4) if answers else None}, '
              f'{len(answers)} answers in all')
        self.assertGreater(len(answers), 20)
        for v in answers:
            np.testing.assert_array_equal(v, AWAY_COMMAND)
        self.hold(NEUTRAL, 0.5)

    def check_identical(self):
        start, _ = self.hold(TOWARDS, 3.0)
        got = [v for t, v in self.commands.between(start) if np.any(v)]
        print(f'assistance {self.assist}, towards the block: {len(got)} commands, all the operator\'s: '
              f'{all(np.allclose(v, OPERATOR, rtol=0, atol=1e-12) for v in got)}')
        self.assertGreater(len(got), 40)
        for v in got:
            np.testing.assert_allclose(v, OPERATOR, rtol=0, atol=1e-12)
        self.assertEqual(self.markers.between(0.0), [])  # and nothing of assistance is published
        self.hold(NEUTRAL, 0.5)


if __name__ == '__main__':
    rospy.init_node('assist_check')
    rostest.rosrun('lfd_actions', 'assist_sim', AssistSimTest)
