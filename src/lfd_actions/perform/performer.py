"""Primitives performed one after another, each from wherever the one before left the arm (no ROS here).

``Performer.perform`` takes a list of requests (a label, or a demonstration
to perform instead, and an optional goal pose), plans each from the pose the
arm is in when its turn comes (``library.choose``) and follows it
(``tracking.track``). When it fits only from another start, the hand is
first moved there (the plan's ``reposition``, tracked as a plan is, with the
same limits and stop rules), and the primitive planned again from where that
move ended (slowed, if need be, for its joints to keep within their
speed limits: ``library.within_joint_speeds``); the move is the outcome's
``reposition``, apart from the primitive's ``start``..``end``. If it no
longer fits from there, one more move is allowed. A refused or failed primitive does not stop the rest;
a stop (cancel, the operator taking over, the driver gone) ends the whole
list, the primitives not yet begun answered as not performed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import Demonstration
from .library import Library, Limits, choose, replan, within_joint_speeds
from .primitive import Plan, Refused, Workspace, learn
from .start import MAX_DISTANCE
from .tracking import Arm, Gains, Tracking, track

MAX_SPEED_SCALE = 3.0
MOVES = 2  # repositioning moves before one primitive, at most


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
    reposition: Optional[Tracking] = field(default=None, repr=False)  # the move to the start, if any
    reposition_distance: float = 0.0  # m

    @property
    def stopped(self) -> str:
        """Why it was stopped (cancel, operator, driver gone), during the move or the primitive, or ''."""
        for tracking in (self.reposition, self.tracking):
            if tracking is not None and tracking.stopped:
                return tracking.stopped
        return ''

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
    max_reposition: float = MAX_DISTANCE  # m: the farthest the hand moves to a start that fits (0: never)


class Performer:
    """Plans and follows requests through an ``Arm``."""

    def __init__(self, library: Library, options: Options = Options()):
        self.library = library
        self.options = options

    def perform(self, arm: Arm, requests: Sequence[Request], speed: float = 1.0,
                should_stop: Callable[[], str] = lambda: '',
                feedback: Callable[[int, float, float, bool], None] = lambda index, progress, error, moving: None,
                on_start: Callable[[int, str, float], None] = lambda index, label, time: None
                ) -> List[Outcome]:
        """Perform ``requests`` in order; one ``Outcome`` per request.

        ``feedback(index, progress, error, repositioning)`` at each tick: of
        the primitive's plan, or (``repositioning`` true) of the move to its start.
        """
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
            if outcome.stopped:
                stopped = outcome.stopped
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
                          self.options.mode, speed, self.options.limits, request.goal,
                          self.options.max_reposition)
        except Refused as error:
            return Outcome(request.label, False, f'refused: {error}', now, now)
        moved, distance = None, 0.0
        for move in range(MOVES):
            if plan.reposition is None:
                break
            distance += float(np.linalg.norm(plan.reposition.positions[-1] - plan.reposition.positions[0]))
            step = track(plan.reposition, arm, self.options.limits, self.options.gains, should_stop,
                         lambda progress, error: feedback(index, progress, error, True))
            moved = step if moved is None else joined(moved, step)
            if moved.stopped:
                return Outcome(request.label, False, f'stopped while repositioning: {moved.stopped}', moved.start,
                               moved.end, None, None, reposition=moved, reposition_distance=distance)
            try:
                plan = self._again(arm, plan, primitives, speed, move + 1 < MOVES)
            except Refused as error:
                return Outcome(request.label, False, f'refused: {error}', arm.now(), arm.now(),
                               reposition=moved, reposition_distance=distance)
        if request.goal is None:
            plan = within_joint_speeds(plan, arm.fingers(), arm.joints())
        on_start(index, request.label, arm.now())
        tracking = track(plan, arm, self.options.limits, self.options.gains, should_stop,
                         lambda progress, error: feedback(index, progress, error, False))
        if tracking.stopped:
            message = f'stopped: {tracking.stopped}'
            success = False
        else:
            message = 'performed' + ''.join(f'; {note}' for note in plan.notes)
            success = True
        return Outcome(request.label, success, message, tracking.start, tracking.end, plan, tracking,
                       reposition=moved, reposition_distance=distance)

    def _again(self, arm, plan: Plan, primitives, speed: float, move: bool) -> Plan:
        """``plan`` from where the move to its start ended; otherwise chosen afresh there (with a move of its
        own only if ``move``: the arm can end a move a little off its plan, and a start the model found
        may then be just too far for the joints)."""
        pose, fingers = arm.pose(), arm.fingers()
        if pose is None or fingers is None:
            raise Refused('no driver: no tool pose or finger angles after repositioning')
        _, position, rotation = pose
        try:
            return replan(plan, position, rotation, fingers, arm.joints(), self.options.workspace)
        except Refused as error:
            again = choose(primitives, position, rotation, fingers, arm.joints(), self.options.workspace,
                           self.options.mode, speed, self.options.limits, None,
                           self.options.max_reposition if move else 0.0)
            again.notes.insert(0, f'{plan.notes[0]}, but {error}: chosen again from there')
            return again


def joined(first: Tracking, second: Tracking) -> Tracking:
    """Two trackings one after the other as one (two moves to a start: the outcome's ``reposition``)."""
    offset = second.start - first.start
    return Tracking(first.start, second.end, first.times + [t + offset for t in second.times],
                    first.errors + second.errors, first.angle_errors + second.angle_errors, second.stopped)


def stretches(repositioned: Sequence[bool]) -> List[List[int]]:
    """The performed parts (their indices) in runs unbroken by a repositioning: each run is one motion to
    segment, the moves between them left out (``[False, True, False]`` gives ``[[0], [1, 2]]``)."""
    runs: List[List[int]] = []
    for index, moved in enumerate(repositioned):
        if moved or not runs:
            runs.append([])
        runs[-1].append(index)
    return runs
