"""Where to begin a primitive that does not fit from where the hand is: the nearest start that fits (no ROS here).

A person asked to push with the hand at the edge of the reach first brings
the hand back to where a push fits. ``find_start`` does that on the arm's
model. The candidate start positions are the hand's position shifted, up to
``max_distance`` (2, 4, 6.5, 9.6 cm, ..., each step a quarter longer than
the one before), along the axes and the cube's diagonals of the base, back
against the primitive's displacement, towards the middle of the workspace
(the home pose's radius and height, at the hand's azimuth) and between
those two. Each is tried with the hand as it is (the primitive is
then the one it would be from here, only shifted) and held as the lab held
it at the start of a demonstration (``upright``: home's orientation turned
to the start's azimuth; also where the hand is now): a wrist the last
primitives left twisted may not follow anything from where it is, whatever
the position. Nearest first (metres plus ``PER_RADIAN`` per radian the hand
turns, as ``primitive.start_distance`` counts; the most room inside the
workspace among starts as near), a start is taken when

* the primitive's whole path from it stays ``MARGIN`` inside the workspace
  (the move ends within the tracking's settling of the start, and the
  primitive is planned again from where it ended),
* the straight move there stays inside the workspace, and
* on the kinematic model the joints follow the move from where they are,
  and then the primitive from where the move left them (within the same
  tolerance as ``primitive.kinematic_check``).

The kinematic model follows the candidates in batches, all of a batch at
once (``model.follow``): the nearest 24, then the next 72, then 216, then
all the rest; the nearest that the joints can follow wins. When none of them does (the arm
twisted into a shape from which no nearby start can be followed), the arm
is brought back to home's shape turned to where the hand is, joint by joint
(``home_move``: the tool along the path the joints' straight way traces), as
the lab homed it, and the primitive is performed from there if it fits. The move is a straight line at a
minimum-jerk pace, the hand turning on the way at the same pace, peak
speeds ``SPEED`` and ``TURN_SPEED`` (within the speed limits): a plain
move, tracked as a primitive is (the same limits, cancel and operator rules).
"""
from __future__ import annotations

import itertools
import math
from typing import Callable, List, Optional, Sequence, Tuple

import numpy as np

from .. import rotations as rot
from ..rotations import quaternion_multiply, rot_z
from ..arm import kinematics as kin
from ..arm.plans import HOME_AZIMUTH, HOME_POSITION, HOME_ROTATION

from . import model
from .primitive import DT, MIN_POINTING, Plan, Primitive, Refused, Workspace, kinematic_follow

MAX_DISTANCE = 0.40  # m: the farthest the hand is moved to a start (``~max_reposition``)
STEP = 0.02          # m: the nearest candidate starts along a direction; farther ones are farther apart
SPACING = 1.25       # each step along a direction that much longer than the one before it, from 4 cm on
MARGIN = 0.015       # m: how far inside the workspace a start's primitive keeps
SPEED = 0.12         # m/s: the move's peak speed (the scripted demonstrator's approach's)
TURN_SPEED = 0.3     # rad/s: the move's peak turn rate (half the default limit)
PER_RADIAN = 0.1     # m: what a radian of the hand's turn counts for in how near a start is
MIN_MOVE_TIME = 1.0  # s
BATCHES = (24, 72, 216, 0)  # starts followed on the kinematic model at once, nearest first (0: all the rest)
DEMONSTRATIONS = 2   # of the label's, the nearest: their starts are searched (measured: docs/perform.md)
SUBSAMPLE = 3        # every SUBSAMPLE-th point of a path in the first, coarse workspace test
MIDDLE_RADIUS = float(math.hypot(HOME_POSITION[0], HOME_POSITION[1]))
MIDDLE_HEIGHT = float(HOME_POSITION[2])

Planner = Callable[[Primitive], Plan]  # a primitive planned whole from where the hand is


