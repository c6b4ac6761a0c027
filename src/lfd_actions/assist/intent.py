"""What the operator seems to want: a belief over the candidate goals, never certain (pure numpy).

``Intent`` keeps a score (a log-likelihood) per goal and one for ``FREE``,
none of them (the operator wants something the scene's goals do not name).
At every tick it is told the goals, the hand's pose and the operator's own
command (the teleop's twist before any assistance), and it adds evidence:

* **the operator's command**, as in the cost-to-go formulation of policy
  blending (Dragan and Srinivasa 2013, the distance left as the cost to
  go): moving the hand by ``ds`` at an angle ``theta`` to the straight line
  to a goal costs that goal ``linear_weight * ds * (1 - cos theta)``
  (nothing when heading straight for it); from low beside a goal, where
  ``policy.position_error`` leads up first, the angle to that way up counts
  if it is the smaller (lifting a held block to carry it over is heading for
  the places across the table, not away from them); turning the wrist likewise with
  ``angular_weight`` and ``policy.turn_error``. ``FREE`` explains every
  command as well as a goal off by ``acos(free_agreement)`` would, and so
  does a goal the hand is already at (within half of ``policy.HOLD_RADIUS``),
  or one that wants any orientation when the wrist turns;
* **the hand's pose**: the ways are measured from where the hand is at each
  tick, and a goal the hand is over gets ``proximity`` nats (a Gaussian of
  its distance across the table, ``proximity_radius``), gone as soon as the
  hand leaves. The hand's
  *assisted* velocity is never evidence: assistance would confirm itself
  (the runaway belief the literature warns about);
* **the live recogniser** (``observe_recognition``): a goal near the
  predicted end of the primitive in progress gains ``prediction_weight *
  confidence`` nats per second (a Gaussian of ``prediction_radius``), and
  a label in ``LABEL_KINDS`` favours goals of its kind (``label_weight *
  confidence`` nats per second);
* **what the hand let go of** (``held``, told what the hand held at the
  last objects and holds now): the grasp of the object it let go of last
  loses ``let_go`` nats (more than ``proximity``: the hand above the block it
  has just stacked is not heading for it), until the hand holds something
  again. Retreating from a stack, a correction down over the block just let
  go made its grasp the most likely and the assistance pulled towards it.

Scores fade while the operator moves (``memory``, a time constant in
seconds), and stay while the pad rests, so that the belief follows a change
of mind within about a ``memory`` of moving the new way. Probabilities are
the softmax of the scores mixed with ``floor`` of a uniform share: no goal
ever reaches certainty (at most ``1 - floor * n / (n + 1)`` for ``n``
goals besides ``FREE``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from .policy import HOLD_RADIUS, HOLD_TURN, Goal, cosine, position_error, rises_first, turn_error

FREE = 'free'
# The live recogniser's labels (arm.plans.PRIMITIVES) that say which kind of goal is near:
# closing the hand is a grasp; lifting comes before a place.
LABEL_KINDS: Mapping[str, str] = {'grasp': 'grasp', 'lift': 'place'}


@dataclass(frozen=True)
class IntentSettings:
    linear_weight: float = 40.0  # nats per metre moved at a right angle to a goal's way
    angular_weight: float = 4.0  # nats per radian turned at a right angle to a goal's turn
    memory: float = 1.0  # s of moving over which evidence fades (time constant)
    free_agreement: float = 0.0  # FREE explains a command as well as a goal this cos off
    floor: float = 0.05  # the share spread evenly: no probability reaches 1
    proximity: float = 2.0  # nats for a goal the hand is over
    proximity_radius: float = 0.04  # m across the table
    prediction_weight: float = 1.0  # nats/s at the predicted end, per unit of the recogniser's confidence
    prediction_radius: float = 0.08  # m
    label_weight: float = 0.5  # nats/s for goals of the label's kind, per unit of confidence
    let_go: float = 3.0  # nats against grasping again the object the hand let go of last, until it grasps

    def __post_init__(self):
        for name in ('memory', 'proximity_radius', 'prediction_radius'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)!r}')
        for name in ('linear_weight', 'angular_weight', 'proximity', 'prediction_weight', 'label_weight',
                     'let_go'):
            if not getattr(self, name) >= 0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)!r}')
        if not -1.0 <= self.free_agreement <= 1.0:
            raise ValueError(f'free_agreement must be a cosine, -1 to 1, got {self.free_agreement!r}')
        if not 0.0 < self.floor < 1.0:
            raise ValueError(f'floor must be in (0, 1): no goal may become certain, got {self.floor!r}')


class Intent:
    """The belief over goals; ``update`` it every tick, read ``probabilities``."""

    def __init__(self, settings: Optional[IntentSettings] = None):
        self.settings = settings or IntentSettings()
        self.goals: Tuple[Goal, ...] = ()
        self.scores: Dict[str, float] = {FREE: 0.0}
        self._position: Optional[np.ndarray] = None
        self.let_go_of: Optional[str] = None  # the object the hand let go of last (None once it grasps again)

    def reset(self) -> None:
        self.goals, self.scores, self._position = (), {FREE: 0.0}, None
        self.let_go_of = None

    def held(self, before: Sequence[str], now: Sequence[str]) -> None:
        """What the hand held at the last objects and holds now: an object let go is not the next grasp."""
        if now:
            self.let_go_of = None
        elif before:
            self.let_go_of = sorted(before)[0]

    def _sync(self, goals: Sequence[Goal]) -> None:
        # Goals that stay keep their scores; new ones start level with FREE's neutral 0.
        self.goals = tuple(goals)
        self.scores = {FREE: self.scores.get(FREE, 0.0),
                       **{g.name: self.scores.get(g.name, 0.0) for g in self.goals}}

    def update(self, goals: Sequence[Goal], position: np.ndarray, rotation: np.ndarray,
               linear: Sequence[float], angular: Sequence[float], dt: float) -> None:
        """One tick of ``dt`` s: the goals now, the hand's pose, the operator's twist (m/s, rad/s)."""
        s = self.settings
        self._sync(goals)
        self._position = np.asarray(position, float)
        v, w = np.asarray(linear, float), np.asarray(angular, float)
        speed, rate = float(np.linalg.norm(v)), float(np.linalg.norm(w))
        if dt <= 0 or (speed == 0.0 and rate == 0.0):
            return
        self._fade(dt)
        free_cost = (s.linear_weight * speed + s.angular_weight * rate) * (1.0 - s.free_agreement)
        self.scores[FREE] -= free_cost * dt
        for goal in self.goals:
            cost = 0.0
            if speed:
                c = self._agreement(v, goal, position)
                cost += s.linear_weight * speed * (1.0 - (s.free_agreement if c is None else c))
            if rate:
                c = None if goal.rotation is None else cosine(w, turn_error(goal, rotation, HOLD_TURN / 2))
                cost += s.angular_weight * rate * (1.0 - (s.free_agreement if c is None else c))
            self.scores[goal.name] -= cost * dt

    @classmethod
    def _agreement(cls, v: np.ndarray, goal: Goal, position: np.ndarray) -> Optional[float]:
        """cos of the angle between the command and the straight line to ``goal``, or the way up first."""
        straight = cls._straight(goal, position)
        c = cosine(v, straight)
        if c is None:
            return None
        way = position_error(goal, position)
        if not rises_first(way):
            return c  # not a way up first: the straight line says it
        up = cosine(v, way)
        return c if up is None else max(c, up)

    @staticmethod
    def _straight(goal: Goal, position: np.ndarray) -> np.ndarray:
        error = np.asarray(goal.position, float) - position
        return np.zeros(3) if float(np.linalg.norm(error)) <= HOLD_RADIUS / 2 else error

    def _fade(self, dt: float) -> None:
        keep = math.exp(-dt / self.settings.memory)
        self.scores = {name: score * keep for name, score in self.scores.items()}

    def observe_recognition(self, label: str, confidence: float, predicted_end: Optional[np.ndarray],
                            dt: float) -> None:
        """The live recogniser's state over ``dt`` s: its label, vote share and predicted end (m)."""
        s = self.settings
        if dt <= 0 or not math.isfinite(confidence) or confidence <= 0:
            return
        kind = LABEL_KINDS.get(label)
        for goal in self.goals:
            gain = 0.0
            if predicted_end is not None:
                d = float(np.linalg.norm(np.asarray(goal.position) - np.asarray(predicted_end, float)))
                gain += s.prediction_weight * math.exp(-0.5 * (d / s.prediction_radius) ** 2)
            if kind is not None and goal.kind == kind:
                gain += s.label_weight
            self.scores[goal.name] += gain * min(confidence, 1.0) * dt

    def probabilities(self) -> Dict[str, float]:
        """goal name -> probability, and ``FREE``'s; they sum to 1 and each stays below 1."""
        s = self.settings
        logits = dict(self.scores)
        if self._position is not None:
            for goal in self.goals:
                d = float(np.hypot(*(np.asarray(goal.position) - self._position)[:2]))
                logits[goal.name] += s.proximity * math.exp(-0.5 * (d / s.proximity_radius) ** 2)
        if self.let_go_of is not None:
            for goal in self.goals:
                if goal.kind == 'grasp' and goal.item == self.let_go_of:
                    logits[goal.name] -= s.let_go
        top = max(logits.values())
        weights = {name: math.exp(value - top) for name, value in logits.items()}
        total = sum(weights.values())
        even = 1.0 / len(weights)
        return {name: (1.0 - s.floor) * weight / total + s.floor * even for name, weight in weights.items()}

    def best(self) -> Tuple[Optional[Goal], float]:
        """The most likely goal (not ``FREE``) and its probability; (None, 0) without goals."""
        if not self.goals:
            return None, 0.0
        p = self.probabilities()
        goal = max(self.goals, key=lambda g: p[g.name])
        return goal, p[goal.name]
