"""joy_node: the Linux joystick device as sensor_msgs/Joy, for machines without ROS ``joy``.

Publishes ``joy`` (sensor_msgs/Joy) with the joy driver's axes and buttons
convention (``lfd_actions.teleop.joystick``). While the device is missing or
unplugged it says so once and retries every ``~retry_interval``; nothing is
published meanwhile, so the teleop's ``~joy_timeout`` stops the arm.
"""
from __future__ import annotations

import threading

import rospy
from sensor_msgs.msg import Joy

from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.parameters import Parameter
from lfd_actions.teleop.joystick import JoystickReader

PARAMETERS = [
    Parameter('dev', '/dev/input/js0', '', 'the joystick device (Linux joystick API)'),
    Parameter('deadzone', 0.05, '', 'axis values within this of centre read 0 (rescaled beyond, '
              'as joy does)', minimum=0.0, maximum=0.9),
    Parameter('autorepeat_rate', 20.0, 'Hz', 'republish the last reading this often while '
              'nothing changes (0 = never; joy\'s default is 0, the teleop needs repeats)',
              minimum=0.0),
    Parameter('coalesce_interval', 0.001, 's', 'axis changes within this are published as one '
              'message', minimum=0.0),
    Parameter('default_trig_val', False, '', 'report the axes\' initial values at open (false: '
              'an axis reads 0 until first moved, as in joy)'),
    Parameter('retry_interval', 1.0, 's', 'how often a missing or unplugged device is reopened',
              minimum=0.05),
]

_LOG = {'info': rospy.loginfo, 'warn': rospy.logwarn, 'error': rospy.logerr}


class JoyNode:
    """Reads the device in a thread and publishes every reading on ``joy``."""

    def __init__(self, values: dict):
        self.publisher = rospy.Publisher('joy', Joy, queue_size=10)
        self.reader = JoystickReader(
            values['dev'], self.publish, lambda level, text: _LOG[level]('joy_node: %s', text),
            deadzone=values['deadzone'], autorepeat_rate=values['autorepeat_rate'],
            coalesce_interval=values['coalesce_interval'],
            default_trig_val=values['default_trig_val'], retry_interval=values['retry_interval'])
        self.thread = threading.Thread(target=self.reader.run,
                                       args=(lambda: not rospy.is_shutdown(),),
                                       name='joystick', daemon=True)
        self.thread.start()

    def publish(self, axes, buttons) -> None:
        message = Joy(axes=axes, buttons=buttons)
        message.header.stamp = rospy.Time.now()
        try:
            self.publisher.publish(message)
        except rospy.ROSException:      # shutting down
            pass


def main() -> None:
    raise SystemExit(run_adapter('joy_node', PARAMETERS, JoyNode))
