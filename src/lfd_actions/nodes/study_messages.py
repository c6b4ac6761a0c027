"""What the study's nodes share: the scene's objects from ~objects, the layouts' folder."""
from __future__ import annotations

import os
from typing import Dict

import numpy as np
import rospkg

from lfd_actions.arm.scene import ObjectState


def objects_from_msg(message) -> Dict[str, ObjectState]:
    """An lfd_actions/SceneObjects message as ``name -> ObjectState``."""
    states = {}
    for index, name in enumerate(message.names):
        pose, twist = message.poses[index], message.twists[index]
        states[name] = ObjectState(
            np.array([pose.position.x, pose.position.y, pose.position.z]),
            np.array([pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w]),
            np.array([twist.linear.x, twist.linear.y, twist.linear.z]),
            np.array([twist.angular.x, twist.angular.y, twist.angular.z]),
            bool(message.held[index]) if index < len(message.held) else False)
    return states


def config_dir() -> str:
    """The package's config/ folder, where the layouts are."""
    return os.path.join(rospkg.RosPack().get_path('lfd_actions'), 'config')
