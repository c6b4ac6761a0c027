"""The message types of each arm driver generation, and its velocity command.

Shared by the nodes that speak to the driver (``xbox_teleop``,
``command_guard``): the 2016 lab driver takes geometry_msgs/TwistStamped,
kinova-ros takes kinova_msgs/PoseVelocity (no header).
"""
from __future__ import annotations

from typing import NamedTuple, Sequence

import rospy
from geometry_msgs.msg import TwistStamped

TOOL_FRAME = 'mico_link_base'


class DriverTypes(NamedTuple):
    finger_position: type
    velocity: type
    fingers_action: type
    fingers_goal: type
    fingers_result: type
    home: type


def driver_types(driver: str) -> DriverTypes:
    """The message, action and service types of ``jaco`` or ``kinova``."""
    if driver == 'kinova':
        from kinova_msgs.msg import (FingerPosition, PoseVelocity, SetFingersPositionAction,
                                     SetFingersPositionGoal, SetFingersPositionResult)
        from kinova_msgs.srv import HomeArm
        return DriverTypes(FingerPosition, PoseVelocity, SetFingersPositionAction,
                           SetFingersPositionGoal, SetFingersPositionResult, HomeArm)
    from jaco_msgs.msg import (FingerPosition, SetFingersPositionAction, SetFingersPositionGoal,
                               SetFingersPositionResult)
    from jaco_msgs.srv import HomeArm
    return DriverTypes(FingerPosition, TwistStamped, SetFingersPositionAction,
                       SetFingersPositionGoal, SetFingersPositionResult, HomeArm)


def velocity_message(kind: type, velocity: Sequence[float], stamp=None):
    """A ``kind`` command (TwistStamped or PoseVelocity) of linear + angular ``velocity``."""
    if kind is TwistStamped:
        message = TwistStamped()
        message.header.stamp = stamp if stamp is not None else rospy.Time.now()
        message.header.frame_id = TOOL_FRAME
        (message.twist.linear.x, message.twist.linear.y, message.twist.linear.z,
         message.twist.angular.x, message.twist.angular.y, message.twist.angular.z) = velocity
        return message
    return kind(*velocity)


def twist_values(message) -> tuple:
    """linear x, y, z and angular x, y, z of a TwistStamped."""
    linear, angular = message.twist.linear, message.twist.angular
    return (linear.x, linear.y, linear.z, angular.x, angular.y, angular.z)


def command_values(message) -> tuple:
    """linear x, y, z and angular x, y, z of a velocity command of either driver (TwistStamped, PoseVelocity)."""
    if hasattr(message, 'twist'):
        return twist_values(message)
    return (message.twist_linear_x, message.twist_linear_y, message.twist_linear_z,
            message.twist_angular_x, message.twist_angular_y, message.twist_angular_z)
