"""A demonstrated path re-timed: as fast as the limits allow, from rest to rest, its dwells gone."""
import math

import numpy as np
import pytest

from lfd_actions.task.paths import ACCELERATION, PATH_RATE, SPEED, TURN_SPEED, retime, step_path

DOWN = np.array([1.0, 0.0, 0.0, 0.0])


def line(length, count=200):
    positions = np.column_stack([np.linspace(0.3, 0.3 + length, count), np.zeros(count), np.full(count, 0.2)])
    return positions, np.tile(DOWN, (count, 1))


def turning(angle, count=200):
    angles = np.linspace(0.0, angle, count)
    quaternions = np.column_stack([np.cos(angles / 2), np.sin(angles / 2), np.zeros(count), np.zeros(count)])
    return np.tile([0.3, 0.0, 0.2], (count, 1)), quaternions


def test_a_straight_path_speeds_up_cruises_at_the_speed_and_slows_to_rest():
    positions, quaternions = line(0.3)
    times = retime(positions, quaternions)
    speeds = np.linalg.norm(np.diff(positions, axis=0), axis=1) / np.diff(times)
    assert speeds.max() == pytest.approx(SPEED, rel=1e-6)
    assert speeds[0] < 0.2 * SPEED and speeds[-1] < 0.2 * SPEED  # the first and last 1.5 mm, from and to rest
    # the time of a trapezoid: length / speed plus the ramps' lost time, speed / acceleration
    assert times[-1] == pytest.approx(0.3 / SPEED + SPEED / ACCELERATION, rel=0.02)
    accelerations = np.diff(speeds) / np.diff(times)[1:]
    assert np.abs(accelerations[1:-1]).max() < 1.2 * ACCELERATION  # (the first and last: averages from rest)


def test_a_turn_is_held_to_the_turn_speed():
    positions, quaternions = turning(1.2)
    times = retime(positions, quaternions)
    assert times[-1] >= 1.2 / TURN_SPEED
    rates = 1.2 / (len(times) - 1) / np.diff(times)
    assert rates.max() == pytest.approx(TURN_SPEED, rel=1e-6)


def test_a_dwell_takes_no_time_and_the_sampled_path_keeps_its_ends():
    positions, quaternions = line(0.1, 50)
    positions = np.concatenate([positions[:25], np.repeat(positions[25:26], 40, 0), positions[25:]])
    quaternions = np.tile(DOWN, (len(positions), 1))
    dwelling = retime(positions, quaternions)
    assert dwelling[-1] == pytest.approx(retime(*line(0.1, 50))[-1], rel=0.01)
    path = step_path(positions, quaternions)
    assert path[0, 0] == 0.0 and np.all(np.diff(path[:, 0]) > 0)
    assert np.diff(path[:, 0]).max() <= 1.0 / PATH_RATE + 1e-9
    np.testing.assert_allclose(path[0, 1:4], positions[0])
    np.testing.assert_allclose(path[-1, 1:4], positions[-1])
    np.testing.assert_allclose(np.linalg.norm(path[:, 4:], axis=1), 1.0)


def test_a_path_without_motion_still_makes_a_short_path_to_learn_from():
    positions, quaternions = np.tile([0.3, 0.0, 0.2], (5, 1)), np.tile(DOWN, (5, 1))
    path = step_path(positions, quaternions)
    assert len(path) >= 4 and path[-1, 0] == pytest.approx(0.3)
    assert math.isclose(float(np.ptp(path[:, 1])), 0.0, abs_tol=1e-12)
