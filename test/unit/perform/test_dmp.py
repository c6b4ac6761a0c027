"""The DMPs: they reproduce a demonstration, keep its shape towards another goal, and turn on the sphere."""
import numpy as np
import pytest

from lfd_actions.classify.synthetic import minimum_jerk
from lfd_actions.perform.dmp import OrientationDMP, PositionDMP, similarity
from lfd_actions.rotations import quaternion_exp, quaternion_log


def curve(n=120, rate=40.0):
    times = np.arange(n) / rate
    s = minimum_jerk(n)
    positions = np.column_stack([0.2 * s, 0.05 * np.sin(np.pi * s), 0.1 * s ** 2])
    return times, positions


def test_position_dmp_reproduces_its_demonstration():
    times, positions = curve()
    dmp = PositionDMP.fit(times, positions)
    t, y, yd, _ = dmp.rollout()
    again = np.column_stack([np.interp(times, t, column) for column in y.T])
    assert np.max(np.linalg.norm(again - positions, axis=1)) < 0.002
    assert np.linalg.norm(y[-1] - positions[-1]) < 0.002
    assert np.linalg.norm(yd[0]) == 0.0  # starts at rest


def test_scaled_goal_scales_the_whole_path_about_its_start():
    times, positions = curve()
    dmp = PositionDMP.fit(times, positions)
    _, whole, _, _ = dmp.rollout(np.zeros(3), dmp.goal)
    _, half, _, _ = dmp.rollout(np.zeros(3), 0.5 * dmp.goal)
    np.testing.assert_allclose(half, 0.5 * whole, atol=1e-9)


def test_rotated_goal_rotates_the_shape():
    times, positions = curve()
    dmp = PositionDMP.fit(times, positions)
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    _, whole, _, _ = dmp.rollout()
    _, turned, _, _ = dmp.rollout(np.zeros(3), turn @ dmp.goal)
    mapping = similarity(dmp.goal, turn @ dmp.goal)
    np.testing.assert_allclose(mapping @ dmp.goal, turn @ dmp.goal, atol=1e-12)
    np.testing.assert_allclose(turned, whole @ mapping.T, atol=1e-9)
    assert np.linalg.norm(turned[-1] - turn @ dmp.goal) < 0.002


def test_similarity_is_the_identity_without_a_direction():
    np.testing.assert_allclose(similarity(np.zeros(3), np.array([0.3, 0.0, 0.0])), np.eye(3))
    np.testing.assert_allclose(similarity(np.array([0.1, 0, 0]), np.array([-0.2, 0, 0])) @ [0.1, 0, 0],
                               [-0.2, 0, 0], atol=1e-12)


def test_orientation_dmp_reproduces_a_turn_and_reaches_a_new_goal():
    n = 120
    times = np.arange(n) / 40.0
    angles = 1.2 * minimum_jerk(n)
    quaternions = quaternion_exp(np.column_stack([np.zeros(n), 0.2 * angles, angles]))
    dmp = OrientationDMP.fit(times, quaternions)
    t, q, omega, _ = dmp.rollout()
    nearest = q[np.searchsorted(t, times).clip(0, len(t) - 1)]
    assert np.max(np.abs(np.abs(np.sum(nearest * quaternions, axis=1)) - 1)) < 1e-4
    goal = quaternion_exp(np.array([0.0, 0.0, -0.5]))
    _, q2, _, _ = dmp.rollout(goal=goal)
    assert np.linalg.norm(quaternion_log(q2[-1]) - quaternion_log(goal)) < 0.02
    np.testing.assert_allclose(np.linalg.norm(q2, axis=1), 1.0, atol=1e-9)


def test_quaternion_log_and_exp_invert_each_other():
    vectors = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 1.0], [0.0, 3.0, 0.0]])
    np.testing.assert_allclose(quaternion_log(quaternion_exp(vectors)), vectors, atol=1e-12)


def test_too_short_a_demonstration_is_refused():
    with pytest.raises(ValueError, match='too short'):
        PositionDMP.fit(np.array([0.0, 0.001]), np.zeros((2, 3)))
