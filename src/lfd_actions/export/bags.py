"""A capture_all bag's streams, read as plain values, turned into a Recording (no ROS here).

The adapter ``lfd_actions.nodes.export_dataset`` reads the bag with rosbag
and hands over what each topic held (``BagStreams``); ``find_topics`` picks
the topics from their names and types, ``recording_from_streams`` pairs
joint states with tool poses and converts both drivers' units.

Every stream is timed by when the bag received it (the recorder's clock,
one for all topics). Joint states and tool poses are paired by their own
stamps, nearest within ``slop`` as the recorder pairs them (by the bag's
times where a topic's stamps are all zero). Kinova's raw joint angles and
finger units become the 2016 ones (``record.recording.SampleConverter``), as
in the dataset files; finger goals (counts) become target angles.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import Demonstration, validate_label
from ..drivers import driver_facts
from ..record.recording import SampleConverter
from .episodes import Commands, ImageStream, Recording

# How long the driver keeps moving on the last velocity command (s): the 2016
# driver resends it every 10 ms and stops 0.25 s after it; kinova-ros runs each
# command for one 10 ms cycle of its 100 Hz loop (two cycles here, for jitter).
COMMAND_HOLD = {'jaco': 0.25, 'kinova': 0.02}
SLOP = 0.01  # s, as record_demonstration's ~slop

# Topic name endings (after the driver's namespace) and message types of each stream.
JOINT_STATE_TOPICS = ('joint_states', 'out/joint_state')
TOOL_POSE_TOPICS = {'out/tool_position': 'jaco', 'out/tool_pose': 'kinova'}
VELOCITY_TOPIC = 'in/cartesian_velocity'
FINGER_GOAL_TOPICS = {'fingers/finger_positions/goal': 'jaco', 'fingers_action/finger_positions/goal': 'kinova'}
VELOCITY_TYPES = ('geometry_msgs/TwistStamped', 'kinova_msgs/PoseVelocity')
IMAGE_TYPE = 'sensor_msgs/Image'
COLOUR_ENCODINGS = ('rgb8', 'bgr8', 'rgba8', 'bgra8', 'mono8', '8UC1', '8UC3')


@dataclass
class Topics:
    """The topics of one bag that make a recording (None: absent)."""

    driver: str
    joint_states: str
    tool_pose: str
    velocity: Optional[str] = None
    finger_goal: Optional[str] = None
    cameras: Dict[str, str] = field(default_factory=dict)  # camera name: image topic


def _ends(topic: str, ending: str) -> bool:
    plain = topic.strip('/')
    return plain == ending or plain.endswith('/' + ending)


def camera_name(topic: str) -> str:
    """A camera's feature name from its topic: 'xtion_camera/rgb/image_raw' -> 'xtion_camera'."""
    parts = [p for p in topic.strip('/').split('/') if p]
    while len(parts) > 1 and parts[-1] in ('image_raw', 'image_color', 'image_rect_color', 'image', 'rgb'):
        parts.pop()
    return '_'.join(parts) or 'camera'


def find_topics(types: Dict[str, str], source: str) -> Topics:
    """The arm's, the commands' and the cameras' topics among ``types`` (topic: message type).

    ValueError naming what is there when the arm's joint states or tool pose are missing.
    """
    poses = [(t, d) for t, kind in types.items() for end, d in TOOL_POSE_TOPICS.items()
             if kind == 'geometry_msgs/PoseStamped' and _ends(t, end)]
    joints = [t for t, kind in sorted(types.items()) if kind == 'sensor_msgs/JointState'
              and any(_ends(t, end) for end in JOINT_STATE_TOPICS)]
    if not poses or not joints:
        missing = ' and '.join(n for n, found in (('joint states (joint_states or <driver>/out/joint_state)',
                                                   joints),
                                                  ('a tool pose (<driver>/out/tool_position or '
                                                   '<driver>/out/tool_pose)', poses)) if not found)
        held = ', '.join(f'{t} ({k})' for t, k in sorted(types.items())) or 'no topics'
        raise ValueError(f'{source}: no arm topics: it lacks {missing}; it holds {held}')
    if len(poses) > 1:
        raise ValueError(f'{source}: several tool pose topics ({", ".join(t for t, _ in poses)}): '
                         'one driver per bag')
    pose, driver = poses[0]
    # where the driver's launch leaves the joint states (kinova_robot.launch: the driver's own topic); if both exist
    facts = driver_facts(driver)
    wanted = 'joint_states' if facts.joint_states_remapped else facts.joint_state_topic
    joint = next((t for t in joints if _ends(t, wanted)), joints[0])
    velocity = next((t for t, k in sorted(types.items()) if k in VELOCITY_TYPES and _ends(t, VELOCITY_TOPIC)),
                    None)
    goal = next((t for t, k in sorted(types.items())
                 for end in FINGER_GOAL_TOPICS if _ends(t, end) and k.endswith('SetFingersPositionActionGoal')),
                None)
    cameras = {}
    for topic, kind in sorted(types.items()):
        if kind == IMAGE_TYPE and 'depth' not in topic:
            cameras.setdefault(camera_name(topic), topic)
    return Topics(driver, joint, pose, velocity, goal, cameras)


