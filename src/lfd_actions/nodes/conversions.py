"""Between the core's Demonstration and the lfd_actions/Demonstration message."""
from __future__ import annotations

import genpy
import numpy as np
from geometry_msgs.msg import Pose

from lfd_actions.dataset import JOINT_NAMES, N_JOINTS, Demonstration, validate_label
from lfd_actions.drivers import JACO
from lfd_actions.msg import Demonstration as DemonstrationMsg
from lfd_actions.msg import DemonstrationSample

TOOL_FRAME = JACO.base_frame  # the tool pose's frame, as the dataset and the 2016 driver name it


def demonstration_to_msg(demo: Demonstration, frame_id: str = TOOL_FRAME) -> DemonstrationMsg:
    """The message holding every sample of ``demo`` (efforts included)."""
    message = DemonstrationMsg()
    message.label = demo.label
    message.joint_names = list(JOINT_NAMES)
    message.header.frame_id = frame_id
    if len(demo):
        message.header.stamp = genpy.Time.from_sec(float(demo.times[0]))
    for row in demo.samples:
        sample = DemonstrationSample()
        sample.stamp = genpy.Time.from_sec(float(row[0]))
        sample.position = row[1:25:3].tolist()
        sample.velocity = row[2:25:3].tolist()
        sample.effort = row[3:25:3].tolist()
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = row[25:28].tolist()
        (pose.orientation.x, pose.orientation.y,
         pose.orientation.z, pose.orientation.w) = row[28:32].tolist()
        sample.tool_pose = pose
        message.samples.append(sample)
    return message


def demonstration_from_msg(message: DemonstrationMsg, source: str = 'message') -> Demonstration:
    """The core's Demonstration; ValueError naming the problem if it cannot be one."""
    names = list(message.joint_names) or list(JOINT_NAMES)
    if len(names) != N_JOINTS:
        raise ValueError(f'expected {N_JOINTS} joints ({", ".join(JOINT_NAMES)}), '
                         f'got {len(names)}')
    validate_label(message.label)
    rows = np.empty((len(message.samples), 32))
    for index, sample in enumerate(message.samples):
        for field in ('position', 'velocity'):
            count = len(getattr(sample, field))
            if count != N_JOINTS:
                raise ValueError(f'sample {index}: {count} joint {field}s, expected {N_JOINTS}')
        efforts = list(sample.effort) if len(sample.effort) == N_JOINTS else [0.0] * N_JOINTS
        rows[index, 0] = sample.stamp.to_sec()
        rows[index, 1:25:3] = sample.position
        rows[index, 2:25:3] = sample.velocity
        rows[index, 3:25:3] = efforts
        pose = sample.tool_pose
        rows[index, 25:28] = (pose.position.x, pose.position.y, pose.position.z)
        rows[index, 28:32] = (pose.orientation.x, pose.orientation.y, pose.orientation.z,
                              pose.orientation.w)
    return Demonstration(rows, message.label, source)
