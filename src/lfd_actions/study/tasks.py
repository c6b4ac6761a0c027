"""The study's three tasks: each a scene for the simulator and a rule that says when it is done.

The 2016 controller experiment timed people placing an object in a bowl,
stacking three objects and pouring beans into a bowl. Here each task is a
``Task``: the scene (``arm.scene.Scene``, its objects jittered by the
simulation's seed) and a pure check of the objects' states
(``arm.scene.ObjectState``: pose, velocity, held by the hand):

* ``place_in_bowl``: a block rests inside the bowl's rim: on a face, its
  centre within the rim by at least half its edge and below the rim's top,
  not held, the bowl upright;
* ``stack_three``: the three blocks stand one on another: the lowest on the
  table, each other one edge higher than the one below (within
  ``STACK_TOLERANCE``) and centred over it within half an edge, all upright,
  at rest and not held;
* ``pour``: at least half of the cup's spheres rest in the bowl (inside its
  rim, and not still in the cup, wherever the cup is).

A check never passes for what is only nearly done (a block beside the bowl
or on its rim, a stack of two, a fallen tower, spheres spilled on the
table). ``Detector`` adds the time: success is declared once a check has
passed without a break for ``HOLD`` (1 s), and dated from when it began to.

``spread_scene`` moves a task's objects away from their nominal places,
each uniformly within a given distance (the study harness's ``spread``),
for layouts that a demonstration did not see.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Dict, Mapping, Optional, Tuple

import numpy as np

from ..arm.scene import (BOWL_BASE, BOWL_HEIGHT, BOWL_RADIUS, CUP_HEIGHT, CUP_RADIUS,
                         SPHERE_RADIUS, ObjectState, Scene)
from ..rotations import quaternion_to_matrix

HOLD = 1.0  # s the check must pass without a break
REST_SPEED = 0.02  # m/s: an object slower than this is at rest
REST_TURN = 0.5  # rad/s
UPRIGHT = math.radians(20.0)  # most an object standing in place may lean
STACK_TOLERANCE = 0.012  # m, height of each block over the one below, about one edge
WALL = 0.003  # m, half the thickness of the bowl's and the cup's walls
MIN_APART = 0.12  # m between the centres of two objects of a spread layout
# m from the base's vertical axis: where the hand, pointing down, reaches an object on the table
# and carries another over it (at SAFE_HEIGHT it reaches 0.46 m; the base's column is within 0.15 m)
REACH_RADII = (0.25, 0.46)
DRAWS = 10000  # layouts drawn before a spread is called impossible

Verdict = Tuple[bool, str]
States = Mapping[str, ObjectState]


@dataclass(frozen=True)
class Task:
    """A task of the study: its scene and its check."""

    name: str
    description: str
    scene: Scene
    check: Callable[[States, Scene], Verdict]
    hold: float = HOLD


def resting(state: ObjectState) -> bool:
    """Still, and not in the hand."""
    return (not state.held and state.speed < REST_SPEED
            and float(np.linalg.norm(state.angular_velocity)) < REST_TURN)


def lean(block: ObjectState) -> float:
    """How far a cube leans from resting on a face, whichever face (rad)."""
    rotation = quaternion_to_matrix(block.orientation)
    return float(np.arccos(np.clip(np.max(np.abs(rotation[2, :])), -1.0, 1.0)))


def _blocks(states: States):
    return sorted((name, state) for name, state in states.items() if name.startswith('block_'))


def _spheres(states: States):
    return [(name, state) for name, state in states.items() if name.startswith('sphere_')]


def _in_bowl(position: np.ndarray, bowl: ObjectState, inset: float, top: float) -> bool:
    """Within the bowl's rim by ``inset`` and no higher than ``top`` over its floor."""
    offset = position - bowl.position
    return (float(np.hypot(offset[0], offset[1])) <= BOWL_RADIUS - WALL - inset
            and BOWL_BASE - 0.002 <= offset[2] <= top)


def place_in_bowl(states: States, scene: Scene) -> Verdict:
    bowl = states.get('bowl')
    if bowl is None:
        return False, 'there is no bowl'
    if bowl.tilt > UPRIGHT:
        return False, 'the bowl is tipped over'
    half = scene.block_size / 2
    reasons = []
    for name, block in _blocks(states):
        distance = float(np.hypot(*(block.position - bowl.position)[:2]))
        if not _in_bowl(block.position, bowl, half, BOWL_HEIGHT):
            reasons.append(f'{name} is not inside the rim ({distance:.3f} m from the centre, '
                           f'{block.position[2] - bowl.position[2]:.3f} m up)')
        elif lean(block) > UPRIGHT:
            reasons.append(f'{name} leans {math.degrees(lean(block)):.0f} deg')
        elif not resting(block):
            reasons.append(f'{name} is {"held" if block.held else "moving"}')
        else:
            return True, f'{name} rests in the bowl'
    return False, '; '.join(reasons) or 'there is no block'


def stack_three(states: States, scene: Scene) -> Verdict:
    blocks = sorted(_blocks(states), key=lambda item: item[1].position[2])
    if len(blocks) < 3:
        return False, f'only {len(blocks)} blocks'
    edge = scene.block_size
    lowest = blocks[0][1].position[2] - scene.table_height - edge / 2
    if abs(lowest) > STACK_TOLERANCE:
        return False, f'the lowest block is {lowest:+.3f} m off the table'
    for (below_name, below), (name, block) in zip(blocks, blocks[1:3]):
        rise = block.position[2] - below.position[2]
        shift = float(np.hypot(*(block.position - below.position)[:2]))
        if abs(rise - edge) > STACK_TOLERANCE or shift > edge / 2:
            return False, f'{name} is not on {below_name} ({rise:.3f} m up, {shift:.3f} m across)'
    for name, block in blocks[:3]:
        if lean(block) > UPRIGHT:
            return False, f'{name} leans {math.degrees(lean(block)):.0f} deg'
        if not resting(block):
            return False, f'{name} is {"held" if block.held else "moving"}'
    return True, f'{" on ".join(name for name, _ in reversed(blocks[:3]))}'


