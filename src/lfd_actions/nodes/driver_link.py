"""The nodes' link to the arm driver: its topics paired, its joints ordered, its units converted.

Every node that reads the driver's samples (``demonstrate``,
``perform_action``, ``record_demonstration``, ``recognize_live``) pairs the
joint states (``joint_states``, or kinova's ``<arm>/out/joint_state``) with
the driver's tool pose by approximate time (message_filters) through
``pair_with_tool_pose``, and hands the pair on as
plain values (``sample_values``). The two that also drive the arm
(``demonstrate``, ``perform_action``) hold a ``DriverLink``: the latest
tool pose, the arm joints in the 2016 convention and the fingers in the
2016 driver's unit (kinova's raw angles and finger angles converted, as the
recorder converts them), velocity commands in the driver's type, and the
fingers action through ``OrderedActionClient``.
"""
from __future__ import annotations

import threading
import time
from typing import Callable, NamedTuple, Optional, Sequence, Tuple

import actionlib
import message_filters
import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from lfd_actions.arm import kinematics
from lfd_actions.drivers import DriverFacts
from lfd_actions.nodes.driver_messages import driver_types, velocity_message
from lfd_actions.record.recording import joint_order
from lfd_actions.rotations import quaternion_to_matrix

# Fingers this close to a goal (of their range) are there already: no goal is sent.
ALREADY_THERE = 0.01
# Messages of each topic waiting for a partner (message_filters' queue).
PAIRING_QUEUE = 50
# Messages each subscriber of the recording nodes holds for its callback (demonstrate's
# and perform_action's: rospy's default, unbounded).
RECORDER_QUEUE = 50


class OrderedActionClient(actionlib.SimpleActionClient):
    """SimpleActionClient without its send_goal race.

    It learns its goal handle only when ``send_goal`` returns, but the
    server's answer may come first (a fast simulated arm, a busy machine):
    the client then drops the transition ("not tracking") and can miss the
    result. Transitions here wait until ``send_goal`` has returned.
    """

    def __init__(self, *args, **kwargs):
        self._sending = threading.RLock()
        super().__init__(*args, **kwargs)

    def send_goal(self, *args, **kwargs):
        with self._sending:
            super().send_goal(*args, **kwargs)

    def _handle_transition(self, gh):
        with self._sending:
            super()._handle_transition(gh)

    def _handle_feedback(self, gh, feedback):
        with self._sending:
            super()._handle_feedback(gh, feedback)


class Pairing(NamedTuple):
    joints: message_filters.Subscriber
    poses: message_filters.Subscriber
    sync: message_filters.ApproximateTimeSynchronizer

    @property
    def topics(self):
        """The resolved names of the joint states and the tool pose."""
        return self.joints.name, self.poses.name


def pair_with_tool_pose(driver: DriverFacts, namespace: str, slop: float,
                        on_pair: Callable[[JointState, PoseStamped], None], on_joints: Optional[Callable] = None,
                        on_pose: Optional[Callable] = None, queue_size: Optional[int] = None) -> Pairing:
    """The driver's joint states paired with its tool pose when stamped within ``slop`` s: ``on_pair(joints, pose)``.

    ``namespace`` is the driver's; the joint states are where its clients
    read them (``DriverFacts.joint_states_topic``). ``on_joints`` and
    ``on_pose`` see every message of their topic first. ``queue_size`` is
    the subscribers' (None: rospy's default, unbounded).
    """
    options = {} if queue_size is None else {'queue_size': queue_size}
    joints = message_filters.Subscriber(driver.joint_states_topic(namespace), JointState, **options)
    poses = message_filters.Subscriber(f'{namespace}/{driver.tool_pose_topic}', PoseStamped, **options)
    if on_joints is not None:
        joints.registerCallback(on_joints)
    if on_pose is not None:
        poses.registerCallback(on_pose)
    sync = message_filters.ApproximateTimeSynchronizer([joints, poses], PAIRING_QUEUE, slop)
    sync.registerCallback(on_pair)
    return Pairing(joints, poses, sync)


