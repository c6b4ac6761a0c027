"""Features: stale first samples, wrapped joints, relative coordinates, the travel frame."""
import numpy as np
import pytest

from helpers import random_demonstration
from lfd_actions.classify.features import (
    ARM_ANGLES, FINGER_ANGLES, FINGER_OPENING, ORIENTATION, POSITION, TOOL_VELOCITY,
    TRAVEL_VELOCITY_SECONDS, VELOCITIES, FeatureOptions, demonstration_features,
    features_from_samples, mirror_features, stale_first_sample)
from lfd_actions.rotations import quaternion_multiply

JOINTS = FeatureOptions(representation='joints')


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
    features = demonstration_features(demo, JOINTS)
    assert np.allclose(features[:, POSITION], demo.tool_positions - demo.tool_positions[0])
    assert np.allclose(features[0, ARM_ANGLES], 0.0)
    # the start orientation becomes the identity rotation
    assert np.allclose(np.abs(features[0, ORIENTATION]), [0, 0, 0, 1])
    absolute = demonstration_features(demo, FeatureOptions(relative_to_start=False))
    assert np.allclose(absolute[:, POSITION], demo.tool_positions)


def test_fingers_and_velocities_stay_absolute():
    demo = random_demonstration(np.random.default_rng(2), n=6)
    features = demonstration_features(demo, JOINTS)
    assert np.allclose(features[:, FINGER_ANGLES], demo.joint_positions[:, 6:])
    assert np.allclose(features[:, VELOCITIES], demo.joint_velocities)


def test_joint_wraps_inside_a_demonstration_are_unwrapped():
    demo = random_demonstration(np.random.default_rng(3), n=8)
    angles = np.linspace(3.0, 3.4, 8)
    wrapped = (angles + np.pi) % (2 * np.pi) - np.pi  # jumps from +pi to -pi
    demo.samples[:, 1] = wrapped
    features = demonstration_features(demo, JOINTS)
    assert np.allclose(features[:, 0], angles - angles[0])


def test_relative_orientation_is_the_same_for_a_rotated_start():
    rng = np.random.default_rng(4)
    demo = random_demonstration(rng, n=5)
    turn = np.array([0.0, 0.0, np.sin(0.4), np.cos(0.4)])
    turned = random_demonstration(rng, n=5)
    turned.samples[:] = demo.samples
    turned.samples[:, 28:32] = quaternion_multiply(turn, demo.tool_orientations)
    a = demonstration_features(demo, JOINTS)[:, ORIENTATION]
    b = demonstration_features(turned, JOINTS)[:, ORIENTATION]
    assert np.allclose(np.abs(np.sum(a * b, axis=1)), 1.0)


def test_empty_samples_give_empty_features():
    assert features_from_samples(np.zeros((0, 32))).shape == (0, 23)


@pytest.mark.parametrize('n', [1, 2])
def test_too_short_to_judge_staleness_is_kept(n):
    demo = random_demonstration(np.random.default_rng(5), n=n)
    assert demonstration_features(demo).shape[0] == n


def test_an_unknown_representation_is_refused():
    with pytest.raises(ValueError, match='representation'):
        FeatureOptions(representation='pixels')
    assert FeatureOptions().kind == 'travel' and FeatureOptions().mirrorable
    assert FeatureOptions(relative_to_start=False).kind == 'absolute'
    assert not JOINTS.mirrorable


def z_turn(angle):
    return np.array([0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)])


def about_base(demo, angle):
    """The same motion made after the base turned by ``angle``."""
    moved = demo.samples.copy()
    c, s = np.cos(angle), np.sin(angle)
    moved[:, 25:28] = demo.samples[:, 25:28] @ np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
    moved[:, 28:32] = quaternion_multiply(z_turn(angle), demo.tool_orientations)
    moved[:, 1] += angle
    return type(demo)(moved, demo.label)


def test_travel_is_seen_from_the_start_frame():
    demo = random_demonstration(np.random.default_rng(6), n=8)
    demo.samples[:, 25:28] = [0.0, 0.3, 0.2]         # straight to the left of the base
    demo.samples[:, 25] += np.linspace(0, 0.1, 8)    # then forward along +x ...
    features = demonstration_features(demo)
    # ... which, seen from a start at azimuth +90 degrees, is to the right
    assert features[-1, POSITION] == pytest.approx([0.0, -0.1, 0.0], abs=1e-12)
    assert np.allclose(features[:, ARM_ANGLES], 0.0)
    assert np.allclose(features[:, 13:16], 0.0)
    velocity = 0.1 / 7 * 40.0 * TRAVEL_VELOCITY_SECONDS
    # (the clock, at 1.4e9 s, rounds each step of 0.025 s by about 1e-7 s)
    assert features[3, TOOL_VELOCITY] == pytest.approx([0.0, -velocity, 0.0], rel=1e-5, abs=1e-6)