def directions(position: np.ndarray, displacement: np.ndarray) -> np.ndarray:
    """Unit vectors to shift a start along: back against ``displacement``, to the middle, between, the grid's."""
    wanted = []
    length = float(np.linalg.norm(displacement))
    back = -displacement / length if length > 1e-3 else None
    azimuth = math.atan2(position[1], position[0])
    middle = np.array([MIDDLE_RADIUS * math.cos(azimuth), MIDDLE_RADIUS * math.sin(azimuth),
                       MIDDLE_HEIGHT]) - position
    middle = middle / np.linalg.norm(middle) if np.linalg.norm(middle) > 1e-3 else None
    for vector in (back, middle):
        if vector is not None:
            wanted.append(vector)
    if back is not None and middle is not None and np.linalg.norm(back + middle) > 1e-3:
        wanted.append((back + middle) / np.linalg.norm(back + middle))
    for step in itertools.product((-1.0, 0.0, 1.0), repeat=3):
        if sum(map(abs, step)) in (1, 3):  # the axes and the cube's corners
            wanted.append(np.array(step) / np.linalg.norm(step))
    return np.array(wanted)


def distances(max_distance: float, step: float = STEP) -> np.ndarray:
    """How far along each direction the candidates are (m): ``step``, ``2 step``, then steps growing by
    ``SPACING``, up to ``max_distance`` (the last one exactly)."""
    found, length, gap = [], step, step
    while length <= max_distance + 1e-9:
        found.append(length)
        if length >= 2 * step - 1e-9:
            gap *= SPACING
        length += gap
    if found and max_distance - found[-1] > step / 2:
        found.append(max_distance)
    return np.round(np.array(found), 6)


def upright(positions: np.ndarray) -> np.ndarray:
    """The hand as the lab held it at a demonstration's start, at each of ``positions`` (m, 3): home's
    orientation turned about the base to the position's azimuth (m, 3, 3)."""
    turns = np.arctan2(positions[:, 1], positions[:, 0]) - HOME_AZIMUTH
    return np.einsum('mij,jk->mik', _about_z(turns), HOME_ROTATION)


def _about_z(turns: np.ndarray) -> np.ndarray:
    c, s = np.cos(turns), np.sin(turns)
    rotations = np.zeros((len(turns), 3, 3))
    rotations[:, 0, 0], rotations[:, 0, 1], rotations[:, 1, 0], rotations[:, 1, 1] = c, -s, s, c
    rotations[:, 2, 2] = 1.0
    return rotations


def candidate_starts(position: np.ndarray, rotation: np.ndarray, displacement: np.ndarray, max_distance: float,
                     step: float = STEP) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate start poses: positions (m, 3), rotations (m, 3, 3), and how near each is (m,: metres plus
    ``PER_RADIAN`` a radian), the hand as it is and ``upright`` (also where it is now)."""
    units = directions(position, displacement)
    lengths = distances(max_distance, step)
    offsets = (lengths[:, None, None] * units[None, :, :]).reshape(-1, 3)
    kept = position + offsets
    straight = np.concatenate([position[None], kept])
    turned = upright(straight)
    angles = np.array([rot.rotation_angle(rotation, other) for other in turned])
    differ = angles > 0.05
    starts = np.concatenate([kept, straight[differ]])
    rotations = np.concatenate([np.repeat(rotation[None], len(kept), 0), turned[differ]])
    lengths = np.concatenate([np.repeat(lengths, len(units)), [0.0], np.repeat(lengths, len(units))])
    costs = np.concatenate([lengths[:len(kept)], lengths[len(kept):][differ] + PER_RADIAN * angles[differ]])
    return starts, rotations, costs


def turn_at(primitive: Primitive, starts: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """The turn ``primitive.plan_from`` gives the primitive from each start pose (m,): the change of
    heading, or of the position's azimuth when the hand points up or down."""
    def headings(pointing):
        return np.arctan2(pointing[..., 1], pointing[..., 0]), np.hypot(pointing[..., 0], pointing[..., 1])

    before, before_length = headings(primitive.start_rotation[:, 2])
    now, now_length = headings(rotations[:, :, 2])
    by_azimuth = (now_length < MIN_POINTING) | (before_length < MIN_POINTING)
    azimuth = np.arctan2(starts[:, 1], starts[:, 0])
    start_azimuth = math.atan2(primitive.start_position[1], primitive.start_position[0])
    turns = np.where(by_azimuth, azimuth - start_azimuth, now - before)
    return (turns + math.pi) % (2 * math.pi) - math.pi


