"""export_dataset: dataset files and capture_all bags as a LeRobot dataset (docs/recording.md).

    export_dataset INPUT... --format lerobot -o DIR [--fps N] [--task TEXT] [--segment [-d DATASET]]

The command itself is ``lfd_actions.export.command``; this adapter reads
bags with the rosbag API into plain values (``export.bags.BagStreams``) and
names the package's default dataset for ``--segment``.
"""
from __future__ import annotations

import os
from typing import Iterator, List, Optional, Tuple

import numpy as np
import rosbag

from lfd_actions.export.bags import (COLOUR_ENCODINGS, BagStreams, JointStates, ToolPoses, find_topics,
                                     recording_from_streams)
from lfd_actions.export.command import main as command_main
from lfd_actions.export.episodes import ImageStream, Recording
from lfd_actions.record.bag_export import image_to_array


def _seconds(stamp) -> float:
    return stamp.secs + stamp.nsecs * 1e-9


def _messages(bag: rosbag.Bag, topic: str):
    for _, message, when in bag.read_messages(topics=[topic]):
        yield message, _seconds(when)


def read_bag(path: str) -> Tuple[Recording, List[str]]:
    """The demonstration a bag holds, and notes on what was left out; ValueError with the reason."""
    try:
        with rosbag.Bag(path) as bag:
            types = {topic: info.msg_type for topic, info in bag.get_type_and_topic_info().topics.items()}
            topics = find_topics(types, path)
            streams = BagStreams(path, topics.driver, _joint_states(bag, topics.joint_states),
                                 _tool_poses(bag, topics.tool_pose))
            notes: List[str] = []
            if topics.velocity:
                rows = [(when, _twist(m)) for m, when in _messages(bag, topics.velocity)]
                streams.twist_times = np.array([r[0] for r in rows])
                streams.twists = np.array([r[1] for r in rows]).reshape(-1, 6)
            if topics.finger_goal:
                rows = [(when, (m.goal.fingers.finger1, m.goal.fingers.finger2))
                        for m, when in _messages(bag, topics.finger_goal)]
                streams.finger_times = np.array([r[0] for r in rows])
                streams.finger_counts = np.array([r[1] for r in rows]).reshape(-1, 2)
            for name, topic in topics.cameras.items():
                stream, why = _camera(bag, path, topic)
                if stream is None:
                    notes.append(f'camera {topic} left out: {why}')
                else:
                    streams.images[name] = stream
    except (OSError, rosbag.ROSBagException) as error:
        raise ValueError(f'{path}: cannot read the bag: {error}') from None
    recording, more = recording_from_streams(streams)
    return recording, notes + more


def _joint_states(bag, topic: str) -> JointStates:
    times, stamps, names, positions, velocities, efforts = [], [], [], [], [], []
    for message, when in _messages(bag, topic):
        times.append(when)
        stamps.append(_seconds(message.header.stamp))
        names.append(tuple(message.name))
        positions.append(tuple(message.position))
        velocities.append(tuple(message.velocity))
        efforts.append(tuple(message.effort))
    return JointStates(np.array(times), np.array(stamps), names, positions, velocities, efforts)


def _tool_poses(bag, topic: str) -> ToolPoses:
    times, stamps, positions, orientations = [], [], [], []
    for message, when in _messages(bag, topic):
        times.append(when)
        stamps.append(_seconds(message.header.stamp))
        p, q = message.pose.position, message.pose.orientation
        positions.append((p.x, p.y, p.z))
        orientations.append((q.x, q.y, q.z, q.w))
    return ToolPoses(np.array(times), np.array(stamps), np.array(positions).reshape(-1, 3),
                     np.array(orientations).reshape(-1, 4))


def _twist(message) -> Tuple[float, ...]:
    if hasattr(message, 'twist'):  # geometry_msgs/TwistStamped (jaco)
        linear, angular = message.twist.linear, message.twist.angular
        return (linear.x, linear.y, linear.z, angular.x, angular.y, angular.z)
    return (message.twist_linear_x, message.twist_linear_y, message.twist_linear_z,  # kinova_msgs/PoseVelocity
            message.twist_angular_x, message.twist_angular_y, message.twist_angular_z)


def _rgb(message) -> np.ndarray:
    pixels = image_to_array(message.encoding, message.height, message.width, message.step, message.data,
                            bool(message.is_bigendian))
    if pixels.ndim == 2:
        pixels = np.repeat(pixels[..., None], 3, axis=2)
    return np.ascontiguousarray(pixels[..., :3])


def _camera(bag, path: str, topic: str) -> Tuple[Optional[ImageStream], str]:
    """An image topic as a stream (read again when its video is written), or None and why not."""
    times, shapes, encodings = [], set(), set()
    for message, when in _messages(bag, topic):
        times.append(when)
        shapes.add((message.height, message.width))
        encodings.add(message.encoding)
    odd = sorted(encodings - set(COLOUR_ENCODINGS))
    if odd:
        return None, f'encoding {", ".join(odd)} is not 8-bit colour or grey'
    if len(shapes) != 1:
        return None, f'its images change size ({", ".join(f"{w}x{h}" for h, w in sorted(shapes))})'
    height, width = shapes.pop()

    def read() -> Iterator[np.ndarray]:
        with rosbag.Bag(path) as again:
            for message, _ in _messages(again, topic):
                yield _rgb(message)
    return ImageStream(np.array(times), (height, width, 3), read), ''


def default_primitives() -> Optional[str]:
    """The package's default dataset (the classifier's), where the package is found."""
    try:
        import rospkg
        path = os.path.join(rospkg.RosPack().get_path('lfd_actions'), 'data', 'default_demonstrations.csv')
    except Exception:  # rospkg.ResourceNotFound, or no ROS_PACKAGE_PATH
        return None
    return path if os.path.exists(path) else None


def main(argv: Optional[List[str]] = None) -> int:
    return command_main(argv, read_bag=read_bag, default_primitives=default_primitives())
