#!/usr/bin/env python3
"""On the robot's side: prints each tool pose and velocity command the driver gets.

``tool_probe.py DRIVER`` (``jaco`` or ``kinova``) prints ``pose WALL X Y Z``
for every tool pose, ``command WALL VX VY VZ SENT`` for every velocity command
and ``fingers WALL F1 F2 0`` for every finger position arriving on the
driver's topic, ``WALL`` being this machine's clock when it arrived (the two
namespaces share it), so a test lines them up with when it cut the link, and
``SENT`` the command's own stamp (when the teleop sent it; ``nan`` for
kinova-ros's PoseVelocity, which has none): on a busy machine a command sent
before the cut can be read here well after it.
"""
import sys
import threading
import time

import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped

from lfd_actions.arm import driver_profiles


def main():
    profile = driver_profiles.profile(sys.argv[1])
    rospy.init_node('tool_probe', disable_signals=True)
    node = '/' + profile.node_name
    lock = threading.Lock()  # one line at a time from the two callbacks' threads

    def say(text):
        with lock:
            print(text, flush=True)

    def on_pose(message):
        p = message.pose.position
        say(f'pose {time.time():.4f} {p.x:.6f} {p.y:.6f} {p.z:.6f}')

    def on_command(message):
        if hasattr(message, 'twist_linear_x'):
            v = (message.twist_linear_x, message.twist_linear_y, message.twist_linear_z)
        else:
            v = (message.twist.linear.x, message.twist.linear.y, message.twist.linear.z)
        sent = message.header.stamp.to_sec() if hasattr(message, 'header') else float('nan')
        say(f'command {time.time():.4f} {v[0]:.4f} {v[1]:.4f} {v[2]:.4f} {sent:.4f}')

    def on_fingers(message):
        say(f'fingers {time.time():.4f} {message.finger1:.1f} {message.finger2:.1f} 0')

    if profile.generation == 'jaco':
        velocity_type = TwistStamped
        from jaco_msgs.msg import FingerPosition
    else:
        from kinova_msgs.msg import FingerPosition
        from kinova_msgs.msg import PoseVelocity as velocity_type
    rospy.Subscriber(f'{node}/{profile.finger_topic}', FingerPosition, on_fingers, queue_size=100)
    rospy.Subscriber(f'{node}/{profile.tool_pose_topic}', PoseStamped, on_pose, queue_size=100)
    rospy.Subscriber(f'{node}/{profile.velocity_topic}', velocity_type, on_command, queue_size=100)
    rospy.spin()


if __name__ == '__main__':
    main()