def _turned(vectors: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """``vectors`` (n, 3) turned about the vertical by each of ``turns`` (m,): (m, n, 3)."""
    return np.einsum('mij,nj->mni', _about_z(turns), vectors)


def shifted(plan: Plan, position: np.ndarray, rotation: np.ndarray, start: np.ndarray, start_rotation: np.ndarray,
            turn: float) -> Plan:
    """``plan`` (from ``position``, the hand at ``rotation``) as ``primitive.plan_from`` would plan it from the
    start pose: its path turned by ``turn`` more, its orientation composed with the start's."""
    turning, change = rot_z(turn), start_rotation @ rotation.T
    quaternions = quaternion_multiply(rot.matrix_to_quaternion(change)[None, :], plan.quaternions)
    return Plan(plan.label, plan.source, plan.times, start + (plan.positions - position) @ turning.T,
                plan.velocities @ turning.T, quaternions, plan.angular_velocities @ change.T, plan.fingers,
                list(plan.finger_moves), plan.scale, plan.speed, list(plan.notes), primitive=plan.primitive)


def move_duration(distance: float, angle: float, linear_limit: float, angular_limit: float) -> float:
    """How long the move to a start ``distance`` (m) and ``angle`` (rad) away takes (s): peak speeds are
    1.875 times the mean."""
    return max(MIN_MOVE_TIME, 1.875 * distance / min(SPEED, 0.9 * linear_limit),
               1.875 * angle / min(TURN_SPEED, 0.9 * angular_limit))


def _minimum_jerk(tau: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The share of the way at ``tau`` (0..1 of the duration), and its rate (per duration)."""
    return 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5, 30 * tau ** 2 - 60 * tau ** 3 + 30 * tau ** 4


def move_plan(position: np.ndarray, rotation: np.ndarray, target: np.ndarray, target_rotation: np.ndarray,
              fingers: np.ndarray, label: str, limits: Tuple[float, float]) -> Plan:
    """The tool from ``position`` straight to ``target`` at a minimum-jerk pace, turning on the way from
    ``rotation`` to ``target_rotation`` about one axis at the same pace; the fingers kept.
    ``move_duration`` long (``limits``: the linear and angular speed limits)."""
    offset = np.asarray(target, float) - np.asarray(position, float)
    turn = rot.rotation_vector(rotation.T @ target_rotation)  # in the hand's frame
    duration = move_duration(float(np.linalg.norm(offset)), float(np.linalg.norm(turn)), *limits)
    n = int(math.ceil(duration / DT)) + 1
    times = np.arange(n) * DT
    share, rate = _minimum_jerk(np.clip(times / duration, 0.0, 1.0))
    angle = float(np.linalg.norm(turn))
    axis = turn / angle if angle > 1e-12 else np.zeros(3)
    halves = share * angle / 2
    steps = np.concatenate([np.sin(halves)[:, None] * axis, np.cos(halves)[:, None]], axis=1)
    quaternions = quaternion_multiply(rot.matrix_to_quaternion(rotation)[None, :], steps)
    return Plan(label, 'the move to a start from which it fits', times, position + share[:, None] * offset,
                (rate / duration)[:, None] * offset, quaternions, (rate / duration)[:, None] * (rotation @ turn),
                np.repeat(np.asarray(fingers, float)[None, :2], n, 0), [])


def _move_workspace(workspace: Workspace, position: np.ndarray) -> Workspace:
    """The workspace the move must keep to: the arm's own, widened to where the hand already is."""
    return Workspace(max(workspace.reach, float(np.linalg.norm(position - kin.SHOULDER))),
                     min(workspace.floor, float(position[2])),
                     min(workspace.min_radius, float(math.hypot(position[0], position[1]))))


class Candidates:
    """The start poses of one primitive that keep inside the workspace, and what the model needs to follow
    each: the move there, then the primitive from there."""

    def __init__(self, base: Plan, position, rotation, starts, rotations, turns, limits: Tuple[float, float]):
        self.base, self.position, self.rotation = base, position, rotation
        self.starts, self.rotations, self.turns = starts, rotations, turns
        dt = 1.0 / model.RATE
        times = np.arange(0.0, base.duration + dt, dt)
        positions, self.velocities, self.plan_rotations, self.omegas = base.sample(times)
        self.relative = positions - position
        self.offsets = starts - position
        self.changes = rotations @ rotation.T                                  # base frame
        self.angles = rot.rotation_vectors(np.einsum('ji,mjk->mik', rotation, rotations))  # the hand's frame
        self.durations = np.array([move_duration(float(np.linalg.norm(d)), float(np.linalg.norm(a)), *limits)
                                   for d, a in zip(self.offsets, self.angles)])
        # the steps of each move as ``primitive.kinematic_check`` would follow its plan
        self.move_steps = np.array([len(np.arange(0.0, math.ceil(d / DT) * DT + dt, dt)) for d in self.durations])
        self.turnings = _about_z(turns)

    def steps(self, rows: np.ndarray) -> int:
        return int(np.max(self.move_steps[rows])) + len(self.relative)

    def reference(self, chosen: np.ndarray):
        """``model.Reference`` of the rows ``chosen``: each row's move, then its primitive from its start."""
        dt = 1.0 / model.RATE

        def at(step, rows):
            rows = chosen[rows]
            moving = (step < self.move_steps[rows])[:, None]
            share, rate = _minimum_jerk(np.clip(step * dt / self.durations[rows], 0.0, 1.0))
            pace = (rate / self.durations[rows])[:, None]
            later = step - self.move_steps[rows]
            k = np.clip(later, 0, len(self.relative) - 1)
            turning, change = self.turnings[rows], self.changes[rows]
            positions = np.where(moving, self.position + share[:, None] * self.offsets[rows],
                                 self.starts[rows] + np.einsum('rij,rj->ri', turning, self.relative[k]))
            velocities = np.where(moving, pace * self.offsets[rows],
                                  np.einsum('rij,rj->ri', turning, self.velocities[k]))
            on_way = self.rotation[None] @ rot.rotation_matrices(share[:, None] * self.angles[rows])
            rotations = np.where(moving[:, :, None], on_way, change @ self.plan_rotations[k])
            omegas = np.where(moving, pace * (self.angles[rows] @ self.rotation.T),
                              np.einsum('rij,rj->ri', change, self.omegas[k]))
            return positions, velocities, rotations, omegas, later < len(self.relative)
        return at


def find_start(primitives: Sequence[Primitive], position: np.ndarray, rotation: np.ndarray,
               fingers: np.ndarray, joints, workspace: Workspace, planner: Planner, limits: Tuple[float, float],
               max_distance: float = MAX_DISTANCE, why: str = '') -> Plan:
    """The plan of one of ``primitives`` (the nearest ``DEMONSTRATIONS``) from the nearest start pose that
    fits, its move there in ``reposition``.

    ``planner(primitive)`` plans a primitive whole from ``position`` (the
    candidates are that plan moved); ``joints`` None skips the kinematic
    model (workspace only); ``limits`` are the linear and angular speed
    limits; ``why`` says why it does not fit from here (for the note: "from
    where it was, ..."). Refused when no start within ``max_distance`` fits.
    """
    if max_distance < STEP or not primitives:
        raise Refused('repositioning is off')
    search, moving = workspace.shrunk(MARGIN), _move_workspace(workspace, position)
    groups: List[Candidates] = []
    ranked: List[Tuple[float, float, int, int]] = []  # how near, -clearance, group, row
    for primitive in primitives[:DEMONSTRATIONS]:
        base = planner(primitive)
        starts, rotations, costs = candidate_starts(position, rotation, base.positions[-1] - position, max_distance)
        turns = turn_at(primitive, starts, rotations) - turn_at(primitive, position[None], rotation[None])[0]
        relative = np.concatenate([base.positions[::SUBSAMPLE], base.positions[-1:]]) - position
        clearance = search.clearance(starts[:, None, :] + _turned(relative, turns))
        way = np.linspace(0.0, 1.0, 11)[None, :, None] * (starts - position)[:, None, :] + position
        inside = np.flatnonzero((clearance >= 0.0) & (moving.clearance(way) >= 0.0))
        if len(inside):
            groups.append(Candidates(base, position, rotation, starts[inside], rotations[inside], turns[inside],
                                     limits))
            ranked.extend((round(float(costs[k]), 6), -float(clearance[k]), len(groups) - 1, row)
                          for row, k in enumerate(inside))
    if not ranked:
        raise Refused(f'no start within {max_distance:.2f} m keeps it {MARGIN * 100:.1f} cm inside the workspace')
    ranked.sort()
    problem, first = '', 0
    for size in (BATCHES if joints is not None else (1,)):
        size = size or len(ranked)
        batch = ranked[first:first + size]
        first += size
        passed = set()
        for index, group in enumerate(groups):
            rows = np.array([row for _, _, g, row in batch if g == index], dtype=int)
            if not len(rows) or joints is None:
                passed.update((index, row) for row in rows)
                continue
            failed_at, worst, _, singular, _ = model.follow(
                group.reference(rows), np.repeat(np.asarray(joints, float)[None, :6], len(rows), 0), group.steps(rows))
            passed.update((index, row) for row, fail in zip(rows, failed_at) if fail < 0)
            if (failed_at >= 0).any():
                bad = int(np.argmax(failed_at >= 0))
                problem = problem or model.problem(float(worst[bad]), failed_at[bad] / model.RATE, bool(singular[bad]))
        for _, _, index, row in batch:
            if (index, row) in passed:
                return _chosen(groups[index], row, fingers, limits, why)
    homed = _via_home(primitives[:DEMONSTRATIONS], position, rotation, fingers, joints, workspace, planner, limits,
                      max_distance, why) if joints is not None else None
    if homed is not None:
        return homed
    raise Refused(f'no start within {max_distance:.2f} m fits: of the nearest {min(first, len(ranked))}, the joints '
                  f'could follow none ({problem}), nor from home\'s shape')


# --- back to home's shape ---------------------------------------------------------------

_HOME_TOOL = kin.forward_kinematics(kin.HOME_JOINTS)[0]
_TURNED = kin.forward_kinematics(kin.HOME_JOINTS + np.array([0.1, 0, 0, 0, 0, 0]))[0]
# how the tool's azimuth turns with joint 1 (+1 or -1)
_JOINT1_SIGN = float(np.sign(math.atan2(_TURNED[1], _TURNED[0]) - math.atan2(_HOME_TOOL[1], _HOME_TOOL[0])))
JOINT_SHARE = 0.5  # of each joint's speed limit, at most, on the way home


def home_shape(joints: np.ndarray, position: np.ndarray) -> np.ndarray:
    """Home's joint angles turned by joint 1 to the hand's azimuth, the endless joints the nearest way round."""
    azimuth = math.atan2(position[1], position[0])
    target = kin.HOME_JOINTS.copy()
    target[0] += _JOINT1_SIGN * (azimuth - HOME_AZIMUTH)
    endless = np.isinf(kin.JOINT_LOWER) & np.isinf(kin.JOINT_UPPER)
    target[endless] = kin.wrap_near(target[endless], np.asarray(joints, float)[:6][endless])
    return target


def home_move(joints: np.ndarray, position: np.ndarray, fingers: np.ndarray, label: str,
              limits: Tuple[float, float]) -> Plan:
    """The tool along the path the joints trace going straight (minimum jerk) to ``home_shape``: the plan
    of its pose and twist, within ``JOINT_SHARE`` of each joint's speed limit and the tool's limits."""
    start = np.asarray(joints, float)[:6]
    change = home_shape(start, position) - start
    duration = max(MIN_MOVE_TIME, 1.875 * float(np.max(np.abs(change) / (JOINT_SHARE * kin.MAX_JOINT_SPEED))))
    for _ in range(8):
        n = int(math.ceil(duration / DT)) + 1
        times = np.arange(n) * DT
        share, rate = _minimum_jerk(np.clip(times / duration, 0.0, 1.0))
        tools, jacobians = kin.jacobians(start + share[:, None] * change)
        twists = np.einsum('nij,nj->ni', jacobians, (rate / duration)[:, None] * change)
        excess = max(np.max(np.linalg.norm(twists[:, :3], axis=1)) / min(SPEED, 0.9 * limits[0]),
                     np.max(np.linalg.norm(twists[:, 3:], axis=1)) / min(TURN_SPEED, 0.9 * limits[1]))
        if excess <= 1.0:
            break
        duration *= excess * 1.02
    quaternions = np.array([rot.matrix_to_quaternion(tool[:3, :3]) for tool in tools])
    return Plan(label, 'the way back to home\'s shape', times, tools[:, :3, 3].copy(), twists[:, :3], quaternions,
                twists[:, 3:], np.repeat(np.asarray(fingers, float)[None, :2], n, 0), [])


def _via_home(primitives, position, rotation, fingers, joints, workspace, planner, limits, max_distance, why
              ) -> Optional[Plan]:
    """The first of ``primitives`` whole from home's shape, its way there in ``reposition``; None if none fits
    (or home's shape puts the hand farther than ``max_distance`` from where it is)."""
    move = home_move(joints, position, fingers, primitives[0].label, limits)
    if np.linalg.norm(move.positions[-1] - position) > max_distance or \
            _move_workspace(workspace, position).violation(move.positions):
        return None
    trouble, reached = kinematic_follow(move, joints)
    if trouble:
        return None
    start, start_rotation = move.positions[-1], rot.quaternion_to_matrix(move.quaternions[-1])
    for primitive in primitives:
        turn = float(turn_at(primitive, start[None], start_rotation[None])[0]
                     - turn_at(primitive, position[None], rotation[None])[0])
        plan = shifted(planner(primitive), position, rotation, start, start_rotation, turn)
        if workspace.violation(plan.positions) or kinematic_follow(plan, reached)[0]:
            continue
        plan.reposition = move
        reason = f' ({why})' if why else ''
        plan.notes.insert(0, f'repositioned first: the arm went back to home\'s shape, the hand '
                             f'{100 * np.linalg.norm(start - position):.0f} cm away, to a start from which it '
                             f'fits{reason}')
        return plan
    return None


def _chosen(group: Candidates, row: int, fingers, limits, why: str) -> Plan:
    start, start_rotation = group.starts[row], group.rotations[row]
    plan = shifted(group.base, group.position, group.rotation, start, start_rotation, float(group.turns[row]))
    plan.reposition = move_plan(group.position, group.rotation, start, start_rotation, fingers, plan.label, limits)
    turned = np.degrees(np.linalg.norm(group.angles[row]))
    hand = f' (and turned {turned:.0f} degrees, as a demonstration starts)' if turned > 1.0 else ''
    reason = f' ({why})' if why else ''
    plan.notes.insert(0, f'repositioned first: the hand moved {100 * np.linalg.norm(group.offsets[row]):.0f} cm'
                         f'{hand} to a start from which it fits{reason}')
    return plan
