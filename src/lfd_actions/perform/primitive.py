"""A demonstration learned as a primitive, and a primitive planned from wherever the arm is.

The frame is the features' (``classify.features``): a primitive is a
motion, not a place. Its tool positions are taken relative to its start
(axes of the base), its orientation relative to its start in the hand's own
frame (``q0^-1 q``), its finger angles absolutely. Played from a new start
pose, the relative motion is turned about the base's vertical axis by the
change of heading (where the hand points, horizontally; the position's
azimuth when the hand points up or down): a lift still rises, a push goes
where the hand now points, a sweep swings about the base from its new side.
A request may give the goal pose instead; the DMP then bends the same
shape to end there (``dmp.similarity``).

``Plan`` is the result: tool pose, velocities and finger angles on a 100 Hz
grid, the times at which to send the fingers their goals, and how much the
displacement was scaled down to stay inside the workspace (``Workspace``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..arm import kinematics as kin
from ..classify.features import clean_samples
from ..dataset import (JOINT_POSITIONS, TOOL_ORIENTATION, TOOL_POSITION, Demonstration,
                       check_finite)
from . import model
from ..rotations import (matrix_to_quaternion, normalise_quaternions, quaternion_conjugate, quaternion_exp,
                         quaternion_log, quaternion_multiply, quaternion_to_matrix, rot_z, rotation_angle,
                         quaternions_to_matrices)
from .dmp import OrientationDMP, PositionDMP

DT = 0.01  # s, the plan's grid
MIN_SAMPLES = 4
# Below this horizontal length (of a unit vector) the hand points too
# steeply up or down to say where it points (as plans.plan_primitive's push).
MIN_POINTING = 0.3
# A finger move: the mean finger angle reverses by at least this (rad, of ~1 rad between open and closed).
FINGER_MOVE = 0.08
PLATEAU = 0.01  # rad: fingers this close to where a move began have not left yet
# m from the shoulder: how far the arm reaches (the kinematic model stretches to 0.708 m, the
# lab's recordings went to 0.695 m). Only a first, coarse test: the kinematic check decides, and
# the scripted demonstrator's tighter 0.62 m (plans.REACH) refused motions the arm can do
# (docs/perform.md, "Is the reach too tight?").
REACH = 0.70


class Refused(ValueError):
    """A primitive that cannot be performed from here, with the reason."""


@dataclass
class Primitive:
    """One demonstration learned: DMPs of its relative motion, and that motion played back once."""

    label: str
    source: str
    start_position: np.ndarray
    start_rotation: np.ndarray
    position: PositionDMP      # tool position minus the start's (m, base axes)
    orientation: OrientationDMP  # q0^-1 q (the hand's frame)
    fingers: PositionDMP       # finger angles (rad, 2016 convention)
    path: Tuple[np.ndarray, ...] = field(repr=False, default=())  # times, rel. positions, velocities
    # (time, goal angles) of the recorded fingers: their DMP rings after the hand's quick close
    # (1.0 -> 0.5 -> 1.0 rad), which as goals opened a grasp on what it held (docs/perform.md)
    moves: Tuple[Tuple[float, np.ndarray], ...] = field(repr=False, default=())

    @property
    def displacement(self) -> np.ndarray:
        return self.position.goal - self.position.start

    @property
    def duration(self) -> float:
        return self.position.duration


def learn(demo: Demonstration) -> Primitive:
    """The primitive of one demonstration; Refused for one that is empty, NaN or too short."""
    if len(demo) < MIN_SAMPLES:
        raise Refused(f'demonstration {demo.source or demo.label!r} has {len(demo)} samples; '
                      f'a primitive needs {MIN_SAMPLES} or more')
    try:
        check_finite(demo)
    except ValueError as error:
        raise Refused(str(error)) from None
    samples = clean_samples(demo.samples)
    times = samples[:, 0] - samples[0, 0]
    if np.any(np.diff(times) <= 0):
        raise Refused(f'demonstration {demo.source!r}: its sample times do not increase')
    positions = samples[:, TOOL_POSITION]
    quaternions = normalise_quaternions(samples[:, TOOL_ORIENTATION])
    relative = quaternion_multiply(quaternion_conjugate(quaternions[0])[None, :], quaternions)
    fingers = samples[:, JOINT_POSITIONS][:, 6:8]
    try:
        position = PositionDMP.fit(times, positions - positions[0], DT)
        orientation = OrientationDMP.fit(times, relative, DT)
        finger_dmp = PositionDMP.fit(times, fingers, DT)
    except ValueError as error:
        raise Refused(f'demonstration {demo.source!r}: {error}') from None
    primitive = Primitive(demo.label, demo.source, positions[0].copy(),
                          quaternion_to_matrix(quaternions[0]), position, orientation, finger_dmp)
    rollout = position.rollout(dt=DT)
    primitive.path = rollout[:3]
    primitive.moves = tuple(finger_moves(times, fingers))
    return primitive


def heading(position: np.ndarray, rotation: np.ndarray) -> Optional[float]:
    """Where the hand points about the base's vertical axis (rad), or None when it points up or down."""
    pointing = kin.approach_axis(rotation)
    if math.hypot(pointing[0], pointing[1]) < MIN_POINTING:
        return None
    return math.atan2(pointing[1], pointing[0])


