"""Where a scripted hand should go, and the twist that takes it there (pure numpy).

Shared by the simulator's grasp trials (which command twists) and the
scripted operator (which turns the same twists into stick deflections).
A block is grasped from above: the tool's z axis (the approach) points
down and its x axis, along which the fingers close, across two faces.
"""
from __future__ import annotations

import math
from typing import Tuple

import numpy as np

from ..rotations import rotation_vector

# The tool point this high over the table for a grasp: the closed fingertips
# reach 38 mm past it, and meet the sides of a 4-6 cm block above the table.
GRASP_HEIGHT = 0.05  # m
SAFE_HEIGHT = 0.15  # m, tool height for carrying over the scene (the down-pointing hand reaches
# 0.46 m from the base there, and further when lower)
POSITION_GAIN = 3.0  # 1/s
TURN_GAIN = 2.0  # 1/s


def down_orientation(yaw: float) -> np.ndarray:
    """The hand pointing straight down, closing its fingers along ``yaw`` (rotation matrix)."""
    closing = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    approach = np.array([0.0, 0.0, -1.0])
    return np.column_stack([closing, np.cross(approach, closing), approach])


def heading(quaternion) -> float:
    """An object's turn about the vertical (rad), from its quaternion."""
    x, y, z, w = quaternion
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def grasp_yaw(tool_rotation: np.ndarray, object_heading: float) -> float:
    """Of the four ways to close across a block's faces, the one the hand turns least to."""
    closing = tool_rotation[:, 0]
    current = math.atan2(closing[1], closing[0])
    choices = [object_heading + k * math.pi / 2 for k in range(4)]
    return min(choices, key=lambda yaw: abs(math.remainder(yaw - current, 2 * math.pi)))


def pose_error(position: np.ndarray, rotation: np.ndarray, target_position: np.ndarray,
               target_rotation: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Position error (m) and rotation vector (rad) from the tool to the target, base frame."""
    return (np.asarray(target_position, float) - position,
            rotation_vector(np.asarray(target_rotation) @ np.asarray(rotation).T))


def twist_towards(position: np.ndarray, rotation: np.ndarray, target_position: np.ndarray,
                  target_rotation: np.ndarray, max_linear: float = 0.2, max_angular: float = 0.6,
                  min_linear: float = 0.0) -> Tuple[np.ndarray, np.ndarray]:
    """A proportional twist towards the target, its speeds capped (and kept above ``min_linear``)."""
    distance, turn = pose_error(position, rotation, target_position, target_rotation)
    linear = POSITION_GAIN * distance
    speed = float(np.linalg.norm(linear))
    if speed > max_linear:
        linear *= max_linear / speed
    elif 0.0 < speed < min_linear:
        linear *= min_linear / speed
    angular = TURN_GAIN * turn
    rate = float(np.linalg.norm(angular))
    if rate > max_angular:
        angular *= max_angular / rate
    return linear, angular


def reached(position: np.ndarray, rotation: np.ndarray, target_position: np.ndarray,
            target_rotation: np.ndarray, tolerance: float = 0.004, turn_tolerance: float = 0.03) -> bool:
    distance, turn = pose_error(position, rotation, target_position, target_rotation)
    return float(np.linalg.norm(distance)) <= tolerance and float(np.linalg.norm(turn)) <= turn_tolerance
