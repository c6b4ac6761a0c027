"""Policy blending: the operator's twist bent towards the most likely goal (a pure function).

``blend(command, position, rotation, goals, probabilities)`` gives, for the
linear and the angular part of the twist each (``v`` the operator's part,
``u`` the assistance's):

    out = (1 - a) * v + a * u

* ``u`` points the way ``policy`` takes the hand to the most likely goal
  (not down onto what stands beside it), at the operator's own speed,
  slower near the goal (``position_gain`` / ``turn_gain`` times the
  distance left, ``way_left``: the hand is braked as it comes to the goal,
  not at the top of a rise that goes on across), and is zero
  at the goal. ``out`` keeps the
  blended direction at the blended speed ``(1 - a) |v| + a |u|``, so
  ``|out| <= |v|``: never faster than the operator's command, and no input
  (``v = 0``) gives no motion.
* Going down to a goal (the operator moving down, the way down), ``u`` is
  ``centred_descent``: across at ``centre_gain`` times the distance off the
  goal's centre, leaning at most 45 degrees, and down with the rest of the
  speed: the hand is over the goal early on the way down, not only at its
  end.
* The operator driving the hand alone (no turn of the wrist) towards a goal
  with an orientation: the wrist comes round with the hand
  (``carried_turn``), paced by the hand's assisted speed so that it arrives
  turned, at most ``carry_turn`` rad/s, with the share
  ``arbitration(c_angular) * agreement(v, u)``. The hand still, no turn.
* ``a = arbitration(c) * agreement(v, u)``. The confidence ``c`` is the
  probability that the way is right: the best goal's and that of every
  goal whose way points within ``same_way`` degrees of it (two blocks
  behind each other, or every block while the hand turns to point down).
  ``arbitration`` is 0 up to ``threshold``, rises linearly to ``most`` at
  ``full`` and stays there::

        a(c) = most * clip((c - threshold) / (full - threshold), 0, 1)

  ``agreement`` is 1 while the operator's part is within ``agree_full``
  degrees of the way, falls linearly in the cosine to 0 at a right angle,
  and is 0 beyond: input against the assisted direction gets no
  assistance at all, on the very tick it comes (the operator always wins).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional, Sequence, Tuple

import numpy as np

from .policy import HOLD_RADIUS, HOLD_TURN, OVER_RADIUS, Goal, cosine, position_error, rises_first, turn_error


@dataclass(frozen=True)
class BlendSettings:
    threshold: float = 0.5  # confidence up to which a = 0
    full: float = 0.8  # confidence from which a = most
    most: float = 0.8  # the largest share of the assistance: the operator keeps 1 - most at least
    agree_full: float = 60.0  # deg: the operator's part this close to the way gets the full a
    same_way: float = 20.0  # deg: goals whose ways agree this well count for the best one's confidence
    position_gain: float = 3.0  # 1/s: the assistance's speed near a goal, per metre left
    turn_gain: float = 2.0  # 1/s, per radian left
    over_radius: float = OVER_RADIUS  # m
    hold_radius: float = HOLD_RADIUS  # m
    hold_turn: float = HOLD_TURN  # rad
    carry_turn: float = 0.5  # rad/s: the fastest the wrist comes round with the hand driven alone; 0: never
    centre_gain: float = 3.0  # 1/s: going down to a goal, the speed across per metre off its centre; 0: straight

    def __post_init__(self):
        if not 0.0 <= self.threshold < self.full <= 1.0:
            raise ValueError(f'need 0 <= threshold < full <= 1, got {self.threshold!r} and {self.full!r}')
        if not 0.0 <= self.most < 1.0:
            raise ValueError(f'most must be in [0, 1): the operator always keeps a share, got {self.most!r}')
        if not 0.0 <= self.agree_full < 90.0 or not 0.0 <= self.same_way < 90.0:
            raise ValueError('agree_full and same_way are angles of 0 to 90 deg')
        for name in ('position_gain', 'turn_gain', 'over_radius', 'hold_radius', 'hold_turn', 'carry_turn',
                     'centre_gain'):
            if not getattr(self, name) >= 0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)!r}')


@dataclass(frozen=True)
class Blended:
    """One tick's blend: the command to send and why."""

    command: Tuple[float, ...]  # linear (m/s) then angular (rad/s)
    goal: Optional[Goal] = None  # the goal assisted towards, if any
    probability: float = 0.0  # the goal's
    confidence: Tuple[float, float] = (0.0, 0.0)  # linear, angular
    share: Tuple[float, float] = (0.0, 0.0)  # a of the linear part, of the angular part


