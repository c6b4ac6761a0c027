"""What an exported episode must hold, worked out from its source one frame at a time.

A second, plain reading of docs/recording.md's export_dataset section, kept
apart from ``lfd_actions.export`` (loops, rotation matrices where the
exporter uses quaternions), so that a round trip compares the exporter with
the rules, not with itself.
"""
import bisect

import numpy as np

from lfd_actions.rotations import quaternion_to_matrix, rotation_vector
from lfd_actions.classify.features import stale_first_sample

POSITION_COLUMNS = [1 + 3 * j for j in range(8)]


def frame_samples(times, fps, start=None):
    """The sample each frame holds: frame k at start + k / fps holds the newest sample at or before it."""
    if start is None:
        start = times[0]
    times = list(times)
    held = []
    k = 0
    while start + k / fps <= times[-1] + 1e-6 / fps:
        held.append(bisect.bisect_right(times, start + k / fps + 1e-9) - 1)
        k += 1
    return held


def first_time(samples):
    times = samples[:, 0]
    return times[1] if stale_first_sample(times, samples[:, 25:28]) else times[0]


def state_of(sample):
    return np.concatenate([sample[POSITION_COLUMNS], sample[25:32]])


def difference_action(samples, j):
    """The ``state`` action of sample j: the tool's velocity to sample j + 1 and its fingers."""
    action = np.zeros(8)
    if j + 1 >= len(samples):
        action[6:] = samples[j][POSITION_COLUMNS][6:]
        return action
    now, after = samples[j], samples[j + 1]
    step = max(after[0] - now[0], 1e-3)
    action[:3] = (after[25:28] - now[25:28]) / step
    turn = quaternion_to_matrix(after[28:32]) @ quaternion_to_matrix(now[28:32]).T
    action[3:6] = rotation_vector(turn) / step
    action[6:] = after[POSITION_COLUMNS][6:]
    return action


def command_action(t, fingers, twist_times, twists, hold, finger_times, goals):
    """The ``commands`` action at time t: the last twist if not older than ``hold``, the last finger goal."""
    action = np.zeros(8)
    before = [i for i in range(len(twist_times)) if twist_times[i] <= t + 1e-9]
    if before and t - twist_times[before[-1]] <= hold + 1e-9:
        action[:6] = twists[before[-1]]
    action[6:] = fingers
    goals_before = [i for i in range(len(finger_times)) if finger_times[i] <= t + 1e-9]
    if goals_before:
        action[6:] = goals[goals_before[-1]]
    return action


def expected_episode(samples, fps, start=None):
    """sample_index, state and ``state`` action of each frame of the demonstration ``samples`` (n, 32)."""
    samples = np.asarray(samples, dtype=np.float64)
    held = frame_samples(samples[:, 0], fps, first_time(samples) if start is None else start)
    return (np.array(held), np.array([state_of(samples[j]) for j in held]),
            np.array([difference_action(samples, j) for j in held]))
