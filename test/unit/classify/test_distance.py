"""The per-sample distance: angles, quaternions, weights, efforts unused."""
import numpy as np
import pytest

from lfd_actions.classify.distance import (
    DistanceWeights, cost_matrix, rotation_angle, sample_distance, wrapped_angle_difference)
from lfd_actions.classify.features import ORIENTATION


def row(rng):
    r = rng.normal(size=23)
    r[ORIENTATION] /= np.linalg.norm(r[ORIENTATION])
    return r


@pytest.mark.parametrize('a, b, expected', [
    (0.0, 0.5, 0.5), (3.0, -3.0, 2 * np.pi - 6.0), (0.0, 2 * np.pi, 0.0),
    (0.1, 0.1 + 4 * np.pi, 0.0), (-np.pi, np.pi, 0.0), (0.0, np.pi, np.pi),
])
def test_wrapped_angle_difference(a, b, expected):
    assert wrapped_angle_difference(a, b) == pytest.approx(expected, abs=1e-12)


def test_wrapped_difference_lies_in_zero_to_pi():
    rng = np.random.default_rng(0)
    values = wrapped_angle_difference(rng.uniform(-20, 20, 1000), rng.uniform(-20, 20, 1000))
    assert values.min() >= 0 and values.max() <= np.pi


def test_q_and_minus_q_are_the_same_rotation():
    q = np.array([0.1, 0.2, 0.3, 0.9])
    q /= np.linalg.norm(q)
    assert rotation_angle(q, -q) == pytest.approx(0.0, abs=1e-6)
    half_turn = np.array([0.0, 0.0, 1.0, 0.0])
    assert rotation_angle(np.array([0, 0, 0, 1.0]), half_turn) == pytest.approx(np.pi)


def test_distance_of_a_row_to_itself_is_zero_and_symmetric():
    rng = np.random.default_rng(1)
    a, b = row(rng), row(rng)
    assert sample_distance(a, a) == pytest.approx(0.0, abs=1e-6)
    assert sample_distance(a, b) == pytest.approx(sample_distance(b, a))


def test_each_weight_scales_its_term_only():
    a = np.zeros(23)
    a[22] = 1.0
    b = a.copy()
    b[0] = 0.5      # arm joint
    b[6] = 0.25     # finger
    b[8] = 2.0      # velocity
    b[16:19] = [0.3, 0.4, 0.0]  # 0.5 m
    assert sample_distance(a, b, DistanceWeights(1, 0, 0, 0, 0)) == pytest.approx(0.5)
    assert sample_distance(a, b, DistanceWeights(0, 1, 0, 0, 0)) == pytest.approx(0.25)
    assert sample_distance(a, b, DistanceWeights(0, 0, 1, 0, 0)) == pytest.approx(2.0)
    assert sample_distance(a, b, DistanceWeights(0, 0, 0, 1, 0)) == pytest.approx(0.5)
    assert sample_distance(a, b, DistanceWeights(0, 0, 0, 0, 1)) == pytest.approx(0.0)
    default = DistanceWeights()
    assert sample_distance(a, b) == pytest.approx(
        default.joint * 0.5 + default.finger * 0.25 + default.velocity * 2 + default.position * 0.5)


def test_cost_matrix_agrees_with_sample_distance():
    rng = np.random.default_rng(2)
    a = np.array([row(rng) for _ in range(4)])
    b = np.array([row(rng) for _ in range(3)])
    matrix = cost_matrix(a, b)
    for i in range(4):
        for j in range(3):
            assert matrix[i, j] == pytest.approx(sample_distance(a[i], b[j]))


@pytest.mark.parametrize('field', ['joint', 'finger', 'velocity', 'position', 'orientation'])
@pytest.mark.parametrize('value', [-1.0, float('nan'), float('inf')])
def test_bad_weights_are_refused(field, value):
    with pytest.raises(ValueError, match=f'weight {field}'):
        DistanceWeights(**{field: value})
