"""The stored demonstrations of each label, and the choice of what to perform from the current pose.

``Library`` learns a label's demonstrations as primitives when first asked
for it. ``choose`` plans one of them from the current pose:

* ``nearest`` (the default, by measurement: docs/perform.md): the
  demonstration whose start is nearest the current pose among those whose
  motion fits the workspace whole; if none does (or the joints cannot follow
  it), the hand is first moved to the nearest start from which one does
  (``start.find_start``, within ``max_reposition``); failing that, the one
  that fits from here at the largest scale (not below ``MIN_SCALE``);
  otherwise refused, with the reasons;
* ``all``: the DMPs of all the label's demonstrations averaged in the
  frame of where each hand pointed, played like one demonstration.

The plan is then followed on the arm's kinematic model; a plan the joints
cannot follow (limits, singularities) gives way to the next candidate.
Its speed is lowered, if need be, to stay within the speed limits, and
(``within_joint_speeds``, when it begins) for its joints to stay within
``JOINT_SPEED_SHARE`` of theirs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import GROUP_SEPARATOR, Demonstration
from ..rotations import quaternion_exp, quaternion_log, quaternion_to_matrix, rot_z
from .primitive import (Plan, Primitive, Refused, Workspace, heading, heading_change, kinematic_check,
                        kinematic_need, learn, plan_from, start_distance)
from .start import MAX_DISTANCE, find_start

MODES = ('nearest', 'all')
SCALES = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5)
MIN_SCALE = SCALES[-1]
# Plans followed on the kinematic model before giving up: up to PER_SCALE of the nearest at
# each scale, whole first (measured: the nearest alone at each scale refused motions another
# demonstration of the label could do, near the edges; docs/perform.md).
PER_SCALE = 4
KINEMATIC_TRIES = PER_SCALE * len(SCALES)
# The most of its speed limit a primitive may need of any joint on the kinematic model; a plan
# needing more is slowed down until it does not (measured: docs/perform.md).
JOINT_SPEED_SHARE = 0.8


class Library:
    """Demonstrations by label (single primitives only: group recordings ``a|b`` are skipped)."""

    def __init__(self, demonstrations: Sequence[Demonstration], name: str = 'the dataset'):
        self.name = name
        self._demonstrations: Dict[str, List[Demonstration]] = {}
        self._learned: Dict[str, List[Primitive]] = {}
        self.problems: List[str] = []
        for demo in demonstrations:
            if demo.label and GROUP_SEPARATOR not in demo.label:
                self._demonstrations.setdefault(demo.label, []).append(demo)

    @property
    def labels(self) -> List[str]:
        return sorted(self._demonstrations)

    def count(self, label: str) -> int:
        return len(self._demonstrations.get(label, ()))

    def primitives(self, label: str) -> List[Primitive]:
        """The label's primitives; Refused naming the known labels, or why none could be learned."""
        if label in self._learned:
            return self._learned[label]
        demos = self._demonstrations.get(label)
        if not demos:
            known = ', '.join(self.labels) or 'none'
            raise Refused(f'no stored demonstrations of {label!r} in {self.name} (labels: {known})')
        learned, problems = [], []
        for demo in demos:
            try:
                learned.append(learn(demo))
            except Refused as error:
                problems.append(str(error))
        self.problems.extend(problems)
        if not learned:
            raise Refused(f'none of the {len(demos)} stored demonstrations of {label!r} can be '
                          f'learned: {problems[0]}')
        self._learned[label] = learned
        return learned


@dataclass(frozen=True)
class Limits:
    """Speed limits of the tool (the teleop's, or the arm's where lower)."""

    linear: float = 0.2    # m/s
    angular: float = 0.6   # rad/s


