"""Features: stale first samples, wrapped joints, relative coordinates."""
import numpy as np
import pytest

from helpers import random_demonstration
from lfd_actions.classify.features import (
    ARM_ANGLES, FINGER_ANGLES, ORIENTATION, POSITION, VELOCITIES, FeatureOptions,
    demonstration_features, features_from_samples, quaternion_multiply, stale_first_sample)


def test_a_first_sample_seconds_older_than_the_rest_is_stale():
    times = 100.0 + np.arange(10) * 0.025
    assert not stale_first_sample(times)
    times[0] -= 7.0
    assert stale_first_sample(times)


def test_a_first_pose_the_arm_could_not_have_left_in_time_is_stale():
    times = 100.0 + np.arange(10) * 0.025
    positions = np.zeros((10, 3))
    positions[1:, 2] = np.arange(9) * 0.003  # 0.12 m/s, an honest motion
    assert not stale_first_sample(times, positions)
    positions[0] = [0.4, 0.0, 0.0]  # 0.4 m in 25 ms: 16 m/s
    assert stale_first_sample(times, positions)


def test_a_slightly_late_first_sample_is_kept():
    times = 100.0 + np.arange(10) * 0.025
    times[0] -= 0.03
    assert not stale_first_sample(times)


def test_stale_first_sample_is_dropped_and_start_is_the_second():
    demo = random_demonstration(np.random.default_rng(0), n=10)
    demo.samples[0, 0] -= 20.0
    demo.samples[0, 25:28] += 0.5  # the arm was elsewhere before recording
    features = demonstration_features(demo)
    assert features.shape[0] == 9
    assert np.allclose(features[0, POSITION], 0.0)
    assert demonstration_features(demo, FeatureOptions(drop_stale_first=False)).shape[0] == 10


def test_positions_and_arm_angles_are_relative_to_the_start():
    demo = random_demonstration(np.random.default_rng(1), n=6)
    features = demonstration_features(demo)
    assert np.allclose(features[:, POSITION], demo.tool_positions - demo.tool_positions[0])
    assert np.allclose(features[0, ARM_ANGLES], 0.0)
    # the start orientation becomes the identity rotation
    assert np.allclose(np.abs(features[0, ORIENTATION]), [0, 0, 0, 1])
    absolute = demonstration_features(demo, FeatureOptions(relative_to_start=False))
    assert np.allclose(absolute[:, POSITION], demo.tool_positions)


def test_fingers_and_velocities_stay_absolute():
    demo = random_demonstration(np.random.default_rng(2), n=6)
    features = demonstration_features(demo)
    assert np.allclose(features[:, FINGER_ANGLES], demo.joint_positions[:, 6:])
    assert np.allclose(features[:, VELOCITIES], demo.joint_velocities)


def test_joint_wraps_inside_a_demonstration_are_unwrapped():
    demo = random_demonstration(np.random.default_rng(3), n=8)
    angles = np.linspace(3.0, 3.4, 8)
    wrapped = (angles + np.pi) % (2 * np.pi) - np.pi  # jumps from +pi to -pi
    demo.samples[:, 1] = wrapped
    features = demonstration_features(demo)
    assert np.allclose(features[:, 0], angles - angles[0])


def test_relative_orientation_is_the_same_for_a_rotated_start():
    rng = np.random.default_rng(4)
    demo = random_demonstration(rng, n=5)
    turn = np.array([0.0, 0.0, np.sin(0.4), np.cos(0.4)])
    turned = random_demonstration(rng, n=5)
    turned.samples[:] = demo.samples
    turned.samples[:, 28:32] = quaternion_multiply(turn, demo.tool_orientations)
    a = demonstration_features(demo)[:, ORIENTATION]
    b = demonstration_features(turned)[:, ORIENTATION]
    assert np.allclose(np.abs(np.sum(a * b, axis=1)), 1.0)


def test_empty_samples_give_empty_features():
    assert features_from_samples(np.zeros((0, 32))).shape == (0, 23)


@pytest.mark.parametrize('n', [1, 2])
def test_too_short_to_judge_staleness_is_kept(n):
    demo = random_demonstration(np.random.default_rng(5), n=n)
    assert demonstration_features(demo).shape[0] == n
