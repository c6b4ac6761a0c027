"""The message types of each arm driver generation, and its commands and readings as values.

The types are named in the facts table (``lfd_actions.drivers``) and looked
up here, once, for every node that speaks to a driver (``xbox_teleop``,
``command_guard``, the ``driver_link`` of the recording and performing
nodes, ``mico_sim``): the 2016 lab driver takes geometry_msgs/TwistStamped,
kinova-ros takes kinova_msgs/PoseVelocity (no header).
"""
from __future__ import annotations

import importlib
from typing import NamedTuple, Optional, Sequence

import rospy
from geometry_msgs.msg import TwistStamped

from lfd_actions.drivers import DriverFacts
from lfd_actions.nodes.conversions import TOOL_FRAME


class DriverTypes(NamedTuple):
    finger_position: type
    velocity: type
    fingers_action: type
    fingers_goal: type
    fingers_result: type
    fingers_feedback: type
    home: type
    home_response: type
    effort: type
    joint_angles: Optional[type]  # None: the driver publishes no joint angles of its own


def message_type(name: str) -> type:
    """The class of a message named ``package/Type``."""
    package, _, kind = name.partition('/')
    return getattr(importlib.import_module(package + '.msg'), kind)


def driver_types(driver: DriverFacts) -> DriverTypes:
    """The message, action and service types of a driver generation."""
    messages = importlib.import_module(driver.message_package + '.msg')
    services = importlib.import_module(driver.message_package + '.srv')
    return DriverTypes(
        messages.FingerPosition, message_type(driver.velocity_message), messages.SetFingersPositionAction,
        messages.SetFingersPositionGoal, messages.SetFingersPositionResult, messages.SetFingersPositionFeedback,
        services.HomeArm,
        services.HomeArmResponse, message_type(driver.effort_message),
        message_type(driver.joint_angles_message) if driver.joint_angles_message else None)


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


def velocity_values(message) -> tuple:
    """linear x, y, z and angular x, y, z of either driver's command (TwistStamped or PoseVelocity)."""
    if hasattr(message, 'twist'):
        return twist_values(message)
    return (message.twist_linear_x, message.twist_linear_y, message.twist_linear_z,
            message.twist_angular_x, message.twist_angular_y, message.twist_angular_z)