def sample_values(joints: JointState, pose: PoseStamped) -> tuple:
    """A pair as the recorder takes it: stamp, names, positions, velocities, efforts, tool position, orientation."""
    p, q = pose.pose.position, pose.pose.orientation
    return (joints.header.stamp.to_sec(), joints.name, joints.position, joints.velocity, joints.effort,
            (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))


class DriverLink:
    """What a node that drives the arm knows of the driver, and how it commands it.

    ``on_pose`` and ``on_joints`` take the driver's messages; ``pose`` is
    the latest tool pose (stamp, position, 3x3 rotation; None before the
    first), ``joints`` the six arm joints (rad, 2016 convention) and
    ``fingers`` the two finger angles (rad, the 2016 driver's unit) of the
    latest joint states, stamped ``joints_stamp``.
    """

    def __init__(self, driver: DriverFacts, namespace: str):
        self.driver, self.namespace = driver, namespace
        self.types = driver_types(driver)
        self.velocity = rospy.Publisher(self.name(driver.velocity_topic), self.types.velocity, queue_size=1)
        self.fingers_client = OrderedActionClient(self.name(driver.fingers_action), self.types.fingers_action)
        self.pose: Optional[Tuple[float, np.ndarray, np.ndarray]] = None
        self.pose_arrival = 0.0  # time.monotonic() of the latest pose's arrival
        self.joints: Optional[np.ndarray] = None
        self.fingers: Optional[np.ndarray] = None
        self.joints_stamp = -1.0

    def name(self, topic: str) -> str:
        """A topic, action or service of the driver."""
        return f'{self.namespace}/{topic}'

    def pair(self, slop: float, on_pair: Callable[[JointState, PoseStamped], None]) -> Pairing:
        """The driver's joint states and tool pose paired (``pair_with_tool_pose``), read here first."""
        return pair_with_tool_pose(self.driver, self.namespace, slop, on_pair, on_joints=self.on_joints,
                                   on_pose=self.on_pose)

    def on_pose(self, message: PoseStamped) -> None:
        p, q = message.pose.position, message.pose.orientation
        self.pose = (message.header.stamp.to_sec(), np.array([p.x, p.y, p.z]),
                     quaternion_to_matrix([q.x, q.y, q.z, q.w]))
        self.pose_arrival = time.monotonic()

    def on_joints(self, message: JointState) -> None:
        """The arm joints and fingers by name, converted; joint states without the MICO's joints are ignored."""
        try:
            order = joint_order(message.name)
        except ValueError:
            return
        arm = np.array([message.position[i] for i in order[:6]])
        fingers = np.array([message.position[i] for i in order[6:8]])
        self.joints = kinematics.raw_to_joint(arm) if self.driver.raw_arm_angles else arm
        self.fingers = self.driver.fingers_to_2016(fingers)
        self.joints_stamp = message.header.stamp.to_sec()

    def publish_velocity(self, velocity: Sequence[float]) -> None:
        """A velocity command (linear, angular; m/s, rad/s) in the driver's type."""
        self.velocity.publish(velocity_message(self.types.velocity, [float(v) for v in velocity]))

    def fingers_goal(self, counts: Sequence[float]):
        """A goal of the fingers action: finger 1 and 2 to ``counts`` (the driver's raw unit)."""
        goal = self.types.fingers_goal()
        goal.fingers.finger1, goal.fingers.finger2 = float(counts[0]), float(counts[1])
        return goal

    def fingers_at(self, counts: float) -> bool:
        """Whether the latest fingers are both within ALREADY_THERE of their range of ``counts``."""
        driver = self.driver
        target = driver.fingers_to_2016(driver.counts_to_angle(counts))
        span = driver.fingers_to_2016(driver.counts_to_angle(driver.finger_closed - driver.finger_open))
        return bool(np.max(np.abs(self.fingers - target)) < ALREADY_THERE * span)