def heading_change(start_position, start_rotation, position, rotation) -> float:
    """The turn about the base's vertical axis from a demonstration's start to the current pose (rad)."""
    before, now = heading(start_position, start_rotation), heading(position, rotation)
    if before is None or now is None:
        before = math.atan2(start_position[1], start_position[0])
        now = math.atan2(position[1], position[0])
    return (now - before + math.pi) % (2 * math.pi) - math.pi


# --- the workspace -----------------------------------------------------------------------

@dataclass(frozen=True)
class Workspace:
    """Where the tool may be planned: inside the reach, above the table, off the base's column."""

    reach: float = REACH          # m from the shoulder
    floor: float = 0.02           # m: the lowest the tool goes (table top at 0 in mico_link_base)
    min_radius: float = 0.15      # m from the base's vertical axis

    def violation(self, positions: np.ndarray) -> str:
        """Why ``positions`` (n, 3) leave the workspace, or ''."""
        far = float(np.max(np.linalg.norm(positions - kin.SHOULDER, axis=1)))
        if far > self.reach:
            return f'{far:.2f} m from the shoulder, beyond the reach of {self.reach:.2f} m'
        low = float(np.min(positions[:, 2]))
        if low < self.floor:
            return f'down to {low:.3f} m, below the table (lowest {self.floor:.2f} m)'
        near = float(np.min(np.hypot(positions[:, 0], positions[:, 1])))
        if near < self.min_radius:
            return f'{near:.2f} m from the base\'s axis (at least {self.min_radius:.2f} m)'
        return ''

    def clearance(self, paths: np.ndarray) -> np.ndarray:
        """How far inside each of ``paths`` (..., n, 3) stays at its nearest to a bound (m; < 0: it leaves)."""
        reach = self.reach - np.linalg.norm(paths - kin.SHOULDER, axis=-1)
        floor = paths[..., 2] - self.floor
        radius = np.hypot(paths[..., 0], paths[..., 1]) - self.min_radius
        return np.min(np.minimum(np.minimum(reach, floor), radius), axis=-1)

    def shrunk(self, margin: float) -> 'Workspace':
        """The workspace ``margin`` (m) inside every bound."""
        return Workspace(self.reach - margin, self.floor + margin, self.min_radius + margin)


# --- plans ----------------------------------------------------------------------------

