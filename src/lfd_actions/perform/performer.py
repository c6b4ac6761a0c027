"""Primitives performed one after another, each from wherever the one before left the arm (no ROS here).

``Performer.perform`` takes a list of requests (a label, or a demonstration
to perform instead, and an optional goal pose), plans each from the pose the
arm is in when its turn comes (``library.choose``) and follows it
(``tracking.track``). A refused or failed primitive does not stop the rest;
a stop (cancel, the operator taking over, the driver gone) ends the whole
list, the primitives not yet begun answered as not performed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import Demonstration
from .library import Library, Limits, choose
from .primitive import Plan, Refused, Workspace, learn
from .tracking import Arm, Gains, Tracking, track

MAX_SPEED_SCALE = 3.0


@dataclass
class Request:
    """One primitive to perform: a label's, or ``demonstration`` itself; ``goal``: (position, quaternion)."""

    label: str
    demonstration: Optional[Demonstration] = None
    goal: Optional[Tuple[np.ndarray, np.ndarray]] = None


@dataclass
class Outcome:
    """What became of one request."""

    label: str
    success: bool
    message: str
    start: float = 0.0   # s of the arm's clock: when its plan began (or when it was refused)
    end: float = 0.0
    plan: Optional[Plan] = field(default=None, repr=False)
    tracking: Optional[Tracking] = field(default=None, repr=False)
    recognized: str = ''

    @property
    def seconds(self) -> float:
        return max(0.0, self.end - self.start)

    @property
    def tracking_error_rms(self) -> float:
        return self.tracking.rms if self.tracking else 0.0

    @property
    def tracking_error_max(self) -> float:
        return self.tracking.max if self.tracking else 0.0


@dataclass(frozen=True)
class Options:
    workspace: Workspace = Workspace()
    limits: Limits = Limits()
    gains: Gains = Gains()
    mode: str = 'nearest'


class Performer:
    """Plans and follows requests through an ``Arm``."""

    def __init__(self, library: Library, options: Options = Options()):
        self.library = library
        self.options = options

    def perform(self, arm: Arm, requests: Sequence[Request], speed: float = 1.0,
                should_stop: Callable[[], str] = lambda: '',
                feedback: Callable[[int, float, float], None] = lambda index, progress, error: None,
                on_start: Callable[[int, str, float], None] = lambda index, label, time: None
                ) -> List[Outcome]:
        """Perform ``requests`` in order; one ``Outcome`` per request."""
        if not (speed > 0 and speed <= MAX_SPEED_SCALE):
            raise ValueError(f'speed_scale must be in (0, {MAX_SPEED_SCALE:g}], got {speed!r}')
        outcomes: List[Outcome] = []
        stopped = ''
        for index, request in enumerate(requests):
            if stopped:
                outcomes.append(Outcome(request.label, False, f'not performed: {stopped}', arm.now(),
                                        arm.now()))
                continue
            outcome = self._one(arm, index, request, speed, should_stop, feedback, on_start)
            outcomes.append(outcome)
            if outcome.tracking is not None and outcome.tracking.stopped:
                stopped = outcome.tracking.stopped
            elif should_stop():
                stopped = should_stop()
        return outcomes

    def _one(self, arm, index, request, speed, should_stop, feedback, on_start) -> Outcome:
        now = arm.now()
        pose, fingers = arm.pose(), arm.fingers()
        if pose is None or fingers is None:
            return Outcome(request.label, False, 'no driver: no tool pose or finger angles yet', now, now)
        _, position, rotation = pose
        try:
            if request.demonstration is not None:
                primitives = [learn(request.demonstration)]
            else:
                primitives = self.library.primitives(request.label)
            plan = choose(primitives, position, rotation, fingers, arm.joints(), self.options.workspace,
                          self.options.mode, speed, self.options.limits, request.goal)
        except Refused as error:
            return Outcome(request.label, False, f'refused: {error}', now, now)
        on_start(index, request.label, arm.now())
        tracking = track(plan, arm, self.options.limits, self.options.gains, should_stop,
                         lambda progress, error: feedback(index, progress, error))
        if tracking.stopped:
            message = f'stopped: {tracking.stopped}'
            success = False
        else:
            message = 'performed' + ''.join(f'; {note}' for note in plan.notes)
            success = True
        return Outcome(request.label, success, message, tracking.start, tracking.end, plan, tracking)
