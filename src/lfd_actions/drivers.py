"""The facts of each MICO driver generation, written once (no ROS here).

Every layer reads them here: the simulator's profiles (``arm.driver_profiles``),
the teleop's configuration, the recorder's conventions, the URDF, and the
nodes that talk to a driver (``nodes.driver_link``, ``nodes.driver_messages``
turn the message type names into types). A branch on the generation is a
fact of this table (``raw_arm_angles``, ``velocity_message``,
``exact_command_rate``, ...), never a comparison with its name.

======================  ===========================  ==============================
                        ``jaco`` (2016 lab driver)   ``kinova`` (kinova-ros noetic)
======================  ===========================  ==============================
node                    ``mico_arm_driver``          ``m1n6s200_driver``
status rate             40 Hz                        100 Hz
command rate            40 Hz (the lab's joystick)   exactly 100 Hz
velocity command        geometry_msgs/TwistStamped   kinova_msgs/PoseVelocity
efforts                 sensor_msgs/JointState       kinova_msgs/JointAngles (torques),
                        on ``out/joint_efforts``     on ``out/joint_torques``; raw angles (deg)
                                                     on ``out/joint_angles``
joint state names       ``mico_joint_1..6``,         ``m1n6s200_joint_1..6``,
                        ``_finger_1..2`` (8)         ``_finger_1..2``, ``_finger_tip_1..2`` (10)
arm joint positions     2016 convention              raw actuator angles (rad)
arm joint velocities    raw angle rates (rad/s)      raw angle rates (rad/s)
finger positions        counts * 0.7 / 5000 rad      counts * 80 / 6800 deg, tips 0
finger counts           100 open .. 7200 closed      0 open .. 6800 closed
fingers goal reached    within 15 counts (the lab's  within 64 counts (the
                        ``mico_arm.launch``; the     driver's default,
                        driver's default is 2)       6400 * 0.01)
fingers feedback        the fingers' counts at       none (the driver's
                        10 Hz while a goal runs      ``publishFeedback`` is
                                                     commented out)
joint states for        ``/joint_states`` (the lab   ``<node>/out/joint_state``
clients                 launch remaps the driver's   (``kinova_robot.launch``
                        ``out/joint_state``)         remaps robot_state_publisher
                                                     to it instead)
======================  ===========================  ==============================

Finger angles come in each driver's own unit; the dataset, the classifier
and the performer use the 2016 driver's (``fingers_to_2016`` rescales so
that closed is closed in both, ``counts_from_2016`` goes back to counts).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Dict, List

import numpy as np

GENERATIONS = ('jaco', 'kinova')


@dataclass(frozen=True)
class DriverFacts:
    """Names, rates, topics, units and message types of one driver generation."""

    generation: str
    node_name: str             # the driver node's name: the namespace of its topics
    prefix: str                # of its joint and link names
    robot_name: str            # the URDF's robot (urdf/<robot_name>.urdf)
    hand_link: str             # the URDF's link after joint 6 (under the prefix)
    message_package: str       # of its finger position, fingers action and home service types
    velocity_message: str      # the type of its velocity commands, package/Type
    effort_message: str        # the type of what it publishes on effort_topic
    joint_angles_message: str  # the type of what it publishes on joint_angles_topic ('': none)
    status_rate: float         # Hz
    command_rate: float        # Hz, what a client should publish velocity commands at
    exact_command_rate: bool   # another rate misbehaves (kinova-ros queues commands)
    velocity_topic: str
    fingers_action: str
    home_service: str
    joint_state_topic: str
    tool_pose_topic: str
    finger_topic: str
    effort_topic: str
    joint_angles_topic: str    # its arm's raw angles (deg), '' if it publishes none
    finger_open: float         # counts
    finger_closed: float       # counts
    rad_per_count: float       # of the finger angle it publishes
    home_result: str
    finger_tips: bool          # joint states carry the finger tips too
    raw_arm_angles: bool       # arm joint positions are the raw actuator angles (else the 2016 convention)
    finger_tolerance: float    # counts: a fingers goal is reached this close (each finger)
    fingers_feedback: bool     # the fingers action publishes the fingers' counts while a goal runs
    joint_states_remapped: bool  # the driver's launch remaps out/joint_state to /joint_states

    FEEDBACK_RATE: ClassVar[float] = 10.0  # Hz, the fingers action's loop (both drivers' ``rate_hz``)

    @property
    def base_frame(self) -> str:
        return self.prefix + 'link_base'

    @property
    def joint_names(self) -> List[str]:
        names = [f'{self.prefix}joint_{i}' for i in range(1, 7)]
        names += [f'{self.prefix}joint_finger_{i}' for i in (1, 2)]
        if self.finger_tips:
            names += [f'{self.prefix}joint_finger_tip_{i}' for i in (1, 2)]
        return names

    def joint_states_topic(self, arm: str) -> str:
        """Where a client reads the joint states, ``arm`` being the driver's namespace.

        The 2016 lab's launch remaps the driver's ``out/joint_state`` to
        ``joint_states``; Kinova's ``kinova_robot.launch`` leaves it where the
        driver puts it and points robot_state_publisher there instead.
        """
        return 'joint_states' if self.joint_states_remapped else f'{arm}/{self.joint_state_topic}'

    @property
    def urdf_file(self) -> str:
        return self.robot_name + '.urdf'

    # --- finger units ------------------------------------------------------------

    def counts_to_angle(self, counts) -> np.ndarray:
        """Finger joint angle (rad, as this driver publishes it) of raw counts."""
        return np.asarray(counts, dtype=np.float64) * self.rad_per_count

    def angle_to_counts(self, angle) -> np.ndarray:
        return np.asarray(angle, dtype=np.float64) / self.rad_per_count

    @property
    def open_angle(self) -> float:
        """The open fingers' angle (rad, this driver's unit)."""
        return self.finger_open * self.rad_per_count

    @property
    def closed_angle(self) -> float:
        """The closed fingers' angle (rad, this driver's unit)."""
        return self.finger_closed * self.rad_per_count

    def fingers_to_2016(self, angles) -> np.ndarray:
        """This driver's finger angles in the 2016 driver's unit: closed is closed in both."""
        return np.asarray(angles, dtype=np.float64) * (JACO.closed_angle / self.closed_angle)

    def counts_from_2016(self, angles) -> np.ndarray:
        """Finger goals in this driver's counts for finger angles in the 2016 unit.

        The angle's share of the 2016 range, clipped to [0, 1], of this
        driver's range from open to closed.
        """
        share = np.clip((np.asarray(angles) - JACO.open_angle) / (JACO.closed_angle - JACO.open_angle), 0.0, 1.0)
        return self.finger_open + share * (self.finger_closed - self.finger_open)


# The table itself: each fact, for jaco and for kinova, side by side.
_TABLE = {
    'generation': GENERATIONS,
    'node_name': ('mico_arm_driver', 'm1n6s200_driver'),
    'prefix': ('mico_', 'm1n6s200_'),
    'robot_name': ('mico', 'm1n6s200'),
    'hand_link': ('link_hand', 'link_6'),
    'message_package': ('jaco_msgs', 'kinova_msgs'),
    'velocity_message': ('geometry_msgs/TwistStamped', 'kinova_msgs/PoseVelocity'),
    'effort_message': ('sensor_msgs/JointState', 'kinova_msgs/JointAngles'),
    'joint_angles_message': ('', 'kinova_msgs/JointAngles'),
    'status_rate': (40.0, 100.0),
    # The 2016 lab driver resends the last command every 10 ms and stops 0.25 s
    # after the last one; the lab's joystick published at 40 Hz. kinova-ros queues
    # commands for its 10 ms control loop: anything faster than 100 Hz fills its
    # buffer and the arm keeps moving after you stop.
    'command_rate': (40.0, 100.0),
    'exact_command_rate': (False, True),
    'velocity_topic': ('in/cartesian_velocity', 'in/cartesian_velocity'),
    'fingers_action': ('fingers/finger_positions', 'fingers_action/finger_positions'),
    'home_service': ('in/home_arm', 'in/home_arm'),
    'joint_state_topic': ('out/joint_state', 'out/joint_state'),
    'tool_pose_topic': ('out/tool_position', 'out/tool_pose'),
    'finger_topic': ('out/finger_position', 'out/finger_position'),
    'effort_topic': ('out/joint_efforts', 'out/joint_torques'),
    'joint_angles_topic': ('', 'out/joint_angles'),
    'finger_open': (100.0, 0.0),
    'finger_closed': (7200.0, 6800.0),
    'rad_per_count': (0.7 / 5000.0, math.radians(80.0 / 6800.0)),
    'home_result': ('JACO ARM HAS BEEN RETURNED HOME', 'KINOVA ARM HAS BEEN RETURNED HOME'),
    'finger_tips': (False, True),
    'raw_arm_angles': (False, True),
    'finger_tolerance': (15.0, 64.0),
    'fingers_feedback': (True, False),
    'joint_states_remapped': (True, False),
}
JACO, KINOVA = (DriverFacts(**{fact: values[column] for fact, values in _TABLE.items()})
                for column in range(len(GENERATIONS)))
DRIVERS: Dict[str, DriverFacts] = {'jaco': JACO, 'kinova': KINOVA}


def driver_facts(generation: str, what: str = 'driver') -> DriverFacts:
    """The facts of ``jaco`` or ``kinova``; ValueError naming the choices otherwise.

    ``what`` names the setting in the message (``driver``, ``convention``, ...).
    """
    if generation not in DRIVERS:
        raise ValueError(f'{what} must be one of {", ".join(GENERATIONS)}, got {generation!r}')
    return DRIVERS[generation]
