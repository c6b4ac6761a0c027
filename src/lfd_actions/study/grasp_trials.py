"""Pick, lift, carry and place: does the simulated hand hold a block at full speed, and let go?

A trial is drawn from a seed (``draw_trial``): a block of 4 to 6 cm, turned
a little, somewhere on the table, and a place to put it. ``run_grasp_trial``
then drives the simulated arm with twists at the pad's 40 Hz, as a skilled
operator would: over the block with the hand pointing down and its fingers
across two faces, open, down, close; then, at full speed (0.2 m/s), a lift,
a push and a sweep (an arc about the base, the hand turning with it); over
the place, down until the block almost touches the table, open, and away.

The block *held* when it stayed in the hand through the carry without
slipping more than ``MAX_SLIP``; it was *placed* when, after the hand opened
and left, it rested upright on the table within ``PLACE_TOLERANCE`` of the
place. ``test/integration/test_grasp_carry.py`` runs a few trials and
``benchmarks/bench_grasp.py`` all twenty.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from ..arm.scene import Scene
from ..drivers import JACO
from ..rotations import quaternion_to_matrix
from .motion import GRASP_HEIGHT, SAFE_HEIGHT, down_orientation, grasp_yaw, heading, reached, twist_towards

COMMAND_PERIOD = 0.025  # s, the pad's 40 Hz
FULL_SPEED = 0.2  # m/s, the arm's Cartesian limit
MAX_SLIP = 0.01  # m the block may move in the hand during the carry
PLACE_TOLERANCE = 0.02  # m from the place
LIFT, PUSH, SWEEP = 0.18, 0.12, 0.8  # m up, m level, rad about the base: the carry
OPEN, CLOSED = JACO.open_angle, JACO.closed_angle


@dataclass(frozen=True)
class GraspTrial:
    seed: int
    size: float  # m, the block's edge
    start: Tuple[float, float]  # m, where the block stands
    turn: float  # rad, its heading
    place: Tuple[float, float]  # m, where to put it


@dataclass
class GraspOutcome:
    trial: GraspTrial
    grasped: bool = False
    held: bool = False
    placed: bool = False
    slip: float = 0.0  # m, most the block moved in the hand while carried
    miss: float = math.inf  # m, from the place after letting go
    notes: List[str] = field(default_factory=list)
    sim_seconds: float = 0.0

    @property
    def success(self) -> bool:
        return self.grasped and self.held and self.placed


def draw_trial(seed: int) -> GraspTrial:
    """A block's size, position and turn, and a place at least 15 cm away, from ``seed``.

    Both within the down-pointing hand's reach: 0.32 to 0.45 m from the
    base, up to 0.6 rad either side of straight ahead.
    """
    rng = np.random.default_rng(seed)
    size = float(rng.uniform(0.04, 0.06))

    def spot() -> Tuple[float, float]:
        radius, azimuth = rng.uniform(0.32, 0.45), rng.uniform(-0.6, 0.6)
        return float(radius * math.cos(azimuth)), float(radius * math.sin(azimuth))

    start = spot()
    place = spot()
    while math.dist(start, place) < 0.15:
        place = spot()
    return GraspTrial(seed, size, start, float(rng.uniform(-0.6, 0.6)), place)


class _Hand:
    """Twists to the simulation at 40 Hz, towards poses or along a path."""

    def __init__(self, sim):
        self.sim = sim
        self.steps = max(1, int(round(COMMAND_PERIOD / sim.time_step)))

    def pose(self):
        state = self.sim.state
        return state.tool_position.copy(), quaternion_to_matrix(state.tool_orientation)

    def send(self, linear, angular) -> None:
        self.sim.command_twist(linear, angular)
        self.sim.step(self.steps)

    def go(self, position, rotation, speed: float = FULL_SPEED, timeout: float = 20.0, watch=None) -> bool:
        deadline = self.sim.time + timeout
        while self.sim.time < deadline:
            here, turned = self.pose()
            if reached(here, turned, position, rotation):
                self.sim.stop()
                return True
            self.send(*twist_towards(here, turned, position, rotation, max_linear=speed, min_linear=0.01))
            if watch:
                watch()
        self.sim.stop()
        return False

    def fingers(self, angle: float, until, timeout: float = 3.0) -> bool:
        self.sim.command_fingers([angle, angle])
        deadline = self.sim.time + timeout
        while self.sim.time < deadline:
            self.sim.step(self.steps)
            if until():
                return True
        return False


def run_grasp_trial(sim, trial: GraspTrial) -> GraspOutcome:
    """Perform ``trial`` on ``sim`` (a MicoSimulation whose scene has one block); the outcome."""
    outcome = GraspOutcome(trial)
    hand = _Hand(sim)
    half = trial.size / 2
    sim.place_object('block_1', (trial.start[0], trial.start[1], sim.scene.table_height + half),
                     (0.0, 0.0, math.sin(trial.turn / 2), math.cos(trial.turn / 2)))
    sim.run(0.2)
    block = sim.object_states()['block_1']
    over = np.array([block.position[0], block.position[1], SAFE_HEIGHT])
    down = down_orientation(grasp_yaw(hand.pose()[1], heading(block.orientation)))
    if not hand.go(over, down, timeout=30.0):
        outcome.notes.append('could not reach over the block')
    hand.fingers(OPEN, lambda: abs(sim.state.finger_angles - OPEN).max() < 0.01)
    grasp_at = over.copy()
    grasp_at[2] = sim.scene.table_height + GRASP_HEIGHT
    hand.go(grasp_at, down)
    outcome.grasped = hand.fingers(CLOSED, _gripping(sim))
    if not outcome.grasped:
        outcome.notes.append(f'not grasped (fingers at {np.round(sim.state.finger_angles, 3).tolist()})')
        outcome.sim_seconds = sim.time
        return outcome

    def in_hand():
        position, rotation = hand.pose()
        return rotation.T @ (sim.object_pose('block_1')[0] - position)

    grip = in_hand()

    def watch():
        outcome.slip = max(outcome.slip, float(np.linalg.norm(in_hand() - grip)))

    lifted = hand.pose()[0] + np.array([0.0, 0.0, LIFT])
    hand.go(lifted, down, watch=watch)
    inward = -lifted[:2] / np.linalg.norm(lifted[:2])
    for _ in range(int(PUSH / FULL_SPEED / COMMAND_PERIOD)):  # push: level, towards the base
        hand.send((FULL_SPEED * inward[0], FULL_SPEED * inward[1], 0.0), (0.0, 0.0, 0.0))
        watch()
    _sweep(hand, watch, SWEEP)
    outcome.held = outcome.slip <= MAX_SLIP
    if not outcome.held:
        outcome.notes.append(f'slipped {outcome.slip * 1000:.0f} mm in the hand')
    _put_down(sim, hand, trial, down)
    resting = sim.object_states()['block_1']
    outcome.miss = float(math.dist(resting.position[:2], trial.place))
    on_table = abs(resting.position[2] - sim.scene.table_height - half) < 0.005
    outcome.placed = (not resting.held and on_table and resting.tilt < 0.1
                      and outcome.miss <= PLACE_TOLERANCE)
    if not outcome.placed:
        outcome.notes.append(f'not placed: {outcome.miss * 1000:.0f} mm from the place, '
                             f'{resting.position[2]:.3f} m high, held {resting.held}')
    outcome.sim_seconds = sim.time
    return outcome


def _gripping(sim):
    """When the fingers have closed on the block: held (with the grasp constraint) or stopped short."""
    last = {'angles': sim.state.finger_angles.copy(), 'since': sim.time}

    def gripping() -> bool:
        if sim.grasp_constraint:
            return sim.held_object == 'block_1'
        angles = sim.state.finger_angles
        if np.abs(angles - last['angles']).max() > 1e-3:
            last['angles'], last['since'] = angles.copy(), sim.time
        return sim.time - last['since'] > 0.3 and bool(np.all(angles < CLOSED - 0.1))
    return gripping


def _sweep(hand: _Hand, watch, angle: float) -> None:
    """An arc about the base at full speed, towards the middle, the hand turning with it."""
    position, _ = hand.pose()
    radius = float(np.hypot(position[0], position[1]))
    azimuth = math.atan2(position[1], position[0])
    direction = -1.0 if azimuth > 0 else 1.0
    rate = FULL_SPEED / radius
    for _ in range(int(angle / rate / COMMAND_PERIOD)):
        position, _ = hand.pose()
        azimuth = math.atan2(position[1], position[0])
        tangent = direction * np.array([-math.sin(azimuth), math.cos(azimuth), 0.0])
        hand.send(FULL_SPEED * tangent, (0.0, 0.0, direction * rate))
        watch()


def _put_down(sim, hand: _Hand, trial: GraspTrial, down: np.ndarray) -> None:
    """Over the place, lower the block to 5 mm above the table, open, and go up again."""
    position, rotation = hand.pose()
    block = sim.object_pose('block_1')[0]
    offset = block - position  # carry the block, not the hand, to the place
    over = np.array([trial.place[0] - offset[0], trial.place[1] - offset[1], SAFE_HEIGHT])
    hand.go(over, rotation)
    drop = sim.object_pose('block_1')[0][2] - (sim.scene.table_height + trial.size / 2 + 0.005)
    hand.go(over - np.array([0.0, 0.0, drop]), rotation, speed=0.1)
    hand.fingers(OPEN, lambda: sim.held_object is None and abs(sim.state.finger_angles - OPEN).max() < 0.02)
    hand.go(over, rotation)
    sim.run(1.0)


def grasp_scene(trial: GraspTrial) -> Scene:
    """The scene of a trial: the block (moved into place by the trial), nothing else."""
    return Scene(blocks=(trial.start,), block_size=trial.size, bowl=())