def arbitration(confidence: float, settings: BlendSettings) -> float:
    """The assistance's share ``a`` for a confidence (0 below the threshold)."""
    s = settings
    ramp = (confidence - s.threshold) / (s.full - s.threshold)
    return s.most * min(1.0, max(0.0, ramp))


def agreement(command: np.ndarray, way: np.ndarray, settings: BlendSettings) -> float:
    """1 near the way, 0 at a right angle and against it; 1 when there is no way left (at the goal)."""
    c = cosine(command, way)
    if c is None:
        return 1.0
    if c <= 0.0:
        return 0.0
    full = math.cos(math.radians(settings.agree_full))
    return min(1.0, c / full)


def _part(command: np.ndarray, way: np.ndarray, gain: float, share: float,
          left: Optional[float] = None, assisted: Optional[np.ndarray] = None) -> np.ndarray:
    speed = float(np.linalg.norm(command))
    if speed == 0.0 or share == 0.0:
        return command
    if assisted is None:
        size = float(np.linalg.norm(way))
        left = size if left is None else left
        assisted_speed = min(speed, gain * left)
        assisted = np.zeros(3) if size == 0.0 else way / size * assisted_speed
    else:
        assisted_speed = float(np.linalg.norm(assisted))
    out = (1.0 - share) * command + share * assisted
    size = float(np.linalg.norm(out))
    if size == 0.0:
        return out
    # The direction blended, the speed blended too: turning the command does not slow it.
    return out * ((1.0 - share) * speed + share * assisted_speed) / size


def centred_descent(way: np.ndarray, speed: float, settings: BlendSettings) -> np.ndarray:
    """The assisted velocity (m/s) down a ``way`` that goes down to its goal: centred over it on the way.

    Straight at the goal, a hand that starts off-centre is still off-centre when the operator
    stops part of the way down (over the block, to turn the wrist or look): the rest is left
    for slow strokes across. Here the hand goes across at ``centre_gain`` times the distance
    off-centre, leaning at most 45 degrees from straight down (the cone over the goal that
    ``policy`` leads straight down in), and down with the rest of ``speed``; each braked near
    the goal as the straight way is (``position_gain`` times what is left of it). Never faster
    than ``speed``.
    """
    s = settings
    across = np.array([way[0], way[1], 0.0])
    off = float(np.linalg.norm(across))
    sideways = min(speed * math.sqrt(0.5), s.centre_gain * off)
    down = min(math.sqrt(max(speed * speed - sideways * sideways, 0.0)), s.position_gain * -float(way[2]))
    out = np.array([0.0, 0.0, -down])
    if off > 0.0:
        out += across / off * sideways
    return out


def carried_turn(turn_way: np.ndarray, hand: np.ndarray, left: float, share: float,
                 settings: BlendSettings) -> np.ndarray:
    """The wrist's turn (rad/s) carried with the hand's assisted ``hand`` velocity towards a goal.

    The angle left (``turn_way``) is spread over the way left (``left``, m) at the hand's speed, so
    that the wrist comes round as the hand arrives; braked as a turn of the operator's is
    (``turn_gain`` times the angle left), at most ``carry_turn``, times the ``share``. The hand
    still: no turn.
    """
    angle = float(np.linalg.norm(turn_way))
    speed = float(np.linalg.norm(hand))
    if angle == 0.0 or speed == 0.0 or share == 0.0 or settings.carry_turn == 0.0:
        return np.zeros(3)
    rate = settings.carry_turn if left <= 0.0 else min(settings.carry_turn, angle * speed / left)
    rate = min(rate, settings.turn_gain * angle)
    return turn_way / angle * rate * share


