#!/usr/bin/env python3
"""rostest: drive xbox_teleop through Joy phases and check the commands it sends.

One generic checker for every ``teleop_*.test``; each ``.test`` file gives the
node's parameters and, as this node's private parameters:

``streams``  name -> {topic, type}: the command topics to watch, e.g.
             ``arm: {topic: /mico_arm_driver/in/cartesian_velocity,
             type: geometry_msgs/TwistStamped}``.
``phases``   a list; each phase publishes ``joy`` ({axes, buttons}) at
             ``joy_rate`` for ``seconds`` (no ``joy``: publishes nothing), or
             first does ``action: kill`` (rosnode kill the teleop), then checks
             its ``expect``:

  ``<stream>: {command: {linear: {x: ..}, angular: {..}}}``  every message in
      the settled part of the phase (its second half) is this (others 0);
  ``<stream>: {rate: HZ}``  messages arrive at HZ (+-35%) in the settled part;
  ``<stream>: {silent: true}``  none in the settled part, and the last one of
      the phase, if any, is zero;
  ``<stream>: {ends_with_zero: true}``  the phase saw messages, the last zero;
  ``log: TEXT``  the node logged a line containing TEXT during the phase;
  ``mode: NAME``  the node's latched ~mode reads NAME at the end of the phase.
"""
import importlib
import threading
import unittest

import rosnode
import rospy
import rostest
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Joy
from std_msgs.msg import String

FIELDS = ('linear_x', 'linear_y', 'linear_z', 'angular_x', 'angular_y', 'angular_z')
TOLERANCE = 1e-4
RATE_TOLERANCE = 0.35     # wide for a loaded machine; 40 and 100 Hz stay apart


def message_class(type_name):
    package, name = type_name.split('/')
    return getattr(importlib.import_module(package + '.msg'), name)


def velocity_of(message):
    """The six velocity components of a TwistStamped, Twist or kinova PoseVelocity."""
    if hasattr(message, 'twist_linear_x'):
        return tuple(getattr(message, 'twist_' + f) for f in FIELDS)
    twist = getattr(message, 'twist', message)
    return (twist.linear.x, twist.linear.y, twist.linear.z,
            twist.angular.x, twist.angular.y, twist.angular.z)


def expected_velocity(command):
    values = []
    for name in FIELDS:
        part, axis = name.split('_')
        values.append(float((command.get(part) or {}).get(axis, 0.0)))
    return tuple(values)


class Recorder:
    """Arrival times and values of one command stream."""

    def __init__(self, topic, type_name):
        self.topic = topic
        self.lock = threading.Lock()
        self.messages = []
        rospy.Subscriber(topic, message_class(type_name), self.on_message, queue_size=200)

    def on_message(self, message):
        with self.lock:
            self.messages.append((rospy.get_time(), velocity_of(message)))

    def between(self, start, end):
        with self.lock:
            return [(t, v) for t, v in self.messages if start <= t < end]


class TeleopCommandTest(unittest.TestCase):
    def setUp(self):
        self.node = rospy.get_param('~node', '/xbox_teleop')
        self.streams = {name: Recorder(spec['topic'], spec['type'])
                        for name, spec in rospy.get_param('~streams').items()}
        self.phases = rospy.get_param('~phases')
        self.joy_rate = float(rospy.get_param('~joy_rate', 20.0))
        self.logs = []
        self.mode = None
        rospy.Subscriber('/rosout', Log, self.on_log, queue_size=500)
        rospy.Subscriber(self.node + '/mode', String, self.on_mode, queue_size=10)
        self.joy = rospy.Publisher('/joy', Joy, queue_size=10)
        deadline = rospy.get_time() + 30.0
        while self.joy.get_num_connections() == 0 and rospy.get_time() < deadline:
            rospy.sleep(0.05)
        self.assertGreater(self.joy.get_num_connections(), 0, f'{self.node} never subscribed to /joy')
        rospy.sleep(0.5)       # let the command subscriptions connect too

    def on_log(self, message):
        if message.name == self.node:
            self.logs.append((rospy.get_time(), message.msg))

    def on_mode(self, message):
        self.mode = message.data

    def test_phases(self):
        for number, phase in enumerate(self.phases):
            self.run_phase(f'phase {number}', phase)

    def run_phase(self, name, phase):
        seconds = float(phase['seconds'])
        start = rospy.get_time()
        if phase.get('action') == 'kill':
            rosnode.kill_nodes([self.node])
        end = start + seconds
        joy = phase.get('joy')
        while rospy.get_time() < end and not rospy.is_shutdown():
            if joy is not None:
                message = Joy(axes=[float(a) for a in joy['axes']], buttons=list(joy['buttons']))
                message.header.stamp = rospy.Time.now()
                self.joy.publish(message)
            rospy.sleep(1.0 / self.joy_rate)
        end = rospy.get_time()
        settled = end - float(phase.get('settle', seconds / 2.0))
        expect = phase.get('expect', {})
        for stream_name, recorder in self.streams.items():
            self.check_stream(f'{name}, {stream_name} ({recorder.topic})', recorder,
                              expect.get(stream_name, {}), start, settled, end)
        if 'log' in expect:
            lines = [text for t, text in self.logs if start <= t <= end + 0.5]
            self.assertTrue(any(expect['log'] in text for text in lines),
                            f'{name}: no log line of {self.node} contains {expect["log"]!r}; '
                            f'it logged {lines}')
        if 'mode' in expect:
            self.assertEqual(self.mode, expect['mode'], f'{name}: ~mode')

    def check_stream(self, name, recorder, expect, start, settled, end):
        window = recorder.between(settled, end)
        phase = recorder.between(start, end)
        if 'command' in expect:
            wanted = expected_velocity(expect['command'])
            self.assertTrue(window, f'{name}: no command in the last {end - settled:.2f} s')
            for _, values in window:
                for field, got, want in zip(FIELDS, values, wanted):
                    self.assertAlmostEqual(got, want, delta=TOLERANCE,
                                           msg=f'{name}: {field} is {got}, expected {want}')
        if 'rate' in expect:
            rate = float(expect['rate'])
            measured = len(window) / (end - settled)
            self.assertLess(abs(measured - rate), RATE_TOLERANCE * rate,
                            f'{name}: {measured:.1f} Hz, expected {rate:g} Hz')
        if expect.get('silent'):
            self.assertEqual(window, [], f'{name}: still publishing {len(window)} messages')
            if phase:
                self.assertEqual(phase[-1][1], (0.0,) * 6, f'{name}: the last command is not zero')
        if expect.get('ends_with_zero'):
            self.assertTrue(phase, f'{name}: nothing published')
            self.assertEqual(phase[-1][1], (0.0,) * 6, f'{name}: the last command is not zero')


if __name__ == '__main__':
    rospy.init_node('teleop_command_check')
    rostest.rosrun('lfd_actions', 'teleop_command_check', TeleopCommandTest)
