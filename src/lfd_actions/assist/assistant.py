"""Assistance on the teleop chain: the teleop's arm commands in, assisted ones out (no ROS here).

``Assistant`` sits after ``teleop.TeleopCore``: told the hand's pose, the
scene's objects and the live recogniser's state as they come, it keeps the
belief (``intent.Intent``) and at every tick ``step`` blends the teleop's
arm command (``blending.blend``). ``goals_of`` turns objects into goals
(``study.goals.goals_from_objects`` for the study's scenes).

* ``mode`` 'none': ``step`` returns the command it was given, untouched,
  and nothing else is computed (the teleop's commands are today's).
* ``mode`` 'blend': assistance starts on; ``toggle`` (the pad's
  ``assist_toggle`` button) turns it off and on. Off, the belief is still
  kept (the markers show it) and commands pass unchanged.
* ``set_objects`` also tells the belief what the hand holds (an object's
  ``held``): the object it let go of last is not the next grasp.
* No command (None) stays none, and a zero command stays zero: assistance
  never moves the arm by itself.
* Without goals the commands pass unchanged: a scene without objects (said
  once: "no goals"), object poses not yet received or older than
  ``objects_timeout`` (said once each time it happens: no assistance from
  them), no hand pose for ``pose_timeout``. An object with a bad pose gives
  no goal (said once). A recogniser's state older than
  ``recognition_timeout`` is no evidence.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Set, Tuple

import numpy as np

from .blending import Blended, BlendSettings, blend
from .intent import Intent, IntentSettings
from .policy import Goal

MODES = ('none', 'blend')
Vector = Tuple[float, ...]
GoalsOf = Callable[[Mapping[str, Any], np.ndarray, np.ndarray], Tuple[List[Goal], List[str]]]


@dataclass(frozen=True)
class AssistSettings:
    mode: str = 'none'
    intent: IntentSettings = field(default_factory=IntentSettings)
    blend: BlendSettings = field(default_factory=BlendSettings)
    objects_timeout: float = 1.0  # s: older object poses give no goals
    pose_timeout: float = 0.5  # s: an older hand pose gives no assistance
    recognition_timeout: float = 1.0  # s: an older recogniser state is no evidence

    def __post_init__(self):
        if self.mode not in MODES:
            raise ValueError(f'assist must be one of {", ".join(MODES)}, got {self.mode!r}')
        for name in ('objects_timeout', 'pose_timeout', 'recognition_timeout'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be > 0 s, got {getattr(self, name)!r}')


@dataclass
class AssistStep:
    """What one tick gives: the arm command to publish and the state behind it."""

    arm: Optional[Vector]
    blended: Optional[Blended] = None
    goals: Tuple[Goal, ...] = ()
    probabilities: Dict[str, float] = field(default_factory=dict)
    log: List[Tuple[str, str]] = field(default_factory=list)


class Assistant:
    """Feed it what is seen as it comes and each tick's command; publish ``step(...).arm``."""

    def __init__(self, settings: AssistSettings, goals_of: GoalsOf):
        self.settings, self.goals_of = settings, goals_of
        self.enabled = settings.mode == 'blend'
        self.intent = Intent(settings.intent)
        self._objects: Optional[Mapping[str, Any]] = None
        self._objects_at = -math.inf
        self._hand: Optional[Tuple[np.ndarray, np.ndarray]] = None
        self._hand_at = -math.inf
        self._recognition: Optional[Tuple[str, float, Optional[np.ndarray]]] = None
        self._recognition_at = -math.inf
        self._said: Set[str] = set()
        self._why_none: Optional[str] = None

    @property
    def active(self) -> bool:
        return self.settings.mode == 'blend'

    def toggle(self) -> List[Tuple[str, str]]:
        """The pad's button: assistance off if on, on if off (nothing with mode 'none')."""
        if not self.active:
            return []
        self.enabled = not self.enabled
        return [('info', 'assistance on: commands are blended towards the most likely goal'
                 if self.enabled else 'assistance off: the pad drives the arm alone')]

    def set_objects(self, objects: Mapping[str, Any], now: float) -> None:
        before = self._held(self._objects)
        self._objects, self._objects_at = dict(objects), now
        self.intent.held(before, self._held(self._objects))

    @staticmethod
    def _held(objects: Optional[Mapping[str, Any]]) -> List[str]:
        return [name for name, state in (objects or {}).items() if getattr(state, 'held', False)]

    def set_hand(self, position: Sequence[float], rotation: np.ndarray, now: float) -> None:
        position = np.asarray(position, float)
        rotation = np.asarray(rotation, float)
        if np.all(np.isfinite(position)) and np.all(np.isfinite(rotation)):
            self._hand, self._hand_at = (position, rotation), now

    def set_recognition(self, label: str, confidence: float, predicted_end: Optional[Sequence[float]],
                        now: float) -> None:
        end = None if predicted_end is None else np.asarray(predicted_end, float)
        if end is not None and not np.all(np.isfinite(end)):
            end = None
        self._recognition, self._recognition_at = (label, float(confidence), end), now

    # -- each tick -----------------------------------------------------------
    def step(self, arm: Optional[Sequence[float]], now: float, dt: float) -> AssistStep:
        """The command to publish for the teleop's ``arm`` command at ``now`` (tick of ``dt`` s)."""
        command = None if arm is None else tuple(float(x) for x in arm)
        if not self.active:
            return AssistStep(command)
        log: List[Tuple[str, str]] = []
        goals = self._goals(now, log)
        if self._hand is not None:
            position, rotation = self._hand
            twist = command or (0.0,) * 6
            self.intent.update(goals, position, rotation, twist[:3], twist[3:6], dt)
            if self._recognition is not None and now - self._recognition_at <= self.settings.recognition_timeout:
                label, confidence, end = self._recognition
                self.intent.observe_recognition(label, confidence, end, dt)
        else:
            self.intent.reset()
        probabilities = self.intent.probabilities() if goals else {}
        out = AssistStep(command, None, tuple(goals), probabilities, log)
        if not self.enabled or command is None or not goals:
            return out
        position, rotation = self._hand
        out.blended = blend(command, position, rotation, goals, probabilities, self.settings.blend)
        out.arm = out.blended.command
        return out

    def _goals(self, now: float, log: List[Tuple[str, str]]) -> List[Goal]:
        s = self.settings
        if self._hand is None or now - self._hand_at > s.pose_timeout:
            return self._none('no hand pose' if self._hand is None else
                              f'the hand pose is over {s.pose_timeout:g} s old', log)
        if self._objects is None:
            return self._none('no object poses yet: no assistance from them', log)
        if now - self._objects_at > s.objects_timeout:
            return self._none(f'the object poses are over {s.objects_timeout:g} s old: no assistance '
                              'from them until fresh ones come', log)
        position, rotation = self._hand
        goals, problems = self.goals_of(self._objects, position, rotation)
        for problem in problems:
            if problem not in self._said:
                self._said.add(problem)
                log.append(('warn', f'assistance: {problem}'))
        if not goals:
            return self._none('the scene offers no goals: the operator\'s commands pass through unchanged', log)
        if self._why_none is not None:
            log.append(('info', f'assistance: {len(goals)} goal(s) again'))
            self._why_none = None
        return goals

    def _none(self, why: str, log: List[Tuple[str, str]]) -> List[Goal]:
        if why != self._why_none:
            self._why_none = why
            log.append(('warn', f'assistance: {why}'))
        return []


def goal_markers(goals: Sequence[Goal], probabilities: Mapping[str, float]) -> List[dict]:
    """What RViz should show of each goal: a sphere coloured by its probability, and its name.

    Blue (0.2, 0.4, 1.0) at probability 0 to orange (1.0, 0.5, 0.0) at 1, more opaque and
    larger (2 to 5 cm) the likelier; each ``{'name', 'position', 'rgba', 'diameter', 'text'}``.
    """
    markers = []
    for goal in goals:
        p = min(1.0, max(0.0, float(probabilities.get(goal.name, 0.0))))
        rgba = (0.2 + 0.8 * p, 0.4 + 0.1 * p, 1.0 - p, 0.4 + 0.6 * p)
        markers.append({'name': goal.name, 'position': tuple(float(x) for x in goal.position),
                        'rgba': rgba, 'diameter': 0.02 + 0.03 * p, 'text': f'{goal.name} {p:.2f}'})
    return markers
