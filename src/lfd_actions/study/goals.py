"""The candidate goals of assistance in a scene of the study: grasps over the objects, places for the held one.

``goals_from_objects`` turns the objects (``arm.scene.ObjectState``, as
``mico_sim`` publishes them on ``~objects``) and the hand's pose into
``assist.policy.Goal`` s:

* nothing held: a **grasp** of each block with nothing standing on it,
  the tool point ``GRASP_HEIGHT`` over the block's bottom, the hand
  pointing down and its fingers across two faces (the nearest of the four
  ways, ``motion.grasp_yaw``), and of the cup (pointing down, any yaw);
* a block held: a **place** on each other block with nothing on it (let go
  ``STACK_DROP`` over its top) and in the bowl (``BOWL_DROP`` over its
  floor, so that the opening fingers clear the rim): the tool point that
  puts the held block there, as it hangs in the hand now; any orientation.

Each goal's ``clearance`` is the tool point's height from which the hand
crosses the scene: ``MARGIN`` over the tallest object not held, with the
fingers' reach below the tool point or, holding a block, the block as it
hangs. An object whose pose is not finite gives no goal, and a problem
saying so.
The scripted operator lets go at the same heights (``operator.moves_for``).
"""
from __future__ import annotations

import math
from typing import List, Mapping, Tuple

import numpy as np

from ..arm.scene import BOWL_BASE, BOWL_HEIGHT, CUP_HEIGHT, ObjectState
from ..assist.policy import Goal
from .motion import GRASP_HEIGHT, down_orientation, grasp_yaw, heading

STACK_DROP = 0.008  # m over a block's top where a block is let go
BOWL_DROP = 0.03  # m over the bowl's floor
FINGER_REACH = 0.04  # m the open fingers reach below the tool point
MARGIN = 0.02  # m over the tallest object when crossing the scene


def _finite(state: ObjectState) -> bool:
    return bool(np.all(np.isfinite(state.position)) and np.all(np.isfinite(state.orientation))
                and float(np.linalg.norm(state.orientation)) > 0.5)


def _covered(name: str, blocks: Mapping[str, ObjectState], edge: float) -> bool:
    """Another block stands on this one."""
    below = blocks[name]
    for other, state in blocks.items():
        rise = state.position[2] - below.position[2]
        if other != name and not state.held and 0.5 * edge < rise < 1.5 * edge \
                and float(np.hypot(*(state.position - below.position)[:2])) < edge / 2:
            return True
    return False


def _top(name: str, state: ObjectState, half: float) -> float:
    """The height of an object's top (blocks: their centre and half an edge; bowl and cup: their rim)."""
    if name.startswith('block_'):
        return float(state.position[2]) + half
    return float(state.position[2]) + (BOWL_HEIGHT if name == 'bowl' else CUP_HEIGHT)


def _yaw(rotation: np.ndarray) -> float:
    closing = rotation[:, 0]
    return math.atan2(closing[1], closing[0])


def goals_from_objects(objects: Mapping[str, ObjectState], tool_position: np.ndarray,
                       tool_rotation: np.ndarray, block_size: float = 0.05) -> Tuple[List[Goal], List[str]]:
    """The goals the scene offers now, and a problem for each object left out."""
    problems = [f'{name} has no valid pose: no goal from it'
                for name, state in objects.items() if not _finite(state)]
    good = {name: state for name, state in objects.items() if _finite(state)}
    blocks = {name: state for name, state in good.items() if name.startswith('block_')}
    half = block_size / 2
    held = sorted(name for name, state in good.items() if state.held)
    tops = [_top(name, state, half) for name, state in good.items()
            if not state.held and not name.startswith('sphere_')]
    tallest = max(tops, default=-math.inf)
    goals: List[Goal] = []
    if not held:
        clearance = tallest + FINGER_REACH + MARGIN
        for name in sorted(blocks):
            if _covered(name, blocks, block_size):
                continue
            block = blocks[name]
            yaw = grasp_yaw(tool_rotation, heading(block.orientation))
            position = np.array([block.position[0], block.position[1],
                                 block.position[2] - half + GRASP_HEIGHT])
            goals.append(Goal(f'grasp {name}', 'grasp', position, down_orientation(yaw), item=name,
                              clearance=clearance))
        if 'cup' in good:
            cup = good['cup']
            position = np.array([cup.position[0], cup.position[1], cup.position[2] + GRASP_HEIGHT])
            goals.append(Goal('grasp cup', 'grasp', position, down_orientation(_yaw(tool_rotation)), item='cup',
                              clearance=clearance))
        return goals, problems
    item = held[0]
    if item not in blocks:
        return goals, problems  # a held cup pours: no place goal here
    offset = blocks[item].position - np.asarray(tool_position, float)
    clearance = tallest - (offset[2] - half) + MARGIN  # the held block's bottom over the tallest
    places = [(f'place {item} on {name}', name, state.position[:2], state.position[2] + half + STACK_DROP)
              for name, state in sorted(blocks.items())
              if name != item and not state.held and not _covered(name, blocks, block_size)]
    if 'bowl' in good:
        bowl = good['bowl']
        places.append((f'place {item} in bowl', 'bowl', bowl.position[:2],
                       bowl.position[2] + BOWL_BASE + BOWL_DROP))
    for name, target, xy, bottom in places:
        centre = np.array([xy[0], xy[1], bottom + half])
        goals.append(Goal(name, 'place', centre - offset, None, item=item, target=target, clearance=clearance))
    return goals, problems
