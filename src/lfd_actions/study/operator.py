"""A scripted operator that does the study's tasks by playing the pad, as a practised person would.

It sees what a person sees (the hand's pose, the fingers, the objects and
whether the hand holds one, the layout's control mode) and answers each
``observe`` with a Joy reading (``pad.PadPlayer``), so that everything
downstream (teleop, driver, physics, detector) is exercised as with a
person. A task is a list of pick-and-place moves; each goes through phases:

  open -> approach (over the object, hand pointing down, fingers across two
  faces) -> descend -> close (until the hand holds it) -> lift -> carry
  (the *object*, not the hand, over the place) -> lower -> release -> retreat

With a layout of control modes (the Kinova joystick's scheme) it does one
thing at a time: it turns the wrist first, then translates, and switches
modes (sticks centred, the mode button tapped) whenever the next thing needs
another mode. A phase that takes too long, a grasp that misses and a block
that drops are tried again from the approach, up to ``ATTEMPTS`` times.
``NoOperator`` is nobody: the pad rests.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Mapping, Optional, Set, Tuple

import numpy as np

from ..arm.scene import BOWL_BASE, ObjectState
from ..drivers import JACO
from ..teleop.joy_layout import Layout
from .goals import BOWL_DROP, STACK_DROP
from .motion import GRASP_HEIGHT, SAFE_HEIGHT, down_orientation, grasp_yaw, heading, pose_error, twist_towards
from .pad import PadPlayer, Reading
from .tasks import Task

ARM_SPEED = 0.2  # m/s, what the operator asks of the arm at most (its Cartesian limit)
TURN_SPEED = 0.6  # rad/s
PHASE_TIMEOUT = 20.0  # s in one phase before starting the move again
ATTEMPTS = 3
TOLERANCE, TURN_TOLERANCE = 0.004, 0.05  # m, rad: close enough to a waypoint
FINGERS_OPEN, FINGERS_CLOSED = JACO.finger_open, JACO.finger_closed  # counts (the 2016 driver's by default)
HANG = 0.06  # m: a held block's bottom is about this far below the tool point


@dataclass
class Observation:
    """What the operator sees at ``time``."""

    time: float
    tool_position: np.ndarray
    tool_rotation: np.ndarray  # 3x3
    finger_counts: float  # finger 1, driver counts
    objects: Mapping[str, ObjectState]
    control_mode: str = ''


@dataclass
class Move:
    """Pick ``item`` up and put it where ``place`` says (x, y of its centre, z of its bottom).

    It is let go ``drop`` over that: into a bowl from high enough that the
    opening fingers clear its rim, onto a block from just above it.
    """

    item: str
    place: Callable[[Mapping[str, ObjectState]], Tuple[float, float, float]]
    drop: float = STACK_DROP


def moves_for(task: Task) -> List[Move]:
    """The pick-and-place moves that do ``task`` (pour is not scripted: no moves)."""
    size = task.scene.block_size
    if task.name == 'place_in_bowl':
        return [Move('block_1', lambda objects: (*objects['bowl'].position[:2],
                                                 objects['bowl'].position[2] + BOWL_BASE), drop=BOWL_DROP)]
    if task.name == 'stack_three':
        def onto(name):
            return lambda objects: (*objects[name].position[:2], objects[name].position[2] + size / 2)
        return [Move('block_1', onto('block_2')), Move('block_3', onto('block_1'))]
    return []


@dataclass
class _State:
    move: int = 0
    phase: str = 'open'
    since: float = 0.0
    attempts: int = 0
    yaw: Optional[float] = None
    waypoint: Optional[np.ndarray] = None
    switching: List[str] = field(default_factory=list)  # readings of a mode change under way
    mode_asked_at: float = -math.inf


class ScriptedOperator:
    """Does ``task`` through ``layout``; ``observe`` each 50 ms gives the next Joy reading."""

    def __init__(self, task: Task, layout: Layout, scale: float = 0.6, deadzone: float = 0.2,
                 finger_open: float = FINGERS_OPEN, finger_closed: float = FINGERS_CLOSED):
        self.task, self.layout, self.scale = task, layout, scale
        self.player = PadPlayer(layout, deadzone)
        self.finger_open, self.finger_closed = finger_open, finger_closed
        self.moves = moves_for(task)
        self.state = _State()
        self.log: List[str] = []
        self.one_at_a_time = bool(layout.modes)
        self.phase_timeout = PHASE_TIMEOUT

    @property
    def done(self) -> bool:
        return self.state.move >= len(self.moves)

    # -- each reading -------------------------------------------------------
    def observe(self, seen: Observation) -> Reading:
        state = self.state
        if self.done:
            return self.player.rest()
        if state.switching:
            return self._switch_step(seen)
        fractions, presses = self._phase(seen)
        needed = set(presses) | {t for t, f in fractions.items() if f}
        mode = seen.control_mode
        if needed and not all(self.player.maps(t, mode) for t in needed):
            return self._start_switch(seen, needed)
        return self.player.reading(fractions, presses, mode)

    def _phase(self, seen: Observation) -> Tuple[Dict[str, float], Set[str]]:
        state, move = self.state, self.moves[self.state.move]
        objects = seen.objects
        item = objects[move.item]
        if seen.time - state.since > self.phase_timeout and state.phase not in ('open',):
            self._retry(seen, f'{state.phase} took over {self.phase_timeout:g} s')
            return {}, set()
        if state.phase == 'open':
            if seen.finger_counts <= self.finger_open + 300 and not item.held:
                self._next(seen, 'approach')
                return {}, set()
            return {}, self._open_press(seen)
        if state.phase in ('approach', 'descend'):
            if state.yaw is None:
                state.yaw = grasp_yaw(seen.tool_rotation, heading(item.orientation))
            height = self._carry_height(objects) if state.phase == 'approach' else \
                self.task.scene.table_height + GRASP_HEIGHT
            target = np.array([item.position[0], item.position[1], height])
            if self._arrived(seen, target, down_orientation(state.yaw)):
                self._next(seen, 'descend' if state.phase == 'approach' else 'close')
                return {}, set()
            return self._drive(seen, target, down_orientation(state.yaw)), set()
        if state.phase == 'close':
            if item.held:
                if seen.time - state.since > 0.3 or not self.one_at_a_time:
                    self._next(seen, 'lift')
                    return {}, set()
            elif seen.finger_counts >= self.finger_closed - 300:
                self._retry(seen, f'missed {move.item}')
                return {}, set()
            return {}, self._close_press(seen)
        if not item.held and state.phase in ('lift', 'carry', 'lower'):
            self._retry(seen, f'dropped {move.item}')
            return {}, set()
        rotation = seen.tool_rotation if state.phase != 'lift' else down_orientation(state.yaw)
        if state.phase in ('lift', 'retreat'):
            if state.waypoint is None:
                state.waypoint = np.array([*seen.tool_position[:2], self._carry_height(objects)])
            if self._arrived(seen, state.waypoint, rotation):
                if state.phase == 'retreat':
                    self._finish_move(seen)
                else:
                    self._next(seen, 'carry')
                return {}, set()
            return self._drive(seen, state.waypoint, rotation), set()
        if state.phase in ('carry', 'lower'):
            x, y, bottom = move.place(objects)
            offset = item.position - seen.tool_position
            if state.phase == 'carry':
                z = self._carry_height(objects)
            else:  # the object's bottom ``drop`` over where it should rest
                z = seen.tool_position[2] - (item.position[2] - self._half(move.item) - bottom - move.drop)
            target = np.array([x - offset[0], y - offset[1], z])
            if self._arrived(seen, target, rotation):
                self._next(seen, 'lower' if state.phase == 'carry' else 'release')
                return {}, set()
            return self._drive(seen, target, rotation, slow=state.phase == 'lower'), set()
        if state.phase == 'release':
            # Fully open before going up: half-open fingers would catch what they let go.
            if not item.held and seen.finger_counts <= self.finger_open + 300:
                self._next(seen, 'retreat')
                return {}, set()
            return {}, self._open_press(seen)
        raise AssertionError(state.phase)

    # -- phases ---------------------------------------------------------------
    def _next(self, seen: Observation, phase: str) -> None:
        self.state.phase, self.state.since, self.state.waypoint = phase, seen.time, None

    def _retry(self, seen: Observation, why: str) -> None:
        state = self.state
        state.attempts += 1
        self.log.append(f'{seen.time:.1f} s: {why}' + ('' if state.attempts < ATTEMPTS else '; giving up'))
        if state.attempts >= ATTEMPTS:
            state.move = len(self.moves)
            return
        state.yaw = None
        self._next(seen, 'open')

    def _finish_move(self, seen: Observation) -> None:
        state = self.state
        self.log.append(f'{seen.time:.1f} s: {self.moves[state.move].item} placed')
        state.move, state.attempts, state.yaw = state.move + 1, 0, None
        self._next(seen, 'open')

    def _half(self, name: str) -> float:
        return self.task.scene.block_size / 2 if name.startswith('block_') else 0.0

    def _carry_height(self, objects: Mapping[str, ObjectState]) -> float:
        """High enough that a held block clears everything standing on the table."""
        tops = [o.position[2] + self.task.scene.block_size / 2 for o in objects.values() if not o.held]
        return max(SAFE_HEIGHT, max(tops, default=0.0) + HANG + 0.03)

    def _arrived(self, seen: Observation, target: np.ndarray, rotation: np.ndarray) -> bool:
        distance, turn = pose_error(seen.tool_position, seen.tool_rotation, target, rotation)
        return float(np.linalg.norm(distance)) <= TOLERANCE and float(np.linalg.norm(turn)) <= TURN_TOLERANCE

    def _drive(self, seen: Observation, target: np.ndarray, rotation: np.ndarray,
               slow: bool = False) -> Dict[str, float]:
        linear, angular = twist_towards(seen.tool_position, seen.tool_rotation, target, rotation,
                                        max_linear=ARM_SPEED / (2 if slow else 1), max_angular=TURN_SPEED,
                                        min_linear=0.01)
        if self.one_at_a_time:
            # The wrist first, then the hand; a small turn that crept in on the way is
            # put right only once there, so that the modes do not flip back and forth.
            distance, turn = pose_error(seen.tool_position, seen.tool_rotation, target, rotation)
            turn_size = float(np.linalg.norm(turn))
            if turn_size > 3 * TURN_TOLERANCE or (turn_size > TURN_TOLERANCE
                                                  and float(np.linalg.norm(distance)) <= TOLERANCE):
                linear = np.zeros(3)
            else:
                angular = np.zeros(3)
        names = ('linear_x', 'linear_y', 'linear_z', 'angular_x', 'angular_y', 'angular_z')
        values = list(linear) + list(angular)
        return {name: float(v) / self.scale for name, v in zip(names, values) if abs(v) > 1e-6}

    def _open_press(self, seen: Observation) -> Set[str]:
        if self.player.maps('fingers_open'):
            return self._tap('fingers_open', seen)
        return {'fingers_step_open'}

    def _close_press(self, seen: Observation) -> Set[str]:
        if self.player.maps('fingers_close'):
            return self._tap('fingers_close', seen)
        return {'fingers_step_close'}

    def _tap(self, target: str, seen: Observation) -> Set[str]:
        # Pressed for one reading, then released for three: the teleop acts on the press.
        return {target} if int(round((seen.time - self.state.since) * 20)) % 4 == 0 else set()

    # -- control modes -------------------------------------------------------
    def _start_switch(self, seen: Observation, needed: Set[str]) -> Reading:
        modes = self.layout.modes
        if not modes:
            raise ValueError(f'{self.layout.source} maps none of {sorted(needed)}')
        self.state.switching = ['centre', 'press', 'release', 'wait']
        self.state.mode_asked_at = seen.time
        self._wanted_from = seen.control_mode
        return self._switch_step(seen)

    def _switch_step(self, seen: Observation) -> Reading:
        step = self.state.switching[0]
        if step == 'wait':
            if seen.control_mode != self._wanted_from or seen.time - self.state.mode_asked_at > 1.0:
                self.state.switching = []
            return self.player.rest()
        self.state.switching.pop(0)
        if step == 'press':
            return self.player.reading({}, {'next_mode'}, seen.control_mode)
        return self.player.rest()


class NoOperator:
    """Nobody at the pad: it rests."""

    done = True

    def __init__(self, layout: Layout):
        self.player = PadPlayer(layout)
        self.log: List[str] = []

    def observe(self, seen: Observation) -> Reading:
        return self.player.rest()
