#!/usr/bin/env python3
"""rostest: joy_node on a device that is missing, appears, vanishes and comes back.

The "device" is a file of synthesised kernel events (struct js_event) at the
path given to joy_node as ~dev; a file ends, so joy_node sees it unplugged
after each read and reopens it every ~retry_interval.
"""
import os
import struct
import threading
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import Joy

BUTTON, AXIS, INIT = 0x01, 0x02, 0x80


def events(*items):
    return b''.join(struct.pack('=IhBB', 1000 + n, value, kind, number)
                    for n, (kind, number, value) in enumerate(items))


def xbox_at_rest():
    """An Xbox 360 pad opened at rest: 11 buttons, 8 axes, triggers released (-32767)."""
    return events(*[(BUTTON | INIT, n, 0) for n in range(11)],
                  *[(AXIS | INIT, n, -32767 if n in (2, 5) else 0) for n in range(8)])


class JoyNodeTest(unittest.TestCase):
    def setUp(self):
        self.device = rospy.get_param('~device')
        self.lock = threading.Lock()
        self.joys = []
        self.logs = []
        rospy.Subscriber('/joy', Joy, self.on_joy, queue_size=100)
        rospy.Subscriber('/rosout', Log, self.on_log, queue_size=500)

    def tearDown(self):
        if os.path.exists(self.device):
            os.remove(self.device)

    def on_joy(self, message):
        with self.lock:
            self.joys.append(message)

    def on_log(self, message):
        if message.name == '/joy_node':
            with self.lock:
                self.logs.append(message.msg)

    def wait_for(self, what, condition, timeout=15.0):
        deadline = rospy.get_time() + timeout
        while not condition():
            self.assertLess(rospy.get_time(), deadline, f'timed out waiting for {what}; logs: '
                            f'{self.logs}')
            rospy.sleep(0.05)

    def write_device(self, data):
        partial = self.device + '.partial'
        with open(partial, 'wb') as handle:
            handle.write(data)
        os.rename(partial, self.device)

    def test_missing_then_plugged_then_unplugged(self):
        rospy.sleep(2.0)
        self.assertEqual(self.joys, [], 'joy_node published with no device')
        # plugged in: left stick up, LT fully pressed, RB
        self.write_device(xbox_at_rest() + events((AXIS, 1, -32767), (AXIS, 2, 32767),
                                                  (BUTTON, 5, 1)))
        self.wait_for('a Joy message', lambda: self.joys)
        first = self.joys[0]
        self.assertEqual(len(first.axes), 8)
        self.assertEqual(len(first.buttons), 11)
        self.assertAlmostEqual(first.axes[1], 1.0)      # up reads +1
        self.assertAlmostEqual(first.axes[2], -1.0)     # a pressed trigger reads -1
        self.assertEqual(first.axes[5], 0.0)            # an untouched trigger reads 0, as in joy
        self.assertEqual(first.buttons[5], 1)
        self.wait_for('the end of the stream said', lambda: any(
            'lost (end of stream)' in text for text in self.logs))
        # unplugged: said, and nothing published
        os.remove(self.device)
        self.wait_for('the missing device said', lambda: any(
            f'cannot open joystick {self.device}: no such device' in text for text in self.logs))
        rospy.sleep(0.5)
        with self.lock:
            count = len(self.joys)
        rospy.sleep(1.0)
        self.assertEqual(len(self.joys), count, 'joy_node published with the device gone')
        # back, with the stick pushed left and A pressed (a button publishes at once;
        # the file ends right after, before axis changes would be coalesced): it reopens
        self.write_device(xbox_at_rest() + events((AXIS, 0, -32767), (BUTTON, 0, 1)))
        self.wait_for('a Joy message after the reconnection', lambda: self.joys[-1].axes[0] == 1.0)
        self.assertEqual(self.joys[-1].axes[1], 0.0)
        self.assertEqual(self.joys[-1].buttons[0], 1)


if __name__ == '__main__':
    rospy.init_node('joy_node_check')
    rostest.rosrun('lfd_actions', 'joy_node_check', JoyNodeTest)
