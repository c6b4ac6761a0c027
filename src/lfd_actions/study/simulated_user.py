"""A simulated user: a person not practised at the pad, doing the study's tasks through it.

It does the tasks the way the scripted operator does (``operator``: the
same phases, moves, retries and pad playing), but as an unpractised person
plays the pad. Its ``UserProfile`` is drawn from the seed ``user``
(``draw_profile``), so each ``user`` is one simulated participant, the same
one in every condition it is run in:

* **reaction time**: it acts on what it saw ``reaction`` s ago (0.25-0.45 s),
  and decides anew every ``decide_every`` s (0.1-0.2 s), holding the sticks
  in between;
* **aim noise**: each stroke's direction is off by a normal angle of
  ``aim_noise`` (0.15-0.35 rad) and its speed by 20%; where it thinks a
  target is, is off by ``perception`` (1-3 mm a side), drawn anew each phase;
* **one or two axes at a time** (``axes``): the largest one or two errors
  of the six (position over 5 cm, rotation over 0.3 rad); on its way to an
  object or a place it goes over it first and down only then (within two
  ``fine_radius``); an axis it pushes for 1.5 s without the hand moving
  along it is left alone for 3 s (a joint at its limit);
* **overshoot and correction**: far from a target it moves at its own
  ``speed`` (0.06-0.12 m/s, ``turn_speed`` 0.3-0.5 rad/s) and slows only
  when it sees itself near (``fine_radius`` 3-5 cm, 0.25 rad), a reaction
  time late;
* **slow fine alignment**: near a target it moves in short strokes of
  ``fine_speed`` (1-2.5 cm/s, ``fine_turn`` 0.1-0.2 rad/s), each as long as
  the error it sees (with 30% noise; a bumper's as long as the bumper's
  speed needs), and looks for ``pause`` s (0.3-0.6 s) between them; it is
  there when the error it sees is under ``tolerance`` (4-7 mm) and
  ``turn_tolerance`` (0.04-0.08 rad); fingers that stop closing for 1.5 s
  without holding make it open and start the move again, and 10 s without
  coming 1 cm or 0.1 rad nearer its target (a hand caught where the arm will not go)
  make it home the arm (Guide) and start the move again;
* **a change of mind now and then**: with probability ``change_of_mind``
  (0.1-0.3) a move's approach or carry first heads for another object of the
  scene (1.5-4 s), then for the right one (``decoy`` forces one, for the
  goal-change trial; ``turned_at`` says when it turned).

The model knows nothing of assistance: it sees the hand and the objects and
plays the pad, whatever the arm then does with its commands.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..teleop.joy_layout import Layout
from .motion import pose_error
from .operator import FINGERS_CLOSED, FINGERS_OPEN, Observation, ScriptedOperator
from .pad import Reading
from .tasks import Task

NAMES = ('linear_x', 'linear_y', 'linear_z', 'angular_x', 'angular_y', 'angular_z')
POSITION_UNIT, TURN_UNIT = 0.05, 0.3  # m, rad: how errors of the six axes are weighed against each other
FINE_TURN_RADIUS = 0.25  # rad
PHASE_TIMEOUT = 45.0  # s: an unpractised hand takes longer before it starts a move again
STALL = 1.5  # s of pushing with nothing moving (the hand, or the closing fingers) before trying otherwise
STUCK = 10.0  # s without coming 1 cm or 0.1 rad nearer the target before homing the arm and starting again


@dataclass(frozen=True)
class UserProfile:
    """One simulated participant (SI units)."""

    reaction: float
    decide_every: float
    aim_noise: float
    perception: float
    axes: int
    speed: float
    turn_speed: float
    fine_radius: float
    fine_speed: float
    fine_turn: float
    pause: float
    tolerance: float
    turn_tolerance: float
    change_of_mind: float


def draw_profile(user: int) -> UserProfile:
    """The profile of participant ``user`` (any int >= 0): uniform draws in the documented ranges."""
    if isinstance(user, bool) or not isinstance(user, int) or user < 0:
        raise ValueError(f'user must be a whole number >= 0, got {user!r}')
    rng = np.random.default_rng([user, 31])
    u = rng.uniform
    return UserProfile(reaction=u(0.25, 0.45), decide_every=u(0.1, 0.2), aim_noise=u(0.15, 0.35),
                       perception=u(0.001, 0.003), axes=int(rng.integers(1, 3)), speed=u(0.06, 0.12),
                       turn_speed=u(0.3, 0.5), fine_radius=u(0.03, 0.05), fine_speed=u(0.01, 0.025),
                       fine_turn=u(0.1, 0.2), pause=u(0.3, 0.6), tolerance=u(0.004, 0.007),
                       turn_tolerance=u(0.04, 0.08), change_of_mind=u(0.1, 0.3))


class SimulatedUser(ScriptedOperator):
    """``observe`` each 50 ms gives the next Joy reading of participant ``user``."""

    def __init__(self, task: Task, layout: Layout, user: int, scale: float = 0.6, deadzone: float = 0.2,
                 finger_open: float = FINGERS_OPEN, finger_closed: float = FINGERS_CLOSED,
                 decoy: Optional[Tuple[int, str, str]] = None):
        super().__init__(task, layout, scale, deadzone, finger_open, finger_closed)
        self.user, self.profile = user, draw_profile(user)
        self.rng = np.random.default_rng([user, 32])
        self.phase_timeout = PHASE_TIMEOUT
        self.forced_decoy = decoy  # (move, phase, object): that phase heads for that object first
        self.turned_at: Optional[float] = None  # when a forced decoy gave way to the right target
        self._seen: List[Observation] = []
        self._reading: Optional[Reading] = None
        self._next_decision = -math.inf
        self._phase_key: Optional[Tuple[int, str, float]] = None
        self._bias = np.zeros(3)
        self._decoy: Optional[Tuple[str, float]] = None  # (object, until)
        # (fractions, until, {target of a button: when it is let go}) of the stroke under way
        self._stroke: Optional[Tuple[Dict[str, float], float, Dict[str, float]]] = None
        self._mode = ''
        self._blocked: Dict[int, float] = {}  # axis -> until when it is left alone (it did not move)
        self._pushing: Optional[Tuple[int, float, np.ndarray, np.ndarray]] = None
        self._fingers_seen: Optional[Tuple[float, float]] = None  # (counts, since) while closing
        self._progress: Optional[Tuple[float, float, float]] = None  # (nearest so far: m, rad; when)
        self._homing: Optional[Tuple[float, float, np.ndarray]] = None  # (pressed, last moved, where)
        self._pause_until = -math.inf
        self._aim = (0.0, 1.0)  # the stroke's direction error (rad) and speed factor
        self._now = 0.0
        self._taps = 0

    # -- seeing late, deciding now and then ------------------------------------------
    def observe(self, seen: Observation) -> Reading:
        self._seen.append(seen)
        self._mode = seen.control_mode
        late = seen.time - self.profile.reaction
        while len(self._seen) > 1 and self._seen[1].time <= late:
            self._seen.pop(0)
        if self._seen[0].time > late:
            return self.player.rest()  # nothing seen long enough ago yet
        self._now = seen.time
        if self._stroke is not None and seen.time >= self._stroke[1]:
            # A stroke ends when it was meant to, between decisions too; then a look.
            self._stroke = None
            self._pause_until = seen.time + self.profile.pause * float(self.rng.uniform(0.7, 1.3))
            self._reading, self._next_decision = self.player.rest(), self._pause_until
            return self._reading
        if self._stroke is not None:
            fractions, _, buttons = self._stroke
            for target in [t for t, until in buttons.items() if seen.time >= until]:
                del buttons[target]  # a bumper's tap is over before the stick's stroke
                fractions.pop(target, None)
                self._reading = None
        if self._reading is None or seen.time >= self._next_decision:
            self._next_decision = seen.time + self.profile.decide_every
            self._reading = super().observe(self._seen[0])
        return self._reading

    def _tap(self, target: str, seen: Observation):
        # Pressed for one decision, released for the next: the teleop acts on the press.
        self._taps += 1
        return {target} if self._taps % 2 else set()

    # -- each phase: where it thinks the target is, whether it heads elsewhere first -----
    def _fresh_phase(self, seen: Observation) -> None:
        key = (self.state.move, self.state.phase, self.state.since)
        if key == self._phase_key:
            return
        self._phase_key = key
        p = self.profile
        self._bias = self.rng.normal(0.0, p.perception, 3)
        self._stroke, self._pause_until = None, -math.inf
        self._decoy, self._progress = None, None
        if self.state.phase not in ('approach', 'carry'):
            return
        move = self.moves[self.state.move]
        others = sorted(n for n, o in seen.objects.items() if n != move.item and not o.held
                        and (n.startswith('block_') or n == 'bowl'))
        if self.state.phase == 'carry' and move.item in others:
            others.remove(move.item)
        if self.forced_decoy is not None and self.forced_decoy[:2] == (self.state.move, self.state.phase):
            self._decoy = (self.forced_decoy[2], self._now + float(self.rng.uniform(2.0, 3.0)))
        elif others and self.rng.random() < p.change_of_mind:
            self._decoy = (others[int(self.rng.integers(len(others)))], self._now + float(self.rng.uniform(1.5, 4.0)))

    def _aimed(self, seen: Observation, target: np.ndarray) -> np.ndarray:
        target = np.asarray(target, float) + self._bias
        if self._decoy is not None:
            name, until = self._decoy
            if self._now >= until or name not in seen.objects:
                self._decoy = None
                if self.forced_decoy is not None and self.turned_at is None:
                    self.turned_at = self._now
                    self.log.append(f'{self._now:.1f} s: turned from {name} to the right object')
            else:
                target = np.array([*seen.objects[name].position[:2], target[2]])
        return target

    def _phase(self, seen: Observation):
        state = self.state
        if self._homing is not None:
            return self._home(seen)
        if state.phase == 'close' and not self.done:
            item = seen.objects[self.moves[state.move].item]
            counts, since = self._fingers_seen or (seen.finger_counts, seen.time)
            if abs(seen.finger_counts - counts) > 50 or item.held:
                counts, since = seen.finger_counts, seen.time
            self._fingers_seen = (counts, since)
            if not item.held and seen.time - since > STALL and seen.time - state.since > STALL:
                self._fingers_seen = None
                self._retry(seen, f'the fingers stopped without holding {self.moves[state.move].item}')
                return {}, set()
        else:
            self._fingers_seen = None
        return super()._phase(seen)

    def _home(self, seen: Observation):
        """Guide pressed, then wait until the arm stands still at home; then the move starts again."""
        pressed, moved, where = self._homing
        if float(np.linalg.norm(seen.tool_position - where)) > 0.002:
            moved, where = seen.time, seen.tool_position.copy()
        self._homing = (pressed, moved, where)
        if seen.time - pressed < 0.3:
            return {}, {'home'}
        if seen.time - moved < 1.0 and seen.time - pressed < 20.0:
            return {}, set()
        self._homing = None
        self._retry(seen, 'homed the arm')
        return {}, set()

    def _stuck(self, seen: Observation, distance: float, turn: float) -> bool:
        """Neither 1 cm nor 0.1 rad nearer the target for ``STUCK`` s: press Guide (home), start again."""
        near, turned, since = self._progress or (distance, turn, seen.time)
        if distance < near - 0.01 or turn < turned - 0.1:
            near, turned, since = distance, turn, seen.time
        self._progress = (near, turned, since)
        if seen.time - since <= STUCK:
            return False
        self.log.append(f'{seen.time:.1f} s: no nearer for {STUCK:g} s: home')
        self._progress = None
        self._homing = (seen.time, seen.time, seen.tool_position.copy())
        return True

    def _stalled(self, seen: Observation, axis: int) -> None:
        """Pushing ``axis`` for ``STALL`` s without the hand moving along it: leave it alone for a while."""
        now = seen.time
        if self._pushing is None or self._pushing[0] != axis:
            self._pushing = (axis, now, seen.tool_position.copy(), seen.tool_rotation.copy())
            return
        _, since, position, rotation = self._pushing
        if now - since < STALL:
            return
        if axis < 3:
            progress = abs(float(seen.tool_position[axis] - position[axis])) / 0.005
        else:
            turned = pose_error(position, rotation, position, seen.tool_rotation)[1]
            progress = abs(float(turned[axis - 3])) / 0.03
        if progress < 1.0:
            self._blocked[axis] = self._now + 3.0
        self._pushing = None

    def _arrived(self, seen: Observation, target: np.ndarray, rotation: np.ndarray) -> bool:
        self._fresh_phase(seen)
        if self._decoy is not None:
            return False
        distance, turn = pose_error(seen.tool_position, seen.tool_rotation, target + self._bias, rotation)
        return (float(np.linalg.norm(distance)) <= self.profile.tolerance
                and float(np.linalg.norm(turn)) <= self.profile.turn_tolerance)

    # -- playing the sticks ----------------------------------------------------------
    def _drive(self, seen: Observation, target: np.ndarray, rotation: np.ndarray,
               slow: bool = False) -> Dict[str, float]:
        self._fresh_phase(seen)
        p = self.profile
        distance, turn = pose_error(seen.tool_position, seen.tool_rotation, self._aimed(seen, target), rotation)
        if self.state.phase in ('approach', 'carry') and float(np.hypot(*distance[:2])) > 2 * p.fine_radius:
            distance = np.array([distance[0], distance[1], max(distance[2], 0.0)])  # over it first, then down
        errors = np.concatenate([distance, turn])
        near = (float(np.linalg.norm(distance)) <= p.fine_radius
                and float(np.linalg.norm(turn)) <= FINE_TURN_RADIUS and self._decoy is None)
        if not near:
            self._stroke, self._pause_until = None, -math.inf
            if self._stuck(seen, float(np.linalg.norm(distance)), float(np.linalg.norm(turn))):
                return {}
            return self._gross(seen, errors)
        return self._fine(errors)

    def _chosen(self, errors: np.ndarray, axes: int) -> np.ndarray:
        """The errors of the one or two axes it works on now (the others at 0)."""
        weighed = np.abs(errors) / np.array([POSITION_UNIT] * 3 + [TURN_UNIT] * 3)
        small = np.concatenate([np.abs(errors[:3]) < self.profile.tolerance / 2,
                                np.abs(errors[3:]) < self.profile.turn_tolerance / 2])
        weighed[small] = 0.0
        for axis, until in list(self._blocked.items()):
            if self._now < until and np.count_nonzero(weighed) > 1:
                weighed[axis] = 0.0
            elif self._now >= until:
                del self._blocked[axis]
        if self.one_at_a_time:  # a layout of modes: the wrist or the hand, never both
            part = slice(3, 6) if weighed[3:].max() * 2 > weighed[:3].max() else slice(0, 3)
            mask = np.zeros(6, bool)
            mask[part] = True
            weighed[~mask] = 0.0
        keep = np.argsort(-weighed)[:axes]
        chosen = np.zeros(6)
        for index in keep:
            if weighed[index] > 0:
                chosen[index] = errors[index]
        return chosen

    def _button_speed(self, target: str) -> float:
        """The speed a button of ``target`` gives, if only buttons drive it in this mode; else 0."""
        mode = self.layout.modes[0] if self.layout.modes else ''
        entries = self.layout.entries_for(target, self._mode or mode)
        if not entries or any(e.kind == 'axis' for e in entries):
            return 0.0
        return self.scale * max(abs(e.scale) for e in entries)

    def _new_aim(self) -> None:
        self._aim = (float(self.rng.normal(0.0, self.profile.aim_noise)),
                     float(np.clip(self.rng.normal(1.0, 0.2), 0.5, 1.5)))

    def _fractions(self, linear: np.ndarray, angular: np.ndarray) -> Dict[str, float]:
        angle, factor = self._aim
        c, s = math.cos(angle), math.sin(angle)
        if np.any(linear[:2]):  # the thumb's error turns the stick's direction in its plane
            linear = np.array([c * linear[0] - s * linear[1], s * linear[0] + c * linear[1], linear[2]])
        elif linear[2]:
            linear = linear * c
        if np.any(angular[:2]):
            angular = np.array([c * angular[0] - s * angular[1], s * angular[0] + c * angular[1], angular[2]])
        values = np.concatenate([linear, angular]) * factor / self.scale
        return {name: float(v) for name, v in zip(NAMES, values) if abs(v) > 1e-6}

    def _gross(self, seen: Observation, errors: np.ndarray) -> Dict[str, float]:
        p = self.profile
        chosen = self._chosen(errors, p.axes)
        if not np.any(chosen):
            return {}
        self._stalled(seen, int(np.argmax(np.abs(chosen) / np.array([POSITION_UNIT] * 3 + [TURN_UNIT] * 3))))
        if int(self.rng.integers(0, 4)) == 0 or self._aim == (0.0, 1.0):
            self._new_aim()  # a thumb re-aims now and then
        linear, angular = chosen[:3], chosen[3:]
        n, m = float(np.linalg.norm(linear)), float(np.linalg.norm(angular))
        linear = linear / n * p.speed if n else linear
        angular = angular / m * p.turn_speed if m else angular
        return self._fractions(linear, angular)

    def _fine(self, errors: np.ndarray) -> Dict[str, float]:
        p, now = self.profile, self._now
        if self._stroke is not None:
            return dict(self._stroke[0])
        if now < self._pause_until:
            return {}
        chosen = self._chosen(errors, p.axes)
        if not np.any(chosen):
            return {}
        linear, angular = chosen[:3], chosen[3:]
        n, m = float(np.linalg.norm(linear)), float(np.linalg.norm(angular))
        # A button moves its axis at the button's speed, whatever is meant: a tap that long.
        buttons = {i: self._button_speed(NAMES[i]) for i in range(6) if chosen[i]}
        noise = float(self.rng.normal(1.0, 0.3))
        durations = {i: float(np.clip(abs(chosen[i]) / (buttons[i] or (p.fine_speed if i < 3 else p.fine_turn))
                                      * noise, 0.05, 0.8)) for i in buttons}
        sticks = [d for i, d in durations.items() if not buttons[i]]
        self._new_aim()
        linear = linear / n * p.fine_speed if n else linear
        angular = angular / m * p.fine_turn if m else angular
        fractions = self._fractions(linear, angular)
        taps = {NAMES[i]: now + d for i, d in durations.items() if buttons[i]}
        self._stroke = (fractions, now + max(sticks or durations.values()), taps)
        return fractions