def way_left(goal: Goal, position: np.ndarray, way: np.ndarray, over_radius: float = OVER_RADIUS) -> float:
    """How far the assisted ``way`` still goes to ``goal`` (m): what the hand is braked by.

    A way up first (the hand below the goal's clearance, away from it across the table)
    goes on across once the hand is high enough: it is braked by the whole of it, up and
    across, not as if the hand were to stop at the top of the rise. Any other way ends at
    the goal (or, with up and down the operator's, over it): its own length.
    """
    across = float(np.hypot(*(np.asarray(goal.position, float) - np.asarray(position, float))[:2]))
    if rises_first(way) and across > over_radius:
        return float(way[2]) + across
    return float(np.linalg.norm(way))


def _vertical(way: np.ndarray, command: np.ndarray) -> np.ndarray:
    """The way without its up or down unless the operator already moves that way."""
    if way[2] * command[2] > 0.0:
        return way
    return np.array([way[0], way[1], 0.0])


def _confidence(best: Goal, ways: Mapping[str, np.ndarray], probabilities: Mapping[str, float],
                goals: Sequence[Goal], settings: BlendSettings) -> float:
    mine = ways[best.name]
    near = math.cos(math.radians(settings.same_way))
    total = 0.0
    for goal in goals:
        if goal.name not in ways:
            continue
        c = cosine(ways[goal.name], mine)
        same = (not np.any(mine) and not np.any(ways[goal.name])) if c is None else c >= near
        if goal is best or same:
            total += probabilities.get(goal.name, 0.0)
    return min(total, 1.0)


def blend(command: Sequence[float], position: np.ndarray, rotation: np.ndarray, goals: Sequence[Goal],
          probabilities: Mapping[str, float], settings: Optional[BlendSettings] = None) -> Blended:
    """The operator's twist ``command`` (6 numbers) blended towards the most likely of ``goals``."""
    s = settings or BlendSettings()
    command = tuple(float(c) for c in command)
    v, w = np.array(command[:3]), np.array(command[3:6])
    if not goals or (not np.any(v) and not np.any(w)):
        return Blended(command)
    best = max(goals, key=lambda g: probabilities.get(g.name, 0.0))
    linear_ways = {g.name: position_error(g, position, s.over_radius, s.hold_radius) for g in goals}
    turn_ways = {g.name: turn_error(g, rotation, s.hold_turn) for g in goals if g.rotation is not None}
    c_linear = _confidence(best, linear_ways, probabilities, goals, s)
    way = _vertical(linear_ways[best.name], v)
    a_linear = 0.0
    if np.any(v) and (np.any(way) or not np.any(linear_ways[best.name])):
        a_linear = arbitration(c_linear, s) * agreement(v, way, s)
    c_angular, a_angular = 0.0, 0.0
    # The operator drives the hand alone (no turn of the wrist): the wrist comes round with it,
    # as far as the hand heads along the way.
    carried = best.rotation is not None and not np.any(w)
    if best.rotation is not None:
        c_angular = _confidence(best, turn_ways, probabilities, goals, s)
        agreed = agreement(v, way, s) if carried else agreement(w, turn_ways[best.name], s)
        a_angular = arbitration(c_angular, s) * agreed
    left = way_left(best, position, way, s.over_radius)
    # Down to the goal (the operator going down): centred over it on the way. Its share follows the
    # operator's agreement with the centred way, once the straight way gave one: a command against
    # either gets none.
    descent = None
    if a_linear and way[2] < 0.0 and s.centre_gain > 0.0:
        descent = centred_descent(way, float(np.linalg.norm(v)), s)
        a_linear = arbitration(c_linear, s) * agreement(v, descent, s)
    out_v = _part(v, way, s.position_gain, a_linear, left, descent)
    if carried:
        out_w = carried_turn(turn_ways[best.name], out_v, left, a_angular, s)
    else:
        out_w = _part(w, turn_ways.get(best.name, np.zeros(3)), s.turn_gain, a_angular)
    assisted = best if (a_linear or a_angular) else None
    return Blended(tuple(float(x) for x in out_v) + tuple(float(x) for x in out_w), assisted,
                   probabilities.get(best.name, 0.0), (c_linear, c_angular), (a_linear, a_angular))
