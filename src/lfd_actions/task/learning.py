"""What ``learn_task`` does: demonstrations of a task, with their objects, become a program (no ROS here).

For each demonstration:

1. its primitives are found by the classifier's own segmentation
   (``segment.segmentation.segment_and_classify``, as ``classify_action -g``);
2. what the hand did is found in the fingers (``finger_events``): each
   close and each open, and the object closed on (the nearest to the tool
   point, within ``GRASP_REACH``);
3. the recording is cut at the parts' ends, at the segmentation's own
   candidate boundaries (pauses, speed dips, sharp turns: the waypoints)
   and at the finger events; each piece in which the hand moves
   (``MIN_TRAVEL``, ``MIN_TURN``) is a step, named as the part it lies in,
   ending at the tool's pose there, and a finger event belongs to the step
   it follows;
4. each step's frame is chosen (``rule_frame``): the object the step ends
   over (within ``NEAR``, horizontally, of the tool or of what it carries),
   else the object it carries, else the robot's base.

Several demonstrations are aligned step by step: their finger events must
match (the same grasps and releases, of the same objects), and between
two of them the steps are matched by label (``_align``). Each step's frame
is then the one in which the matched goals agree best; the rule's frame is
kept unless another is more consistent by ``MARGIN``. The goal is the mean
of the matched goals in that frame. ``frames='base'`` gives the baseline:
every goal where the demonstration's hand was, in the base frame.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import JOINT_POSITIONS, TOOL_ORIENTATION, TOOL_POSITION, Demonstration
from ..perform.primitive import FINGER_MOVE
from ..rotations import normalise_quaternions, quaternion_to_matrix
from ..segment.motion import hysteresis, runs, window_speed
from ..segment.options import SegmentationOptions
from ..segment.segmentation import segment_and_classify
from .frames import BASE, BASE_FRAME, Frame, object_frame, turn_between
from .paths import step_path
from .program import (ORIENTATION_TOLERANCE, PASSING_TOLERANCE, PASSING_TURN_TOLERANCE, POSITION_TOLERANCE,
                      Program, Step)

MIN_TRAVEL = 0.01  # m: a piece that moves the tool less than this, and turns it less than MIN_TURN, is no step
MIN_TURN = 0.1  # rad
NEAR = 0.06  # m, horizontally: a step that ends this near an object ends over it
GRASP_REACH = 0.08  # m from the tool point: the object the fingers closed on
OPEN_BELOW = 0.5  # rad: fingers this far closed at the first step's start count as open (closed: ~1 rad)
MARGIN = 0.005  # m: another frame replaces the rule's only when its goals agree this much better
FRAME_MODES = ('choose', 'base')


class LearningError(ValueError):
    """Demonstrations that cannot become a program, with the reason."""


@dataclass
class Event:
    index: int  # the sample where the fingers begin to move
    end: int  # where they stop
    kind: str  # 'close' or 'open'
    item: str = ''  # the object closed on ('' for none, and for an open: what it let go)


@dataclass
class Draft:
    """A step found in one demonstration: samples ``start`` to ``end``, before its frame is chosen."""

    demo: Demonstration
    start: int
    end: int
    label: str
    fingers: str = 'none'
    carries: str = ''
    fingers_on: str = ''  # what the fingers closed on or let go of at the end

    @property
    def goal(self) -> Tuple[np.ndarray, np.ndarray]:
        samples = self.demo.samples[self.end]
        return samples[TOOL_POSITION].copy(), samples[TOOL_ORIENTATION] / np.linalg.norm(samples[TOOL_ORIENTATION])

    def time(self, index: int) -> float:
        return float(self.demo.times[index])

    def frame(self, name: str) -> Frame:
        """The frame ``name`` as it stood when the step began."""
        if name == BASE:
            return BASE_FRAME
        return object_frame(name, *self.demo.objects[name].at(self.time(self.start)))

    def local_goal(self, name: str) -> Tuple[np.ndarray, np.ndarray]:
        return self.frame(name).to_local(*self.goal)

    def held_at(self) -> Optional[np.ndarray]:
        """Where the carried object sat in the hand at the end (the tool's frame)."""
        if not self.carries:
            return None
        position, quaternion = self.goal
        held, _ = self.demo.objects[self.carries].at(self.time(self.end))
        return quaternion_to_matrix(quaternion).T @ (held - position)

    def path(self) -> np.ndarray:
        """The tool's path over the step, re-timed to the arm's limits (``paths.step_path``)."""
        window = slice(self.start, self.end + 1)
        return step_path(self.demo.tool_positions[window], self.demo.tool_orientations[window])

    def duration(self) -> float:
        return float(self.path()[-1, 0])

    def source(self) -> str:
        return f'{self.demo.source} [{self.start}:{self.end + 1}]'


def finger_events(demo: Demonstration, options: SegmentationOptions = SegmentationOptions()) -> List[Event]:
    """Each close and open of the fingers, and what it closed on.

    A finger move is a run of finger speed above the segmentation's own
    thresholds (``finger_speed_start``/``_stop``, as its gripper-change
    candidates), whose mean angle changes by ``FINGER_MOVE`` or more
    (fingers squeezing an object ease off by a hundredth of a radian: no move).
    """
    times = demo.times
    mean = demo.samples[:, JOINT_POSITIONS][:, 6:8].mean(axis=1)
    interval = float(np.median(np.diff(times))) if len(times) > 1 else 1.0
    half = max(1, int(round(options.speed_window / (2.0 * interval))))
    speed = window_speed(mean, times, half)
    moving = hysteresis(speed > options.finger_speed_start, speed > options.finger_speed_stop)
    events, held = [], ''
    for a, b, value in runs(moving):
        change = float(mean[min(b, len(mean) - 1)] - mean[a])
        if not value or abs(change) < FINGER_MOVE:
            continue
        end = min(b, len(mean) - 1)
        if change > 0:
            held = nearest_object(demo, end, GRASP_REACH)
            events.append(Event(a, end, 'close', held))
        else:
            events.append(Event(a, end, 'open', held))
            held = ''
    return events


def nearest_object(demo: Demonstration, index: int, reach: float) -> str:
    """The object nearest the tool point at sample ``index``, if within ``reach`` (m), else ''."""
    tool = demo.tool_positions[index]
    distances = {name: float(np.linalg.norm(track.at(demo.times[index])[0] - tool))
                 for name, track in demo.objects.items()}
    name = min(distances, key=distances.get, default='')
    return name if name and distances[name] <= reach else ''


def drafts(demo: Demonstration, segments, candidates: Sequence[int], events: Sequence[Event],
           notes: List[str]) -> List[Draft]:
    """The steps of one demonstration: cut at its parts' ends, the segmentation's candidate boundaries
    (pauses, dips, turns: where the hand reached a waypoint) and the finger events."""
    last = len(demo) - 1
    cuts = sorted({0, last} | {min(s.start, last) for s in segments} | {min(s.end - 1, last) for s in segments}
                  | {min(c, last) for c in candidates} | {e.index for e in events})
    positions, orientations = demo.tool_positions, normalise_quaternions(demo.tool_orientations)
    steps: List[Draft] = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        travel = float(np.linalg.norm(positions[b] - positions[a]))
        if travel < MIN_TRAVEL and turn_between(orientations[a], orientations[b]) < MIN_TURN:
            continue
        steps.append(Draft(demo, a, b, _label(segments, a, b), carries=_carried(events, a)))
    for event in events:
        before = [step for step in steps if step.end <= event.index]
        if not before:
            notes.append(f'{demo.source}: the fingers {event.kind} at {demo.times[event.index] - demo.times[0]:.1f} s '
                         'before the hand moved: left out (the program starts with the hand as it is)')
            continue
        before[-1].fingers, before[-1].fingers_on = event.kind, event.item
    return steps


def _label(segments, a: int, b: int) -> str:
    """The label of the part overlapping samples a..b most (the nearest part when none does)."""
    def overlap(segment):
        return min(b, segment.end - 1) - max(a, segment.start)
    return max(segments, key=lambda s: (overlap(s), -abs(s.start - a))).label


def _carried(events: Sequence[Event], index: int) -> str:
    """The object in the hand at sample ``index``: closed on before it and not let go since."""
    held = ''
    for event in events:
        if event.index <= index:
            held = event.item if event.kind == 'close' else ''
    return held


def rule_frame(draft: Draft) -> str:
    """The object the step ends over, else the one it carries, else the base."""
    position, _ = draft.goal
    if draft.carries:
        position, _ = draft.demo.objects[draft.carries].at(draft.time(draft.end))
    distances = {}
    for name in draft.demo.objects:
        if name != draft.carries:
            where, _ = draft.demo.objects[name].at(draft.time(draft.start))
            distances[name] = float(np.hypot(*(where - position)[:2]))
    nearest = min(distances, key=distances.get, default='')
    if nearest and distances[nearest] <= NEAR:
        return nearest
    return draft.carries or BASE


def _spread(locals_: Sequence[Tuple[np.ndarray, np.ndarray]]) -> float:
    """How far goals are from their mean: m, plus 0.1 m per radian of orientation."""
    positions = np.array([p for p, _ in locals_])
    mean_q = _mean_quaternion([q for _, q in locals_])
    turns = [turn_between(q, mean_q) for _, q in locals_]
    return float(np.sqrt(np.mean(np.sum((positions - positions.mean(axis=0)) ** 2, axis=1)))
                 + 0.1 * np.mean(turns))


def _mean_quaternion(quaternions) -> np.ndarray:
    first = np.asarray(quaternions[0], float)
    signed = [q if float(np.dot(q, first)) >= 0 else -np.asarray(q) for q in quaternions]
    mean = np.mean(signed, axis=0)
    return mean / np.linalg.norm(mean)


def merge(matched: Sequence[Draft], frames: str) -> Step:
    """One step of the program from its drafts, one per demonstration that has it."""
    reference = matched[0]
    if frames == 'base':
        chosen = BASE
    else:
        rules = [rule_frame(d) for d in matched]
        rule = max(sorted(set(rules)), key=rules.count)
        shared = [name for name in [BASE] + sorted(reference.demo.objects)
                  if all(name == BASE or name in d.demo.objects for d in matched)]
        spreads = {name: _spread([d.local_goal(name) for d in matched]) for name in shared}
        best = min(spreads, key=spreads.get)
        chosen = rule if rule in spreads and spreads[rule] <= spreads[best] + MARGIN else best
    goals = [d.local_goal(chosen) for d in matched]
    carries = reference.carries if all(d.carries == reference.carries for d in matched) else ''
    held = [d.held_at() for d in matched] if carries and frames != 'base' else []
    return Step(reference.label, chosen, np.mean([p for p, _ in goals], axis=0),
                _mean_quaternion([q for _, q in goals]),
                reference.fingers, reference.duration(),
                POSITION_TOLERANCE if reference.fingers != 'none' else PASSING_TOLERANCE,
                ORIENTATION_TOLERANCE if reference.fingers != 'none' else PASSING_TURN_TOLERANCE, carries,
                np.mean(held, axis=0) if held else None, [d.source() for d in matched], reference.path())


def _phases(steps: Sequence[Draft]) -> List[List[Draft]]:
    """The steps up to each finger event, then those after the last."""
    phases: List[List[Draft]] = [[]]
    for step in steps:
        phases[-1].append(step)
        if step.fingers != 'none':
            phases.append([])
    return [phase for phase in phases if phase]


def _align(reference: Sequence[Draft], other: Sequence[Draft]) -> Dict[int, Draft]:
    """Reference step index -> the other's step matched to it: the fewest label changes and
    skips, in order, their last steps matched (both end with the same finger event)."""
    n, m = len(reference), len(other)
    cost = np.full((n + 1, m + 1), np.inf)
    cost[0, :] = np.arange(m + 1)
    cost[:, 0] = np.arange(n + 1)
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            change = 0.0 if reference[i - 1].label == other[j - 1].label else 1.0
            if (i == n) != (j == m):
                change = np.inf if reference[-1].fingers != 'none' else change
            cost[i, j] = min(cost[i - 1, j - 1] + change, cost[i - 1, j] + 1, cost[i, j - 1] + 1)
    matched, i, j = {}, n, m
    while i > 0 and j > 0:
        change = 0.0 if reference[i - 1].label == other[j - 1].label else 1.0
        if (i == n) != (j == m) and reference[-1].fingers != 'none':
            change = np.inf
        if cost[i, j] == cost[i - 1, j - 1] + change:
            matched[i - 1] = other[j - 1]
            i, j = i - 1, j - 1
        elif cost[i, j] == cost[i - 1, j] + 1:
            i -= 1
        else:
            j -= 1
    return matched


def _signature(steps: Sequence[Draft]) -> List[Tuple[str, str]]:
    return [(s.fingers, s.fingers_on) for s in steps if s.fingers != 'none']


@dataclass
class Learned:
    program: Program
    notes: List[str] = field(default_factory=list)
    per_demonstration: List[List[Draft]] = field(default_factory=list, repr=False)


def learn_program(demonstrations: Sequence[Demonstration], classifier, task: str,
                  options: SegmentationOptions = SegmentationOptions(), frames: str = 'choose',
                  segment=segment_and_classify) -> Learned:
    """The program of ``task`` from its demonstrations; LearningError saying why it cannot be learned.

    ``segment(classifier, demo, options)``: the segmentation (``classify_action -g``'s).
    """
    if frames not in FRAME_MODES:
        raise ValueError(f'frames must be one of {", ".join(FRAME_MODES)}, got {frames!r}')
    if not demonstrations:
        raise LearningError(f'no demonstrations of {task!r} to learn from')
    for demo in demonstrations:
        if not demo.objects:
            raise LearningError(f'{demo.source or demo.label}: the demonstration watched no objects (record it '
                                'with the recorder\'s ~objects or ~scene_objects; docs/recording.md)')
    notes: List[str] = []
    per_demo = []
    for demo in demonstrations:
        segmentation = segment(classifier, demo, options)
        if not len(segmentation):
            raise LearningError(f'{demo.source}: no primitives found ({segmentation.note})')
        candidates = segmentation.motion.candidates if segmentation.motion is not None else []
        steps = drafts(demo, list(segmentation), candidates, finger_events(demo, options), notes)
        if not steps:
            raise LearningError(f'{demo.source}: the hand never moved')
        per_demo.append(steps)
    signatures = [_signature(steps) for steps in per_demo]
    for demo, signature in zip(demonstrations[1:], signatures[1:]):
        if signature != signatures[0]:
            raise LearningError(f'{demo.source} does not show what {demonstrations[0].source} shows: the hand '
                                f'{_describe(signature)} there, {_describe(signatures[0])} in the first')
    phases = [_phases(steps) for steps in per_demo]
    program_steps = []
    for number in range(len(phases[0])):
        counts = [len(p[number]) for p in phases]
        reference = phases[int(np.argmax([counts.count(c) for c in counts]))][number]
        matches: List[List[Draft]] = [[step] for step in reference]
        for other in phases:
            if other[number] is reference:
                continue
            for index, draft in _align(reference, other[number]).items():
                matches[index].append(draft)
        program_steps += [merge(matched, frames) for matched in matches]
    first = per_demo[0][0]
    fingers = float(first.demo.samples[first.start, JOINT_POSITIONS][6:8].mean())
    program = Program(task, program_steps, [d.source for d in demonstrations],
                      fingers_at_start='close' if fingers > OPEN_BELOW else 'open')
    return Learned(program, notes, per_demo)


def _describe(signature) -> str:
    if not signature:
        return 'never grasps'
    return ', '.join(f'{"closes on" if kind == "close" else "lets go of"} {item or "nothing"}'
                     for kind, item in signature)