def in_cup(position: np.ndarray, cup: ObjectState) -> bool:
    """Inside the cup's wall and below its rim, however the cup stands."""
    rotation = quaternion_to_matrix(cup.orientation)
    local = rotation.T @ (position - cup.position)
    return float(np.hypot(local[0], local[1])) < CUP_RADIUS and -0.002 <= local[2] <= CUP_HEIGHT


def pour(states: States, scene: Scene) -> Verdict:
    bowl, cup = states.get('bowl'), states.get('cup')
    spheres = _spheres(states)
    if bowl is None or not spheres:
        return False, 'there is no bowl or nothing to pour'
    if bowl.tilt > UPRIGHT:
        return False, 'the bowl is tipped over'
    needed = math.ceil(len(spheres) / 2)
    poured = [name for name, sphere in spheres
              if _in_bowl(sphere.position, bowl, SPHERE_RADIUS, BOWL_HEIGHT + SPHERE_RADIUS)
              and not (cup is not None and in_cup(sphere.position, cup)) and resting(sphere)]
    if len(poured) >= needed:
        return True, f'{len(poured)} of {len(spheres)} spheres rest in the bowl'
    return False, f'{len(poured)} of {len(spheres)} spheres rest in the bowl (need {needed})'


TASKS: Dict[str, Task] = {task.name: task for task in (
    Task('place_in_bowl', 'put the block in the bowl',
         Scene(blocks=((0.38, -0.15),), bowl=(0.40, 0.16), object_jitter=0.02), place_in_bowl),
    Task('stack_three', 'stack the three blocks',
         Scene(blocks=((0.34, -0.20), (0.42, -0.02), (0.34, 0.18)), bowl=(), object_jitter=0.015),
         stack_three),
    Task('pour', 'pour the spheres from the cup into the bowl',
         Scene(blocks=(), bowl=(0.40, 0.16), cup=(0.38, -0.15), spheres=30, object_jitter=0.02), pour),
)}
TASK_NAMES = tuple(TASKS)


def task(name: str) -> Task:
    """The task called ``name``; ValueError naming the choices otherwise."""
    if name not in TASKS:
        raise ValueError(f'unknown task {name!r} (choices: {", ".join(TASK_NAMES)})')
    return TASKS[name]


def spread_scene(chosen: Task, spread: float, seed: int) -> Scene:
    """``chosen``'s scene with each object (blocks, bowl, cup) uniformly within ``spread`` m of its place.

    Drawn from ``seed``, again until every two objects stand ``MIN_APART``
    apart and all within ``REACH_RADII`` of the base's axis. ``spread`` 0 is
    the task's own scene (its objects jittered by the simulation's seed).
    ValueError for a negative spread or one no layout fits.
    """
    if not (isinstance(spread, (int, float)) and math.isfinite(spread) and spread >= 0):
        raise ValueError(f'spread must be a distance >= 0 m, got {spread!r}')
    scene = chosen.scene
    if spread == 0:
        return scene
    nominal = list(scene.blocks) + [p for p in (scene.bowl, scene.cup) if p]
    rng = np.random.default_rng([int(seed), 30])  # apart from the simulation's own use of the seed
    for _ in range(DRAWS):
        radius = spread * np.sqrt(rng.uniform(0.0, 1.0, len(nominal)))
        angle = rng.uniform(-math.pi, math.pi, len(nominal))
        places = [(float(x + r * math.cos(a)), float(y + r * math.sin(a)))
                  for (x, y), r, a in zip(nominal, radius, angle)]
        if _fits(places):
            break
    else:
        raise ValueError(f'no layout of {chosen.name} within {spread:g} m of its places keeps the objects '
                         f'{MIN_APART:g} m apart and {REACH_RADII[0]:g} to {REACH_RADII[1]:g} m from the base')
    count = len(scene.blocks)
    rest = places[count:]
    bowl = rest.pop(0) if scene.bowl else ()
    cup = rest.pop(0) if scene.cup else ()
    return replace(scene, blocks=tuple(places[:count]), bowl=tuple(bowl), cup=tuple(cup), object_jitter=0.0)


def _fits(places) -> bool:
    if any(not REACH_RADII[0] <= math.hypot(x, y) <= REACH_RADII[1] for x, y in places):
        return False
    return all(math.dist(a, b) >= MIN_APART for i, a in enumerate(places) for b in places[i + 1:])


class Detector:
    """A task's check over time: success once it has passed for ``hold`` without a break."""

    def __init__(self, chosen: Task):
        self.task = chosen
        self.since: Optional[float] = None  # when the check began to pass
        self.verdict: Verdict = (False, 'not checked yet')

    def update(self, time: float, states: States) -> Optional[float]:
        """The time success began (once declared), else None."""
        self.verdict = self.task.check(states, self.task.scene)
        if not self.verdict[0]:
            self.since = None
            return None
        if self.since is None:
            self.since = time
        return self.since if time - self.since >= self.task.hold - 1e-9 else None