def choose(primitives: Sequence[Primitive], position: np.ndarray, rotation: np.ndarray,
           fingers: np.ndarray, joints: Optional[np.ndarray], workspace: Workspace = Workspace(),
           mode: str = 'nearest', speed: float = 1.0, limits: Limits = Limits(),
           goal: Optional[Tuple[np.ndarray, np.ndarray]] = None,
           max_reposition: float = MAX_DISTANCE) -> Plan:
    """The plan of one of ``primitives`` (one label's) from the current pose; Refused if none fits.

    Whole from here first; then whole from the nearest start that fits
    (``plan.reposition`` the move there; ``max_reposition`` 0: never); then
    scaled down from here.
    """
    if mode not in MODES:
        raise ValueError(f'mode must be one of {", ".join(MODES)}, got {mode!r}')
    if not primitives:
        raise Refused('no primitives to choose from')
    if mode == 'all':
        primitives = [average(primitives)]
    ranked = sorted(primitives, key=lambda p: start_distance(p, position, rotation))
    if goal is not None:
        return _towards_goal(ranked[0], position, rotation, fingers, joints, workspace, speed, limits, goal)
    planned: Dict[Tuple[int, float], Plan] = {}

    def plan_at(primitive: Primitive, scale: float) -> Plan:
        key = (id(primitive), scale)
        if key not in planned:
            planned[key] = _within_limits(primitive, position, rotation, fingers, scale, speed, limits)
        return planned[key]

    fitting = []
    reason = whole_reason = ''
    for order, primitive in enumerate(ranked):
        scales, why = fit_scales(primitive, position, rotation, workspace)
        reason = reason or why
        whole_reason = whole_reason or (why if 1.0 not in scales else '')
        fitting.extend((-scale, order, primitive) for scale in scales)
    # Whole before scaled, then nearest first; the joints have the last word:
    # the nearest few at each scale, from the whole down.
    fitting.sort(key=lambda entry: entry[:2])
    per_scale: Dict[float, int] = {}
    tries = []
    for entry in fitting:
        per_scale[entry[0]] = per_scale.get(entry[0], 0) + 1
        if per_scale[entry[0]] <= PER_SCALE:
            tries.append(entry)
    whole = [entry for entry in tries if entry[0] == -1.0]
    plan, problem = _followable(whole, plan_at, joints)
    if plan is not None:
        return plan
    here = (f'from where it was, {problem}' if problem else
            f'from where it was, it would go {whole_reason or reason}')
    moved = ''
    if max_reposition > 0:
        try:
            return find_start(ranked, position, rotation, fingers, joints, workspace,
                              lambda primitive: plan_at(primitive, 1.0), (limits.linear, limits.angular),
                              max_reposition, here)
        except Refused as error:
            moved = f'; {error}'
    scaled = [entry for entry in tries if entry[0] != -1.0]
    plan, scaled_problem = _followable(scaled[:KINEMATIC_TRIES], plan_at, joints)
    if plan is not None:
        plan.notes.append(f'scaled to {plan.scale:g} of the demonstrated displacement to '
                          'stay inside the workspace')
        return plan
    if scaled_problem or (problem and not reason):
        raise Refused((scaled_problem or problem) + moved)
    raise Refused(f'it would go {reason} even at {MIN_SCALE:g} of its size '
                  f'(nearest demonstration: {ranked[0].source}){moved}')


def _followable(entries, plan_at, joints) -> Tuple[Optional[Plan], str]:
    """The first of ``entries`` (-scale, order, primitive) the joints can follow, or None and why not."""
    problem = ''
    for negative_scale, _, primitive in entries:
        plan = plan_at(primitive, -negative_scale)
        problem = kinematic_check(plan, joints) if joints is not None else ''
        if not problem:
            return plan, ''
    return None, problem


def replan(plan: Plan, position: np.ndarray, rotation: np.ndarray, fingers: np.ndarray,
           joints: Optional[np.ndarray], workspace: Workspace = Workspace()) -> Plan:
    """``plan``'s primitive planned again, as it was, from where the arm now is (after a repositioning).

    Refused when, from here, it leaves the workspace or the joints cannot follow it.
    """
    again = plan_from(plan.primitive, position, rotation, fingers, plan.scale, None, plan.speed)
    again.notes = list(plan.notes)
    _refuse_unless_it_fits(again, workspace, joints, 'after repositioning it would go', 'after repositioning,')
    return again


def within_joint_speeds(plan: Plan, fingers: np.ndarray, joints: Optional[np.ndarray],
                        share: float = JOINT_SPEED_SHARE) -> Plan:
    """``plan`` (a primitive's, from where the arm is now, at ``joints``) slowed down if, on the kinematic
    model, it needs any joint faster than ``share`` of its speed limit: there the arm's rates are scaled
    down and the tool falls behind the plan, further than the model (no dynamics) says. The same path;
    ``plan`` itself if it needs no more, or if no slower plan the model follows does."""
    if joints is None or plan.primitive is None:
        return plan
    problem, _, need = kinematic_need(plan, joints)
    if problem or need <= share:
        return plan
    rotation = quaternion_to_matrix(plan.quaternions[0])
    slower = plan
    for _ in range(3):
        speed = slower.speed * share / (need * 1.02)
        slower = plan_from(plan.primitive, plan.positions[0], rotation, fingers, plan.scale, None, speed)
        problem, _, need = kinematic_need(slower, joints)
        if problem:
            return plan
        if need <= share:
            slower.notes = list(plan.notes) + [
                f'slowed to {speed:.2f} of the demonstrated speed for the joints to stay within '
                f'{share:g} of their speed limits']
            return slower
    return plan


