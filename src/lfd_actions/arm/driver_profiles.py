"""What each MICO driver generation publishes, named and measured its way (no ROS here).

The simulator keeps one physical arm (angles in the 2016 convention, see
``kinematics``); a ``DriverProfile`` turns its state into what a driver
generation would publish, and driver units (finger counts) into the
simulator's, so the node itself only wires messages.

======================  ===========================  ==============================
                        ``jaco`` (2016 lab driver)   ``kinova`` (kinova-ros noetic)
======================  ===========================  ==============================
node                    ``mico_arm_driver``          ``m1n6s200_driver``
status rate             40 Hz                        100 Hz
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

Joint efforts follow the velocities: raw actuator direction, N m; fingers 0
(neither driver measures finger torque).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, List, Optional, Sequence, Tuple

import numpy as np

from . import kinematics as kin

GENERATIONS = ('jaco', 'kinova')


@dataclass(frozen=True)
class DriverProfile:
    """Names, rates, units and topics of one driver generation."""

    generation: str
    node_name: str
    prefix: str
    status_rate: float  # Hz
    command_rate: float  # Hz, what a client should publish velocity commands at
    velocity_topic: str
    fingers_action: str
    home_service: str
    joint_state_topic: str
    tool_pose_topic: str
    finger_topic: str
    effort_topic: str
    finger_open: float  # counts
    finger_closed: float  # counts
    rad_per_count: float
    home_result: str
    finger_tips: bool
    finger_tolerance: float  # counts: a fingers goal is reached this close (each finger)
    fingers_feedback: bool  # the fingers action publishes the fingers' counts while a goal runs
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
        return 'mico.urdf' if self.generation == 'jaco' else 'm1n6s200.urdf'

    # --- fingers ---------------------------------------------------------------

    def counts_to_angle(self, counts) -> np.ndarray:
        """Finger joint angle (rad, as this driver publishes it) of raw counts."""
        return np.asarray(counts, dtype=np.float64) * self.rad_per_count

    def angle_to_counts(self, angle) -> np.ndarray:
        return np.asarray(angle, dtype=np.float64) / self.rad_per_count

    def clamp_counts(self, counts: Sequence[float]) -> Tuple[np.ndarray, List[str]]:
        """Finger goals (counts) within this driver's range, and what was clamped.

        Raises ValueError for NaN or infinite goals.
        """
        goal = np.asarray(counts, dtype=np.float64)
        if not np.all(np.isfinite(goal)):
            raise ValueError(f'finger goal holds NaN or infinity: {goal.tolist()}')
        clamped = np.clip(goal, self.finger_open, self.finger_closed)
        notes = [f'finger{i + 1} {g:g} clamped to {c:g}'
                 for i, (g, c) in enumerate(zip(goal, clamped)) if g != c]
        return clamped, notes

    # --- what the driver publishes ----------------------------------------------

    def joint_state(self, joint_positions: np.ndarray, joint_velocities: np.ndarray,
                    joint_efforts: np.ndarray) -> Tuple[List[float], List[float], List[float]]:
        """Positions, velocities and efforts of ``joint_names`` from the simulator's state.

        The simulator's angles are the 2016 convention for the arm and this
        driver's finger angles.
        """
        arm = np.asarray(joint_positions[:6], dtype=np.float64)
        fingers = np.asarray(joint_positions[6:8], dtype=np.float64)
        raw_rates = kin.joint_rates_to_raw(joint_velocities[:6])
        raw_efforts = np.asarray(joint_efforts[:6], dtype=np.float64) * kin.RAW_TO_JOINT_SIGN
        arm_positions = arm if self.generation == 'jaco' else kin.joint_to_raw(arm)
        extra = 2 if self.finger_tips else 0
        positions = list(arm_positions) + list(fingers) + [0.0] * extra
        velocities = list(raw_rates) + [0.0] * (2 + extra)
        efforts = list(raw_efforts) + [0.0] * (2 + extra)
        return ([float(v) for v in positions], [float(v) for v in velocities],
                [float(v) for v in efforts])

    def finger_counts(self, finger_angles: Sequence[float]) -> Tuple[float, float, float]:
        """finger1, finger2, finger3 of ``out/finger_position`` (finger3 is 0 on the MICO)."""
        counts = self.angle_to_counts(finger_angles)
        return float(counts[0]), float(counts[1]), 0.0


STALL_TIME = 0.5  # s without finger progress: the drivers' action gives up


class FingerGoal:
    """One goal of the fingers action, judged as the drivers' action servers do.

    ``counts`` is the goal in this driver's raw units; it is clamped to the
    range (``notes`` says what was clamped; a goal for finger3, which the
    two-finger MICO lacks, is noted and ignored). ValueError for NaN or
    infinite goals. ``check`` then says when the fingers got there (each
    within ``tolerance`` counts; None: the profile's ``finger_tolerance``),
    or stalled (no progress for ``STALL_TIME``, as when they hold an object).
    """

    def __init__(self, profile: DriverProfile, counts: Sequence[float], finger3: float, now: float,
                 angles: Sequence[float], tolerance: Optional[float] = None):
        self.profile = profile
        self.counts, self.notes = profile.clamp_counts(counts)
        if finger3 != 0:
            self.notes.append('finger3 ignored: the MICO has two fingers')
        self.angles = profile.counts_to_angle(self.counts)
        counts_tolerance = profile.finger_tolerance if tolerance is None else tolerance
        if not (counts_tolerance >= 0 and np.isfinite(counts_tolerance)):
            raise ValueError(f'fingers tolerance must be 0 or more counts, got {counts_tolerance!r}')
        self.tolerance = float(profile.counts_to_angle(counts_tolerance))  # rad
        self._progress_at, self._last = now, np.asarray(angles, dtype=np.float64).copy()

    def reached(self, angles: Sequence[float]) -> bool:
        return bool(np.max(np.abs(np.asarray(angles) - self.angles)) <= self.tolerance)

    def check(self, now: float, angles: Sequence[float]) -> str:
        """'reached', 'stalled' or '' (still going)."""
        angles = np.asarray(angles, dtype=np.float64)
        if self.reached(angles):
            return 'reached'
        if np.max(np.abs(angles - self._last)) > 1e-3:
            self._progress_at, self._last = now, angles.copy()
        elif now - self._progress_at > STALL_TIME:
            return 'stalled'
        return ''


JACO = DriverProfile(
    generation='jaco', node_name='mico_arm_driver', prefix='mico_', status_rate=40.0, command_rate=40.0,
    velocity_topic='in/cartesian_velocity', fingers_action='fingers/finger_positions',
    home_service='in/home_arm', joint_state_topic='out/joint_state', tool_pose_topic='out/tool_position',
    finger_topic='out/finger_position', effort_topic='out/joint_efforts',
    finger_open=kin.JACO_FINGER_OPEN, finger_closed=kin.JACO_FINGER_CLOSED,
    rad_per_count=kin.JACO_RAD_PER_COUNT, home_result='JACO ARM HAS BEEN RETURNED HOME',
    finger_tips=False, finger_tolerance=15.0, fingers_feedback=True, joint_states_remapped=True)

KINOVA = DriverProfile(
    generation='kinova', node_name='m1n6s200_driver', prefix='m1n6s200_', status_rate=100.0,
    command_rate=100.0, velocity_topic='in/cartesian_velocity',
    fingers_action='fingers_action/finger_positions', home_service='in/home_arm',
    joint_state_topic='out/joint_state', tool_pose_topic='out/tool_pose',
    finger_topic='out/finger_position', effort_topic='out/joint_torques',
    finger_open=kin.KINOVA_FINGER_OPEN, finger_closed=kin.KINOVA_FINGER_CLOSED,
    rad_per_count=kin.KINOVA_RAD_PER_COUNT, home_result='KINOVA ARM HAS BEEN RETURNED HOME',
    finger_tips=True, finger_tolerance=64.0, fingers_feedback=False, joint_states_remapped=False)


def profile(generation: str) -> DriverProfile:
    """The profile of ``jaco`` or ``kinova``; ValueError naming the choices otherwise."""
    profiles = {'jaco': JACO, 'kinova': KINOVA}
    if generation not in profiles:
        raise ValueError(f'driver must be one of {", ".join(GENERATIONS)}, got {generation!r}')
    return profiles[generation]
