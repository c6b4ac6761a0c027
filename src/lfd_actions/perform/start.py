"""Where to begin a primitive that does not fit from where the hand is: the nearest start that fits (no ROS here).

A person asked to push with the hand at the edge of the reach first brings
the hand back to where a push fits. ``find_start`` does that on the arm's
model. The candidate starts are the hand's position shifted, in
``STEP`` steps up to ``max_distance``, along the axes and diagonals of the
base, back against the primitive's displacement, towards the middle of the
workspace (the home pose's radius and height, at the hand's azimuth) and
between those two. The orientation is kept, so the primitive is the one it
would be from here, only shifted. Nearest first (the most room inside the
workspace among starts as near), a start is taken when

* the primitive's whole path from it stays ``MARGIN`` inside the workspace
  (the move ends within the tracking's settling of the start, and the
  primitive is planned again from where it ended),
* the straight move there stays inside the workspace, and
* on the kinematic model the joints follow the move from where they are,
  and then the primitive from where the move left them (within the same
  tolerance as ``primitive.kinematic_check``).

The kinematic model follows the candidates in batches, all of a batch at
once (``model.follow``): the nearest 24, then the next 72, then 216; the
nearest that the joints can follow wins. The move is a straight line at a
minimum-jerk pace, its peak speed ``SPEED`` (within the speed limits): a
plain move, tracked as a primitive is (the same limits, cancel and
operator rules).
"""
from __future__ import annotations

import itertools
import math
from typing import Callable, List, Sequence, Tuple

import numpy as np

from ..arm.plans import HOME_POSITION, SHOULDER, rot_z
from . import model
from .primitive import DT, Plan, Primitive, Refused, Workspace, heading

MAX_DISTANCE = 0.40  # m: the farthest the hand is moved to a start (``~max_reposition``)
STEP = 0.02          # m between candidate starts along a direction
MARGIN = 0.015       # m: how far inside the workspace a start's primitive keeps
SPEED = 0.12         # m/s: the move's peak speed (the scripted demonstrator's approach's)
MIN_MOVE_TIME = 1.0  # s
BATCHES = (24, 72, 216)  # starts followed on the kinematic model at once, nearest first (the rest: not tried)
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
        if any(step):
            wanted.append(np.array(step) / np.linalg.norm(step))
    return np.array(wanted)


def candidate_starts(position: np.ndarray, displacement: np.ndarray, max_distance: float,
                     step: float = STEP) -> Tuple[np.ndarray, np.ndarray]:
    """Candidate starts (m, 3) and their distances from ``position`` (m,), nearest first."""
    units = directions(position, displacement)
    distances = np.arange(1, int(math.floor(max_distance / step + 1e-9)) + 1) * step
    if not len(distances):
        return np.zeros((0, 3)), np.zeros(0)
    offsets = (distances[:, None, None] * units[None, :, :]).reshape(-1, 3)
    return position + offsets, np.repeat(distances, len(units))


