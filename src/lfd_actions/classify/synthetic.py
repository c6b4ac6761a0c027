"""A synthetic generator of the four primitives, for the unit tests.

It made the embedded default dataset until the simulator's scripted
demonstrator (``lfd_actions.arm.demonstrator``) replaced it. The tool moves
along a minimum-jerk profile (as a person easing a joystick in and out
does), between rests, at 40 Hz; the joints follow the tool through a fixed
linear map (not real kinematics), so joint angles and velocities look
plausible but are not those of a MICO.

* lift: the closed hand rises 0.15-0.40 m;
* push: the hand moves forward, away from the base along where the arm
  points (slightly sideways), 0.15-0.30 m, low;
* sweep: the hand moves sideways (+y or -y) 0.45-0.90 m, across the front
  of the base from the side it starts on (as in the real recordings);
* grasp: the fingers open and close again; the arm stays still.

Write such a dataset with
``python -m lfd_actions.classify.synthetic --seed 2016 --per-label 10 -o synthetic.csv``.
"""
from __future__ import annotations

import argparse
from typing import List, Optional

import numpy as np

from ..dataset import Demonstration, write_dataset
from ..rotations import quaternion_multiply

PRIMITIVES = ('lift', 'push', 'sweep', 'grasp')
RATE = 40.0
FINGERS_CLOSED = 7200 * 0.7 / 5000  # rad, the 2016 driver's conversion of raw counts
FINGERS_OPEN = 100 * 0.7 / 5000

# A start pose like the real recordings' (joint angles in rad, tool in m).
START_JOINTS = np.array([-1.42, -1.43, 0.57, -0.74, 1.83, 2.76])
START_TOOL = np.array([0.26, -0.25, 0.45])
START_ORIENTATION = np.array([0.614, 0.339, 0.388, 0.598])
# Joint change per metre of tool travel (rad/m): a fixed stand-in for the
# inverse kinematics, so that each direction of travel moves the joints in
# its own way.
JOINTS_PER_METRE = np.array([
    [1.6, 2.9, -0.3],
    [0.9, -0.2, 1.9],
    [-1.1, 0.3, -2.2],
    [0.4, 1.0, 0.6],
    [-0.5, 0.6, 0.8],
    [0.3, -0.9, 0.4],
])


def minimum_jerk(n: int) -> np.ndarray:
    """Fraction of the way travelled at n evenly spaced instants, 0 to 1."""
    s = np.linspace(0.0, 1.0, n)
    return 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5


def _small_rotation(rng: np.random.Generator, scale: float) -> np.ndarray:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.normal(scale=scale)
    return np.concatenate([axis * np.sin(angle / 2), [np.cos(angle / 2)]])


def make_demonstration(label: str, rng: np.random.Generator, start_time: float = 1.5e9) -> Demonstration:
    """One randomised demonstration of a primitive."""
    if label not in PRIMITIVES:
        raise ValueError(f'label must be one of {PRIMITIVES}, got {label!r}')
    speed = rng.uniform(0.06, 0.12)  # m/s, mean tool speed while moving
    start_tool = START_TOOL + rng.normal(scale=[0.05, 0.05, 0.04])
    if label == 'lift':
        travel = np.array([rng.normal(0, 0.01), rng.normal(0, 0.01), rng.uniform(0.15, 0.40)])
    elif label == 'push':
        outward = start_tool[:2] / np.linalg.norm(start_tool[:2])
        sideways = np.array([-outward[1], outward[0]])
        travel = np.concatenate([rng.uniform(0.15, 0.30) * outward
                                 + rng.uniform(-0.08, 0.08) * sideways, [-rng.uniform(0.0, 0.03)]])
    elif label == 'sweep':
        side = rng.choice([-1, 1])
        start_tool[1] = -side * abs(start_tool[1])  # from the other side, across the front
        travel = np.array([rng.normal(0, 0.04), side * rng.uniform(0.45, 0.9), rng.normal(0, 0.01)])
    else:
        travel = np.zeros(3)
    moving = max(int(RATE * np.linalg.norm(travel) / speed), 1) if label != 'grasp' \
        else int(RATE * rng.uniform(2.5, 4.5))
    rest_before = int(RATE * rng.uniform(0.3, 1.0))
    rest_after = int(RATE * rng.uniform(0.3, 1.0))
    progress = np.concatenate([np.zeros(rest_before), minimum_jerk(moving), np.ones(rest_after)])
    n = progress.shape[0]

    tool = start_tool + progress[:, None] * travel + rng.normal(scale=0.0005, size=(n, 3))
    orientation = quaternion_multiply(START_ORIENTATION / np.linalg.norm(START_ORIENTATION),
                                      _small_rotation(rng, 0.05))
    wobble = np.array([quaternion_multiply(orientation, _small_rotation(rng, 0.003)) for _ in range(n)])

    start_joints = START_JOINTS + rng.normal(scale=0.15, size=6)
    arm = start_joints + (tool - start_tool) @ JOINTS_PER_METRE.T
    if label == 'grasp':
        # open, hold, close: each a third of the movement
        third = max(moving // 3, 1)
        closure = np.concatenate([1 - minimum_jerk(third), np.zeros(moving - 2 * third), minimum_jerk(third)])
        closure = np.concatenate([np.ones(rest_before), closure, np.ones(rest_after)])
    else:
        closure = np.ones(n)
    fingers = FINGERS_OPEN + (FINGERS_CLOSED - FINGERS_OPEN) * closure
    joints = np.concatenate([arm, fingers[:, None], fingers[:, None]], axis=1)
    times = start_time + np.arange(n) / RATE + rng.normal(scale=0.002, size=n)
    times.sort()
    velocities = np.gradient(joints, times, axis=0)
    velocities[:, 6:] = 0.0  # the real driver reports no finger velocity
    # Six decimals, about the precision of the real recordings, keep the file small.
    return Demonstration.from_arrays(np.round(times, 6), np.round(joints, 6), np.round(velocities, 6),
                                     np.zeros_like(joints), np.round(tool, 6), np.round(wobble, 6),
                                     label=label, source='synthetic')


def make_dataset(per_label: int, seed: int) -> List[Demonstration]:
    """``per_label`` demonstrations of each primitive, interleaved, seeded."""
    rng = np.random.default_rng(seed)
    demos = []
    start = 1.5e9
    for _ in range(per_label):
        for label in PRIMITIVES:
            demo = make_demonstration(label, rng, start)
            demos.append(demo)
            start = demo.times[-1] + rng.uniform(3, 10)
    return demos


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description='Write a synthetic dataset of the four primitives.')
    parser.add_argument('-o', '--output', required=True, help='dataset file to write')
    parser.add_argument('--per-label', type=int, default=10, help='demonstrations per primitive')
    parser.add_argument('--seed', type=int, default=2016, help='random seed')
    arguments = parser.parse_args(argv)
    write_dataset(arguments.output, make_dataset(arguments.per_label, arguments.seed))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
