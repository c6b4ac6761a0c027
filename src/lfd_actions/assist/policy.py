"""A candidate goal of assistance, and the way the assistance would take the hand to it (pure numpy).

A ``Goal`` is a pose of the tool point: where the hand grasps an object
(``kind`` 'grasp'), or where it lets a held one go (``kind`` 'place'), with
the hand's orientation when it matters (``rotation``; None for any). The
scene's objects become goals elsewhere (``study.goals``): this layer knows
goals, not objects.

``position_error`` and ``turn_error`` say where the assistance would move
the hand from its pose, as the careful operator does it:

* straight at the goal from anywhere above the cone that rises at
  ``slope`` (1: 45 degrees) from it, or within ``over_radius`` of it across
  the table; from lower than that, never down: across to it at the hand's
  height if that is at least the goal's ``clearance`` (the height at which
  the hand, and what it holds, passes over everything in the scene), else
  up to that height first. A hand low beside the goal is neither swept down
  onto what stands around it nor dragged across the table;
* at the goal (within ``hold_radius``, ``hold_turn`` of its rotation)
  there is nowhere left to go: the error is zero. Anywhere else a command
  past the goal points against the way back, and gets no assistance.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..rotations import rotation_vector

OVER_RADIUS = 0.02  # m across the table within which the way to a goal may go down
SLOPE = 1.0  # the cone above a goal from which the way leads straight to it (height over distance across)
HOLD_RADIUS = 0.001  # m: within this of a goal there is nowhere left to go
HOLD_TURN = 0.01  # rad, of a goal's rotation


@dataclass(frozen=True)
class Goal:
    """Where the hand should end up for one thing the operator may want (base frame, m)."""

    name: str  # 'grasp block_1', 'place block_1 on block_2', 'place block_1 in bowl'
    kind: str  # 'grasp' or 'place'
    position: np.ndarray  # the tool point
    rotation: Optional[np.ndarray] = None  # 3x3 tool orientation wanted; None: any
    item: str = ''  # the object grasped, or the one held and placed
    target: str = ''  # where a place puts it ('bowl', 'block_2'); '' for a grasp
    clearance: float = -math.inf  # m: the tool point's height from which it crosses the scene safely


def position_error(goal: Goal, position: np.ndarray, over_radius: float = OVER_RADIUS,
                   hold_radius: float = HOLD_RADIUS, slope: float = SLOPE) -> np.ndarray:
    """The way (m, base frame) the assistance would move the hand's point towards ``goal``."""
    error = np.asarray(goal.position, float) - np.asarray(position, float)
    if float(np.linalg.norm(error)) <= hold_radius:
        return np.zeros(3)
    across = float(np.hypot(error[0], error[1]))
    if across <= over_radius or -error[2] >= slope * across:
        return error
    height = float(np.asarray(position, float)[2])
    if height < goal.clearance:
        return np.array([0.0, 0.0, goal.clearance - height])
    return np.array([error[0], error[1], max(error[2], 0.0)])


def rises_first(way: np.ndarray) -> bool:
    """Whether ``way`` (``position_error``'s) is the way up first: straight up to the goal's clearance,
    from below it and away from the goal across the table, to go on across once high enough."""
    return bool(way[0] == 0.0 and way[1] == 0.0 and way[2] > 0.0)


def turn_error(goal: Goal, rotation: np.ndarray, hold_turn: float = HOLD_TURN) -> np.ndarray:
    """The rotation vector (rad, base frame) from the hand's orientation to ``goal``'s; 0 for any."""
    if goal.rotation is None:
        return np.zeros(3)
    error = rotation_vector(np.asarray(goal.rotation) @ np.asarray(rotation).T)
    if float(np.linalg.norm(error)) <= hold_turn:
        return np.zeros(3)
    return error


def cosine(a: np.ndarray, b: np.ndarray) -> Optional[float]:
    """cos of the angle between ``a`` and ``b``; None when either is zero."""
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na == 0.0 or nb == 0.0:
        return None
    return float(np.clip(np.dot(a, b) / (na * nb), -1.0, 1.0))