@pytest.mark.parametrize('angle', [0.7, -2.0, 3.0])
def test_travel_features_are_the_same_wherever_about_the_base(angle):
    demo = random_demonstration(np.random.default_rng(7), n=12)
    assert demonstration_features(about_base(demo, angle)) == pytest.approx(
        demonstration_features(demo), abs=1e-9)


def test_travel_features_are_the_same_with_the_hand_turned():
    demo = random_demonstration(np.random.default_rng(8), n=12)
    turned = demo.samples.copy()
    turned[:, 28:32] = quaternion_multiply(demo.tool_orientations, np.array([0.0, 0.6, 0.0, 0.8]))
    assert demonstration_features(type(demo)(turned, 'lift')) == pytest.approx(
        demonstration_features(demo), abs=1e-9)


def test_the_gripper_counts_by_its_closing_and_opening_not_its_state():
    demo = random_demonstration(np.random.default_rng(9), n=9)
    open_hand, closed_hand = demo.samples.copy(), demo.samples.copy()
    open_hand[:, 19:25:3] = 0.0
    closed_hand[:, 19:25:3] = 1.0
    a = features_from_samples(open_hand)
    b = features_from_samples(closed_hand)
    assert np.allclose(a, b) and np.allclose(a[:, FINGER_ANGLES], 0.0)
    grasp = demo.samples.copy()
    grasp[:, 19:25:3] = np.array([1, 1, 0.5, 0, 0, 0.5, 1, 1, 1.0])[:, None]  # open, then close
    features = features_from_samples(grasp)
    assert features[:, FINGER_ANGLES][:, 0] == pytest.approx([0, 0, 0, 0, 0, 0.5, 1, 1, 1])
    assert features[:, FINGER_OPENING][:, 0] == pytest.approx([0, 0, 0.5, 1, 1, 0.5, 0, 0, 0])
    closing = grasp.copy()
    closing[:, 19:25:3] = np.array([0, 0, 0, 0, 0, 0.5, 1, 1, 1.0])[:, None]  # already open
    assert np.allclose(features_from_samples(closing)[:, FINGER_ANGLES], features[:, FINGER_ANGLES])


def test_mirrored_features_are_those_of_the_motion_reflected_left_for_right():
    demo = random_demonstration(np.random.default_rng(10), n=10)
    start = demo.samples[0, 25:28]
    angle = np.arctan2(start[1], start[0])
    # Reflect in the vertical plane through the base and the start.
    c, s = np.cos(2 * angle), np.sin(2 * angle)
    reflection = np.array([[c, s, 0], [s, -c, 0], [0, 0, 1.0]])
    reflected = demo.samples.copy()
    reflected[:, 25:28] = demo.samples[:, 25:28] @ reflection.T
    # A rotation R becomes M R M: its axis reflects as a pseudovector.
    q = demo.tool_orientations
    axis = -(q[:, :3] @ reflection.T)
    reflected[:, 28:32] = np.column_stack([axis, q[:, 3]])
    expected = mirror_features(demonstration_features(demo))
    got = demonstration_features(type(demo)(reflected, 'sweep'))
    assert np.allclose(np.abs(np.sum(got[:, ORIENTATION] * expected[:, ORIENTATION], axis=1)), 1.0)
    keep = np.ones(got.shape[1], dtype=bool)
    keep[ORIENTATION] = False
    assert got[:, keep] == pytest.approx(expected[:, keep], abs=1e-9)
    assert mirror_features(expected) == pytest.approx(demonstration_features(demo), abs=0)


def test_a_prefix_has_the_rows_of_the_whole():
    demo = random_demonstration(np.random.default_rng(11), n=15)
    whole = features_from_samples(demo.samples, FeatureOptions(drop_stale_first=False))
    for end in (2, 7, 15):
        part = features_from_samples(demo.samples[:end], FeatureOptions(drop_stale_first=False))
        assert part == pytest.approx(whole[:end], abs=1e-12)


def test_repeated_time_stamps_give_finite_rates():
    demo = random_demonstration(np.random.default_rng(12), n=6)
    demo.samples[3, 0] = demo.samples[2, 0]
    assert np.isfinite(demonstration_features(demo)).all()
