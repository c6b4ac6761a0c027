"""A step's demonstrated path, re-timed to move along it as fast as the arm's limits let it (pure numpy).

A person at the pad slows down long before a waypoint and creeps up to
it; the scripted operator does the same (its speed falls with the
distance left). A program step follows the demonstrated *path*, but at
the pace the teleop's own limits allow (``retime``): it speeds up at
``ACCELERATION`` to ``SPEED`` (``TURN_SPEED`` for turns) and slows down the
same way, to rest at the end, with a margin under the limits that
``perform`` holds plans to (0.2 m/s, 0.6 rad/s) so that a primitive learned
from it is not slowed down again. Dwells (the hand at rest mid-way) take
no time. ``step_path`` samples the result at ``PATH_RATE`` for the
program file.
"""
from __future__ import annotations

import numpy as np

from ..rotations import normalise_quaternions, unwrap_quaternions

SPEED = 0.19  # m/s: 0.95 of perform's (and the MICO's) 0.2 m/s
TURN_SPEED = 0.45  # rad/s: 0.75 of perform's 0.6 rad/s (the feedback on a turn's lag needs the rest)
ACCELERATION = 1.0  # m/s^2 (the teleop lets a person accelerate at 1.5)
PATH_RATE = 10.0  # Hz of a step's path in the program file
MIN_DURATION = 0.3  # s


def retime(positions: np.ndarray, quaternions: np.ndarray, speed: float = SPEED, turn_speed: float = TURN_SPEED,
           acceleration: float = ACCELERATION) -> np.ndarray:
    """Times (s from 0) at which to pass the path's points: at most ``speed`` and ``turn_speed``,
    speeding up and slowing down at ``acceleration`` (its share of ``speed``), from rest to rest."""
    positions = np.asarray(positions, float)
    quaternions = unwrap_quaternions(quaternions)
    travel = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    dots = np.clip(np.abs(np.sum(quaternions[1:] * quaternions[:-1], axis=1)), 0.0, 1.0)
    turn = 2.0 * np.arccos(dots)
    # each piece's length in seconds at full speed; the pace r (0..1 of full speed) changes by at
    # most ``rate`` per second: d(r^2)/dx <= 2 rate along x
    lengths = np.maximum(travel / speed, turn / turn_speed)
    rate = acceleration / speed
    pace = np.ones(len(positions))
    pace[0] = pace[-1] = 0.0
    for k in range(1, len(pace)):
        pace[k] = min(pace[k], np.sqrt(pace[k - 1] ** 2 + 2 * rate * lengths[k - 1]))
    for k in range(len(pace) - 2, -1, -1):
        pace[k] = min(pace[k], np.sqrt(pace[k + 1] ** 2 + 2 * rate * lengths[k]))
    mean = (pace[1:] + pace[:-1]) / 2
    steps = np.where(lengths > 0, lengths / np.maximum(mean, 1e-9), 0.0)
    return np.concatenate([[0.0], np.cumsum(steps)])


def step_path(positions: np.ndarray, quaternions: np.ndarray) -> np.ndarray:
    """The path re-timed (``retime``) and sampled at ``PATH_RATE``: rows t, x, y, z, qx, qy, qz, qw."""
    quaternions = unwrap_quaternions(quaternions)
    times = retime(positions, quaternions)
    positions = np.asarray(positions, float)
    duration = max(float(times[-1]), MIN_DURATION)
    if times[-1] < duration:  # too short to learn from: the same path, slower
        times = times * (duration / times[-1]) if times[-1] > 0 else np.linspace(0.0, duration, len(times))
    count = max(4, int(np.ceil(duration * PATH_RATE)) + 1)
    grid = np.linspace(0.0, duration, count)
    if len(times) < 2:
        times, positions, quaternions = np.array([0.0, duration]), np.repeat(positions, 2, 0), \
            np.repeat(quaternions, 2, 0)
    columns = [np.interp(grid, times, values) for values in np.column_stack([positions, quaternions]).T]
    path = np.column_stack([grid] + columns)
    path[:, 4:] = normalise_quaternions(path[:, 4:])
    return path