def _refuse_unless_it_fits(plan: Plan, workspace: Workspace, joints: Optional[np.ndarray], leaves: str,
                           cannot_follow: str) -> None:
    """Refused, the reason after ``leaves`` or ``cannot_follow``, if ``plan`` leaves the workspace or the joints
    (from ``joints``; None: not checked) cannot follow it."""
    why = workspace.violation(plan.positions)
    if why:
        raise Refused(f'{leaves} {why}')
    problem = kinematic_check(plan, joints) if joints is not None else ''
    if problem:
        raise Refused(f'{cannot_follow} {problem}')


def fit_scales(primitive: Primitive, position: np.ndarray, rotation: np.ndarray,
               workspace: Workspace) -> Tuple[List[float], str]:
    """Those of ``SCALES`` at which the primitive's path stays in the workspace, and why the others fail."""
    turning = rot_z(_turn(primitive, position, rotation))
    relative = primitive.path[1] @ turning.T
    fitting, why = [], ''
    for scale in SCALES:
        problem = workspace.violation(position + scale * relative)
        if problem:
            why = problem  # the smallest scale's, as the refusal says
        else:
            fitting.append(scale)
    return fitting, why


def _turn(primitive, position, rotation) -> float:
    return heading_change(primitive.start_position, primitive.start_rotation, position, rotation)


def _within_limits(primitive, position, rotation, fingers, scale, speed, limits, goal=None) -> Plan:
    plan = plan_from(primitive, position, rotation, fingers, scale, goal, speed)
    linear, angular = plan.peak_speeds()
    excess = max(linear / limits.linear, angular / limits.angular)
    if excess > 1.0:
        slower = speed / (excess * 1.02)
        plan = plan_from(primitive, position, rotation, fingers, scale, goal, slower)
        plan.notes.append(f'slowed to {slower:.2f} of the demonstrated speed to stay within '
                          f'{limits.linear:g} m/s and {limits.angular:g} rad/s')
    return plan


def _towards_goal(primitive, position, rotation, fingers, joints, workspace, speed, limits, goal) -> Plan:
    goal_position = np.asarray(goal[0], dtype=np.float64).reshape(3)
    goal_quaternion = np.asarray(goal[1], dtype=np.float64).reshape(4)
    if not (np.all(np.isfinite(goal_position)) and np.all(np.isfinite(goal_quaternion))) \
            or abs(np.linalg.norm(goal_quaternion) - 1.0) > 0.05:
        raise Refused('the goal pose must be finite, its orientation a unit quaternion')
    why = workspace.violation(goal_position[None, :])
    if why:
        raise Refused(f'goal pose out of reach: {why}')
    plan = _within_limits(primitive, position, rotation, fingers, 1.0, speed, limits,
                          (goal_position, goal_quaternion))
    _refuse_unless_it_fits(plan, workspace, joints, 'the way to the goal pose would go', 'goal pose out of reach:')
    return plan


# --- all of a label's demonstrations as one -------------------------------------------------

# The averaged primitive's start: the hand pointing along +x, so that its
# heading change to the current pose is where the current hand points.
_AVERAGE_ROTATION = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def average(primitives: Sequence[Primitive]) -> Primitive:
    """One primitive whose DMP weights, goals and duration are the means of ``primitives``.

    Each demonstration's motion is first turned so that its hand points
    along +x (its azimuth where the hand pointed up or down): the weights
    live in phase, so demonstrations of different durations average.
    """
    first = primitives[0]
    rotated_weights, rotated_goals = [], []
    for primitive in primitives:
        angle = heading(primitive.start_position, primitive.start_rotation)
        if angle is None:
            angle = math.atan2(primitive.start_position[1], primitive.start_position[0])
        back = rot_z(-angle)
        rotated_weights.append(primitive.position.weights @ back.T)
        rotated_goals.append(back @ primitive.displacement)
    duration = float(np.mean([p.duration for p in primitives]))
    position = replace(first.position, weights=np.mean(rotated_weights, axis=0), duration=duration,
                       start=np.zeros(3), goal=np.mean(rotated_goals, axis=0))
    orientation_goal = quaternion_exp(np.mean([quaternion_log(p.orientation.goal) for p in primitives], axis=0))
    orientation = replace(first.orientation, duration=duration, goal=orientation_goal,
                          weights=np.mean([p.orientation.weights for p in primitives], axis=0))
    fingers = replace(first.fingers, duration=duration,
                      weights=np.mean([p.fingers.weights for p in primitives], axis=0),
                      start=np.mean([p.fingers.start for p in primitives], axis=0),
                      goal=np.mean([p.fingers.goal for p in primitives], axis=0))
    merged = Primitive(first.label, f'the mean of {len(primitives)} demonstrations',
                       np.array([0.35, 0.0, 0.3]), _AVERAGE_ROTATION, position, orientation, fingers)
    merged.path = position.rollout(dt=0.01)[:3]
    merged.moves = tuple((t * duration / first.duration, goal) for t, goal in first.moves)
    return merged