@dataclass
class Plan:
    """The tool pose, its velocity and the fingers over time, from the current pose on."""

    label: str
    source: str
    times: np.ndarray          # s from the plan's start
    positions: np.ndarray      # (n, 3) m, mico_link_base
    velocities: np.ndarray     # (n, 3) m/s
    quaternions: np.ndarray    # (n, 4) x, y, z, w
    angular_velocities: np.ndarray  # (n, 3) rad/s, mico_link_base
    fingers: np.ndarray        # (n, 2) rad (2016 convention)
    finger_moves: List[Tuple[float, np.ndarray]]  # (time, goal angles): when to send the fingers a goal
    scale: float = 1.0         # of the demonstrated displacement
    speed: float = 1.0         # of the demonstrated speed
    notes: List[str] = field(default_factory=list)
    # the move to this plan's start from where the arm is, when the plan does not fit from there
    # (``start.find_start``), and the primitive it plays (to plan it again from where the move ended)
    reposition: Optional['Plan'] = field(default=None, repr=False)
    primitive: Optional[Primitive] = field(default=None, repr=False)

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def at(self, t: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, rotation matrix and angular velocity at ``t`` (held after the end)."""
        t = min(max(t, 0.0), self.duration)
        k = min(int(t / DT), len(self.times) - 2)
        a = (t - self.times[k]) / (self.times[k + 1] - self.times[k])
        a = min(max(a, 0.0), 1.0)
        position = (1 - a) * self.positions[k] + a * self.positions[k + 1]
        velocity = (1 - a) * self.velocities[k] + a * self.velocities[k + 1]
        q = normalise_quaternions((1 - a) * self.quaternions[k] + a * self.quaternions[k + 1])
        omega = (1 - a) * self.angular_velocities[k] + a * self.angular_velocities[k + 1]
        if t >= self.duration:
            velocity, omega = np.zeros(3), np.zeros(3)
        return position, velocity, quaternion_to_matrix(q), omega

    def sample(self, times: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``at`` for many times at once: positions, velocities, rotation matrices (n, 3, 3), angular velocities."""
        t = np.clip(np.asarray(times, dtype=np.float64), 0.0, self.duration)
        k = np.minimum((t / DT).astype(int), len(self.times) - 2)
        a = np.clip((t - self.times[k]) / (self.times[k + 1] - self.times[k]), 0.0, 1.0)[:, None]
        position = (1 - a) * self.positions[k] + a * self.positions[k + 1]
        moving = (t < self.duration)[:, None]
        velocity = ((1 - a) * self.velocities[k] + a * self.velocities[k + 1]) * moving
        q = (1 - a) * self.quaternions[k] + a * self.quaternions[k + 1]
        omega = ((1 - a) * self.angular_velocities[k] + a * self.angular_velocities[k + 1]) * moving
        return position, velocity, quaternions_to_matrices(q), omega

    def peak_speeds(self) -> Tuple[float, float]:
        return (float(np.max(np.linalg.norm(self.velocities, axis=1))),
                float(np.max(np.linalg.norm(self.angular_velocities, axis=1))))


def finger_moves(times: np.ndarray, fingers: np.ndarray, threshold: float = FINGER_MOVE
                 ) -> List[Tuple[float, np.ndarray]]:
    """Where the fingers' mean angle reverses by more than ``threshold``: a goal to send, and when.

    The fingers action takes one goal and moves at the hand's own speed, so
    the planned finger path becomes its turning points: at each turning
    point (and at the start) the next one is sent as the goal.
    """
    mean = fingers.mean(axis=1)
    turns = [0]
    direction = 0
    extreme = 0
    for k in range(1, len(mean)):
        # the last sample of a plateau counts as the extreme: the move starts when the fingers leave it
        if direction >= 0 and mean[k] >= mean[extreme] or direction <= 0 and mean[k] <= mean[extreme]:
            extreme = k
        if direction == 0 and abs(mean[k] - mean[0]) > threshold:
            direction = 1 if mean[k] > mean[0] else -1
        elif direction != 0 and abs(mean[k] - mean[extreme]) > threshold and \
                (mean[k] - mean[extreme]) * direction < 0:
            turns.append(extreme)
            direction = -direction
            extreme = k
    if direction != 0:
        turns.append(extreme if abs(mean[extreme] - mean[turns[-1]]) > threshold else len(mean) - 1)
    goals = []
    for begin, end in zip(turns[:-1], turns[1:]):
        leaving = np.flatnonzero(np.abs(mean[begin:end + 1] - mean[begin]) > PLATEAU)
        send = begin + max(int(leaving[0]) - 1, 0) if leaving.size else begin
        goals.append((float(times[send]), np.clip(fingers[end], kin.FINGER_LOWER, kin.FINGER_UPPER)))
    return goals


def _finger_goals(primitive: Primitive, fingers: np.ndarray, speed: float) -> List[Tuple[float, np.ndarray]]:
    """The demonstration's finger goals at its times (over ``speed``); none if its fingers never moved.

    A primitive whose fingers stayed put (a lift, a push, a sweep) leaves
    them as they are, open or closed: in a chain such as grasp, lift, sweep
    the hand keeps what it holds (the classifier's features count the
    gripper's closing and opening, not its angle).
    """
    return [(t / speed, goal.copy()) for t, goal in primitive.moves]


def plan_from(primitive: Primitive, position: np.ndarray, rotation: np.ndarray, fingers: np.ndarray,
              scale: float = 1.0, goal: Optional[Tuple[np.ndarray, np.ndarray]] = None,
              speed: float = 1.0) -> Plan:
    """``primitive`` played from the tool at ``position``/``rotation`` with the fingers at ``fingers``.

    ``scale`` shrinks the displacement about the start; ``goal`` (position,
    quaternion) replaces the demonstrated end; ``speed`` divides the duration.
    """
    turn = heading_change(primitive.start_position, primitive.start_rotation, position, rotation)
    turning = rot_z(turn)
    duration = primitive.duration / speed
    orientation_goal = None
    if goal is not None:
        relative_goal = turning.T @ (np.asarray(goal[0], float) - position)
        current = matrix_to_quaternion(rotation)
        orientation_goal = quaternion_multiply(quaternion_conjugate(current), normalise_quaternions(
            np.asarray(goal[1], float)))
        times, relative, velocity, _ = primitive.position.rollout(np.zeros(3), relative_goal, duration, DT)
    elif scale == 1.0 and speed == 1.0 and len(primitive.path):
        times, relative, velocity = primitive.path
    else:
        # The similarity scaling makes this the demonstrated path times ``scale`` exactly.
        times, relative, velocity, _ = primitive.position.rollout(
            np.zeros(3), scale * primitive.displacement, duration, DT)
    forcing = scale if goal is None else 1.0
    start_rotation = np.array([0.0, 0.0, 0.0, 1.0])
    relative_goal_q = orientation_goal
    if relative_goal_q is None and scale != 1.0:
        log_goal = quaternion_log(primitive.orientation.goal)
        relative_goal_q = quaternion_exp(scale * log_goal)
    _, relative_q, relative_omega, _ = primitive.orientation.rollout(
        start_rotation, relative_goal_q, duration, DT, forcing_scale=forcing)
    _, finger_path, _, _ = primitive.fingers.rollout(np.asarray(fingers, float), None, duration, DT,
                                                     scaling='none')
    # The fingers do not lengthen the plan: their goals come from the recorded
    # turning points (within the demonstration's time), and the fingers' DMP
    # rings on after a quick close.
    n = max(len(times), len(relative_q))
    times = np.arange(n) * DT
    relative, velocity = _held(relative, n), _held(velocity, n, still=True)
    relative_q, relative_omega = _held(relative_q, n), _held(relative_omega, n, still=True)
    finger_path = _held(finger_path, n)
    current_q = matrix_to_quaternion(rotation)
    quaternions = quaternion_multiply(current_q[None, :], relative_q[:n])
    finger_path = np.clip(finger_path[:n], kin.FINGER_LOWER, kin.FINGER_UPPER)
    plan = Plan(primitive.label, primitive.source, times[:n], position + relative[:n] @ turning.T,
                velocity[:n] @ turning.T, quaternions, relative_omega[:n] @ rotation.T, finger_path,
                _finger_goals(primitive, fingers, speed), scale, speed, primitive=primitive)
    return plan


def _held(values: np.ndarray, n: int, still: bool = False) -> np.ndarray:
    """``values`` made ``n`` long by repeating the last row (zeros for a velocity)."""
    if len(values) >= n:
        return values[:n]
    tail = np.zeros((n - len(values),) + values.shape[1:]) if still else np.repeat(values[-1:], n - len(values), 0)
    return np.concatenate([values, tail])


def start_distance(primitive: Primitive, position: np.ndarray, rotation: np.ndarray) -> float:
    """How far a demonstration's start is from the current pose: metres plus 0.1 m per radian."""
    return float(np.linalg.norm(primitive.start_position - position)
                 + 0.1 * rotation_angle(primitive.start_rotation, rotation))


def kinematic_check(plan: Plan, joints: Sequence[float], rate: float = model.RATE,
                    tolerance: float = model.TOLERANCE) -> str:
    """Why the arm could not follow ``plan`` from ``joints`` (joint limits, singularities), or ''."""
    return kinematic_follow(plan, joints, rate, tolerance)[0]


def kinematic_follow(plan: Plan, joints: Sequence[float], rate: float = model.RATE,
                     tolerance: float = model.TOLERANCE) -> Tuple[str, np.ndarray]:
    """``plan`` followed on the kinematic model from ``joints`` (``model.follow``): why the arm could not,
    or '', and the joints where it ended."""
    problem, reached, _ = kinematic_need(plan, joints, rate, tolerance)
    return problem, reached


def kinematic_need(plan: Plan, joints: Sequence[float], rate: float = model.RATE,
                   tolerance: float = model.TOLERANCE) -> Tuple[str, np.ndarray, float]:
    """``kinematic_follow``, and the most of its speed limit any joint needed on the way (``model.follow``)."""
    times = np.arange(0.0, plan.duration + 1.0 / rate, 1.0 / rate)
    positions, velocities, rotations, omegas = plan.sample(times)
    one = np.ones(1, dtype=bool)

    def reference(step, rows):
        return (positions[step][None], velocities[step][None], rotations[step][None], omegas[step][None], one)

    failed_at, worst, reached, singular, needs = model.follow(
        reference, np.asarray(joints, dtype=np.float64)[None, :6], len(times), rate, tolerance)
    if failed_at[0] >= 0:
        return (model.problem(float(worst[0]), float(times[failed_at[0]]), bool(singular[0])), reached[0],
                float(needs[0]))
    return '', reached[0], float(needs[0])
