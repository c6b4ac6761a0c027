"""Poses of the hand in an object's frame, and back (pure numpy).

An object's frame stands where the object stands, its z axis vertical and
its x axis along the object's heading, reduced by its symmetry: a block
looks the same turned a quarter turn, so its heading counts modulo pi/2
(within +-pi/4); a bowl or a cup looks the same however it is turned, so
its frame never turns. A hand that grasped a block turned by 0.1 rad then
grasps one turned by 1.5 rad (= -0.07 rad and a quarter turn) turned by
-0.17 rad, the least turn that closes it across two faces again. The
robot's base is the frame ``base``: positions and orientations as the
driver reports them (``mico_link_base``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from ..rotations import matrix_to_quaternion, quaternion_to_matrix, rot_z, rotation_angle

BASE = 'base'
Pose = Tuple[np.ndarray, np.ndarray]  # position (3,), quaternion (4,) x, y, z, w


def symmetry(name: str) -> int:
    """Turns about its vertical axis that leave ``name`` looking the same: 4 for a block, 0 for a
    round object (any turn), 1 for anything else."""
    if name.startswith('block'):
        return 4
    if name.startswith(('bowl', 'cup', 'sphere')):
        return 0
    return 1


def heading(quaternion) -> float:
    """The turn about the vertical (rad) of an orientation (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quaternion)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def frame_yaw(name: str, quaternion) -> float:
    """The heading of ``name``'s frame: its own, reduced by its symmetry."""
    folds = symmetry(name)
    if folds == 0:
        return 0.0
    period = 2 * math.pi / folds
    return math.remainder(heading(quaternion), period)


@dataclass(frozen=True)
class Frame:
    """A frame on the table: its origin (m, base frame) and its turn about the vertical (rad)."""

    name: str
    origin: np.ndarray
    yaw: float = 0.0

    @property
    def rotation(self) -> np.ndarray:
        return rot_z(self.yaw)

    def to_local(self, position, quaternion) -> Pose:
        """A pose in the base frame, in this one."""
        turn = self.rotation.T
        local = turn @ (np.asarray(position, float) - self.origin)
        rotation = turn @ quaternion_to_matrix(quaternion)
        return local, matrix_to_quaternion(rotation)

    def to_base(self, position, quaternion) -> Pose:
        """A pose in this frame, in the base frame."""
        turn = self.rotation
        base = self.origin + turn @ np.asarray(position, float)
        rotation = turn @ quaternion_to_matrix(quaternion)
        return base, matrix_to_quaternion(rotation)


BASE_FRAME = Frame(BASE, np.zeros(3), 0.0)


def object_frame(name: str, position, quaternion) -> Frame:
    """The frame of object ``name`` standing at ``position`` turned by ``quaternion``."""
    return Frame(name, np.asarray(position, float).copy(), frame_yaw(name, quaternion))


def turn_between(a, b) -> float:
    """The angle (rad) between two orientations given as quaternions."""
    return rotation_angle(quaternion_to_matrix(a), quaternion_to_matrix(b))