@dataclass
class JointStates:
    """Joint state messages: bag times (k,), stamps (k,), and per message names and values."""

    times: np.ndarray
    stamps: np.ndarray
    names: List[Sequence[str]]
    positions: List[Sequence[float]]
    velocities: List[Sequence[float]]
    efforts: List[Sequence[float]]


@dataclass
class ToolPoses:
    times: np.ndarray
    stamps: np.ndarray
    positions: np.ndarray     # (k, 3) m
    orientations: np.ndarray  # (k, 4) x, y, z, w


@dataclass
class BagStreams:
    """What a bag's topics held, as plain values (see the module docstring)."""

    source: str
    driver: str
    joint_states: JointStates
    tool_poses: ToolPoses
    twist_times: Optional[np.ndarray] = None   # None: no velocity topic
    twists: Optional[np.ndarray] = None        # (k, 6) m/s, rad/s
    finger_times: Optional[np.ndarray] = None  # None: no finger goal topic
    finger_counts: Optional[np.ndarray] = None  # (m, 2) driver counts
    images: Dict[str, ImageStream] = field(default_factory=dict)

    @property
    def has_commands(self) -> bool:
        return self.twist_times is not None or self.finger_times is not None


def finger_goal_angles(driver: str, counts: np.ndarray) -> np.ndarray:
    """Finger goals in driver counts as target angles (rad, the 2016 convention)."""
    counts = np.asarray(counts, dtype=np.float64)
    facts = driver_facts(driver)
    return facts.fingers_to_2016(facts.counts_to_angle(counts))


def pair_nearest(times: np.ndarray, others: np.ndarray, slop: float) -> np.ndarray:
    """For each of ``times``, the index of the nearest of ``others`` (sorted) within ``slop``, else -1."""
    if others.size == 0:
        return np.full(times.size, -1)
    right = np.clip(np.searchsorted(others, times), 1, others.size - 1) if others.size > 1 \
        else np.zeros(times.size, dtype=int)
    left = np.maximum(right - 1, 0)
    nearer = np.where(np.abs(others[left] - times) <= np.abs(others[right] - times), left, right)
    return np.where(np.abs(others[nearer] - times) <= slop + 1e-12, nearer, -1)


def _clock(stamps: np.ndarray, times: np.ndarray) -> np.ndarray:
    """A topic's own stamps, or its bag times where it stamps nothing."""
    return times if stamps.size == 0 or not np.any(stamps) else stamps


def recording_from_streams(streams: BagStreams, label: str = '',
                           slop: float = SLOP) -> Tuple[Recording, List[str]]:
    """The bag's demonstration (and what was left out, as notes); ValueError if it has none."""
    validate_label(label)
    joints, poses = streams.joint_states, streams.tool_poses
    where = streams.source
    if joints.times.size == 0 or poses.times.size == 0:
        raise ValueError(f'{where}: the arm topics hold {joints.times.size} joint states and '
                         f'{poses.times.size} tool poses: nothing to export')
    order = np.argsort(_clock(poses.stamps, poses.times), kind='stable')
    pose_clock = _clock(poses.stamps, poses.times)[order]
    partner = pair_nearest(_clock(joints.stamps, joints.times), pose_clock, slop)
    converter = SampleConverter(streams.driver)
    rows, refused, notes = [], {}, []
    for i in np.flatnonzero(partner >= 0):
        p = order[partner[i]]
        try:
            row = converter.row(float(joints.times[i]), joints.names[i], joints.positions[i],
                                joints.velocities[i], joints.efforts[i], poses.positions[p], poses.orientations[p])
        except ValueError as error:
            refused[str(error)] = refused.get(str(error), 0) + 1
            continue
        if rows and row[0] <= rows[-1][0]:
            continue
        rows.append(row)
    unpaired = int(np.sum(partner < 0))
    if unpaired:
        notes.append(f'{unpaired} of {joints.times.size} joint states had no tool pose within {slop} s')
    for reason, count in refused.items():
        notes.append(f'{count} joint states refused: {reason}')
    if len(rows) < 2:
        raise ValueError(f'{where}: {len(rows)} joint state(s) paired with a tool pose; a demonstration '
                         f'needs 2 or more{" (" + "; ".join(notes) + ")" if notes else ""}')
    demo = Demonstration(np.array(rows), label, where)
    commands = None
    if streams.has_commands:
        empty = np.zeros(0)
        twist_times = streams.twist_times if streams.twist_times is not None else empty
        twists = streams.twists if streams.twists is not None else np.zeros((0, 6))
        finger_times = streams.finger_times if streams.finger_times is not None else empty
        counts = streams.finger_counts if streams.finger_counts is not None else np.zeros((0, 2))
        commands = Commands(twist_times, twists, finger_times,
                            finger_goal_angles(streams.driver, np.asarray(counts).reshape(-1, 2)),
                            COMMAND_HOLD[streams.driver])
    return Recording(demo, commands, dict(streams.images)), notes