def turn_at(primitive: Primitive, starts: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """The turn ``primitive.plan_from`` gives the primitive from each of ``starts`` (m,), the hand at ``rotation``:
    the change of heading, or of the position's azimuth when the hand points up or down."""
    before, now = heading(primitive.start_position, primitive.start_rotation), heading(starts[0], rotation)
    if before is None or now is None:
        before = math.atan2(primitive.start_position[1], primitive.start_position[0])
        now = np.arctan2(starts[:, 1], starts[:, 0])
    return np.broadcast_to((np.asarray(now) - before + math.pi) % (2 * math.pi) - math.pi, (len(starts),)).copy()


def _turned(vectors: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """``vectors`` (n, 3) turned about the vertical by each of ``turns`` (m,): (m, n, 3)."""
    c, s = np.cos(turns)[:, None], np.sin(turns)[:, None]
    x, y = vectors[None, :, 0], vectors[None, :, 1]
    return np.stack([c * x - s * y, s * x + c * y, np.repeat(vectors[None, :, 2], len(turns), 0)], axis=-1)


def shifted(plan: Plan, position: np.ndarray, start: np.ndarray, turn: float) -> Plan:
    """``plan`` (from ``position``) as it would be from ``start``, its path turned by ``turn`` more."""
    turning = rot_z(turn)
    return Plan(plan.label, plan.source, plan.times, start + (plan.positions - position) @ turning.T,
                plan.velocities @ turning.T, plan.quaternions, plan.angular_velocities, plan.fingers,
                list(plan.finger_moves), plan.scale, plan.speed, list(plan.notes), primitive=plan.primitive)


def move_duration(distance: float, linear_limit: float) -> float:
    """How long the move to a start ``distance`` (m) away takes (s): peak speed 1.875 times the mean."""
    return max(MIN_MOVE_TIME, 1.875 * distance / min(SPEED, 0.9 * linear_limit))


def _minimum_jerk(tau: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """The share of the way at ``tau`` (0..1 of the duration), and its rate (per duration)."""
    return 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5, 30 * tau ** 2 - 60 * tau ** 3 + 30 * tau ** 4


def move_plan(position: np.ndarray, target: np.ndarray, rotation: np.ndarray, fingers: np.ndarray,
              label: str, linear_limit: float) -> Plan:
    """A straight move of the tool from ``position`` to ``target`` at a minimum-jerk pace, the orientation
    and the fingers kept (``move_duration`` long, at least ``MIN_MOVE_TIME``)."""
    from ..arm import kinematics as kin
    offset = np.asarray(target, float) - np.asarray(position, float)
    duration = move_duration(float(np.linalg.norm(offset)), linear_limit)
    n = int(math.ceil(duration / DT)) + 1
    times = np.arange(n) * DT
    share, rate = _minimum_jerk(np.clip(times / duration, 0.0, 1.0))
    quaternion = kin.matrix_to_quaternion(rotation)
    return Plan(label, 'the move to a start from which it fits', times, position + share[:, None] * offset,
                (rate / duration)[:, None] * offset, np.repeat(quaternion[None, :], n, 0), np.zeros((n, 3)),
                np.repeat(np.asarray(fingers, float)[None, :2], n, 0), [])


def _move_workspace(workspace: Workspace, position: np.ndarray) -> Workspace:
    """The workspace the move must keep to: the arm's own, widened to where the hand already is."""
    return Workspace(max(workspace.reach, float(np.linalg.norm(position - SHOULDER))),
                     min(workspace.floor, float(position[2])),
                     min(workspace.min_radius, float(math.hypot(position[0], position[1]))))


class Candidates:
    """The starts of one primitive that keep inside the workspace, with what the model needs to follow them."""

    def __init__(self, base: Plan, position, rotation, starts, turns, linear_limit):
        self.base, self.position, self.rotation = base, position, rotation
        self.starts, self.turns = starts, turns
        dt = 1.0 / model.RATE
        times = np.arange(0.0, base.duration + dt, dt)
        positions, self.velocities, self.rotations, self.omegas = base.sample(times)
        self.relative = positions - position
        self.offsets = starts - position
        self.durations = np.array([move_duration(float(d), linear_limit)
                                   for d in np.linalg.norm(self.offsets, axis=1)])
        # the steps of each move as ``primitive.kinematic_check`` would follow its plan
        self.move_steps = np.array([len(np.arange(0.0, math.ceil(d / DT) * DT + dt, dt)) for d in self.durations])
        c, s = np.cos(turns), np.sin(turns)
        self.turnings = np.zeros((len(turns), 3, 3))
        self.turnings[:, 0, 0], self.turnings[:, 0, 1], self.turnings[:, 1, 0], self.turnings[:, 1, 1] = c, -s, s, c
        self.turnings[:, 2, 2] = 1.0

    def steps(self, rows: np.ndarray) -> int:
        return int(np.max(self.move_steps[rows])) + len(self.relative)

    def reference(self, chosen: np.ndarray):
        """``model.Reference`` of the rows ``chosen``: each row's move, then its primitive from its start."""
        dt = 1.0 / model.RATE

        def at(step, rows):
            rows = chosen[rows]
            moving = (step < self.move_steps[rows])[:, None]
            share, rate = _minimum_jerk(np.clip(step * dt / self.durations[rows], 0.0, 1.0))
            later = step - self.move_steps[rows]
            k = np.clip(later, 0, len(self.relative) - 1)
            turning = self.turnings[rows]
            positions = np.where(moving, self.position + share[:, None] * self.offsets[rows],
                                 self.starts[rows] + np.einsum('rij,rj->ri', turning, self.relative[k]))
            velocities = np.where(moving, (rate / self.durations[rows])[:, None] * self.offsets[rows],
                                  np.einsum('rij,rj->ri', turning, self.velocities[k]))
            rotations = np.where(moving[:, :, None], self.rotation[None], self.rotations[k])
            omegas = np.where(moving, 0.0, self.omegas[k])
            return positions, velocities, rotations, omegas, later < len(self.relative)
        return at


def find_start(primitives: Sequence[Primitive], position: np.ndarray, rotation: np.ndarray,
               fingers: np.ndarray, joints, workspace: Workspace, planner: Planner, linear_limit: float,
               max_distance: float = MAX_DISTANCE, why: str = '') -> Plan:
    """The plan of one of ``primitives`` (the nearest ``DEMONSTRATIONS``) from the nearest start that fits,
    its move there in ``reposition``.

    ``planner(primitive)`` plans a primitive whole from ``position`` (the
    candidates are that plan moved); ``joints`` None skips the kinematic model (workspace
    only); ``why`` says why it does not fit from here (for the note:
    "from where it was, ..."). Refused when no start within ``max_distance`` fits.
    """
    if max_distance < STEP or not primitives:
        raise Refused('repositioning is off')
    search, moving = workspace.shrunk(MARGIN), _move_workspace(workspace, position)
    groups: List[Candidates] = []
    ranked: List[Tuple[float, float, int, int]] = []  # distance, -clearance, group, row
    for primitive in primitives[:DEMONSTRATIONS]:
        base = planner(primitive)
        starts, distances = candidate_starts(position, base.positions[-1] - position, max_distance)
        turns = turn_at(primitive, starts, rotation) - turn_at(primitive, position[None], rotation)[0]
        relative = np.concatenate([base.positions[::SUBSAMPLE], base.positions[-1:]]) - position
        clearance = search.clearance(starts[:, None, :] + _turned(relative, turns))
        way = np.linspace(0.0, 1.0, 11)[None, :, None] * (starts - position)[:, None, :] + position
        inside = np.flatnonzero((clearance >= 0.0) & (moving.clearance(way) >= 0.0))
        if len(inside):
            groups.append(Candidates(base, position, rotation, starts[inside], turns[inside], linear_limit))
            ranked.extend((round(float(distances[k]), 6), -float(clearance[k]), len(groups) - 1, row)
                          for row, k in enumerate(inside))
    if not ranked:
        raise Refused(f'no start within {max_distance:.2f} m keeps it {MARGIN * 100:.1f} cm inside the workspace')
    ranked.sort()
    problem = ''
    first = 0
    for size in (BATCHES if joints is not None else (1,)):
        batch = ranked[first:first + size]
        first += size
        if not batch:
            break
        passed = set()
        for index, group in enumerate(groups):
            rows = np.array([row for _, _, g, row in batch if g == index], dtype=int)
            if not len(rows):
                continue
            if joints is None:
                passed.update((index, row) for row in rows)
                continue
            failed_at, worst, _ = model.follow(group.reference(rows), np.repeat(np.asarray(joints, float)[None, :6],
                                                                                 len(rows), 0), group.steps(rows))
            passed.update((index, row) for row, fail in zip(rows, failed_at) if fail < 0)
            if (failed_at >= 0).any():
                bad = int(np.argmax(failed_at >= 0))
                problem = problem or model.problem(float(worst[bad]), failed_at[bad] / model.RATE)
        for distance, _, index, row in batch:
            if (index, row) in passed:
                group = groups[index]
                plan = shifted(group.base, position, group.starts[row], float(group.turns[row]))
                plan.reposition = move_plan(position, group.starts[row], rotation, fingers, plan.label,
                                            linear_limit)
                reason = f' ({why})' if why else ''
                plan.notes.insert(0, f'repositioned first: the hand moved {100 * distance:.0f} cm to a start '
                                     f'from which it fits{reason}')
                return plan
    tried = min(first, len(ranked))
    raise Refused(f'no start within {max_distance:.2f} m fits: of the nearest {tried}, the joints could follow '
                  f'none ({problem})')
