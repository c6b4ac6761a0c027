"""DTW: the compiled kernel against a brute force over every warping path."""
import functools

import numpy as np
import pytest

from lfd_actions.classify.distance import DistanceWeights, cost_matrix
from lfd_actions.classify.dtw import band_limits, band_radius, dtw_distance, dtw_reference


def features(rng, n):
    rows = rng.normal(size=(n, 23))
    rows[:, 19:23] /= np.linalg.norm(rows[:, 19:23], axis=1, keepdims=True)
    return rows


def brute_force_dtw(costs, allowed=None):
    """Minimum over every monotone path from (0, 0) to (n-1, m-1), by recursion."""
    n, m = costs.shape

    @functools.lru_cache(maxsize=None)
    def cheapest_from(i, j):
        if allowed is not None and not allowed[i, j]:
            return np.inf
        if (i, j) == (n - 1, m - 1):
            return costs[i, j]
        steps = [(i + 1, j), (i, j + 1), (i + 1, j + 1)]
        return costs[i, j] + min(cheapest_from(a, b) for a, b in steps if a < n and b < m)

    return cheapest_from(0, 0)


def local_cost_sum_2016(costs):
    """What the 2016 tool computed: neighbours' local costs, not cumulative ones."""
    n, m = costs.shape
    total = costs[0, 0]
    i = j = 0
    while (i, j) != (n - 1, m - 1):
        options = [(a, b) for a, b in [(i + 1, j + 1), (i + 1, j), (i, j + 1)] if a < n and b < m]
        i, j = min(options, key=lambda cell: costs[cell])
        total += costs[i, j]
    return total


@pytest.mark.parametrize('seed', range(40))
def test_kernel_and_reference_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    n, m = rng.integers(1, 7, size=2)
    a, b = features(rng, n), features(rng, m)
    expected = brute_force_dtw(cost_matrix(a, b))
    assert dtw_distance(a, b) == pytest.approx(expected, rel=1e-9)
    assert dtw_reference(a, b) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize('seed', range(30))
@pytest.mark.parametrize('band', [0.0, 0.1, 0.3])
def test_banded_kernel_equals_brute_force_inside_the_band(seed, band):
    rng = np.random.default_rng(100 + seed)
    n, m = rng.integers(2, 9, size=2)
    a, b = features(rng, n), features(rng, m)
    lo, hi = band_limits(n, m, band_radius(n, m, band))
    allowed = np.zeros((n, m), dtype=bool)
    for i in range(n):
        allowed[i, lo[i]:hi[i] + 1] = True
    expected = brute_force_dtw(cost_matrix(a, b), allowed)
    assert np.isfinite(expected)  # the band always admits a path
    assert dtw_distance(a, b, band=band) == pytest.approx(expected, rel=1e-9)
    assert dtw_reference(a, b, band=band) == pytest.approx(expected, rel=1e-9)


def test_band_never_lowers_the_cost():
    rng = np.random.default_rng(7)
    a, b = features(rng, 40), features(rng, 25)
    free = dtw_distance(a, b)
    assert dtw_distance(a, b, band=0.05) >= free - 1e-9
    assert dtw_distance(a, b, band=1.0) == pytest.approx(free)


def test_longer_series_match_the_reference():
    rng = np.random.default_rng(8)
    a, b = features(rng, 120), features(rng, 75)
    assert dtw_distance(a, b) == pytest.approx(dtw_reference(a, b), rel=1e-9)
    assert dtw_distance(a, b, band=0.1) == pytest.approx(dtw_reference(a, b, band=0.1), rel=1e-9)


def test_dtw_is_not_the_2016_local_cost_sum():
    # A case where greedy local choices cost more than the best path.
    costs = np.array([[0.0, 0.0, 9.0], [1.0, 9.0, 9.0], [1.0, 1.0, 0.0]])
    assert brute_force_dtw(costs) == pytest.approx(2.0)
    assert local_cost_sum_2016(costs) > brute_force_dtw(costs)


def test_identical_series_cost_nothing_and_order_does_not_matter():
    rng = np.random.default_rng(9)
    a, b = features(rng, 12), features(rng, 9)
    assert dtw_distance(a, a) == pytest.approx(0.0, abs=1e-6)
    assert dtw_distance(a, b) == pytest.approx(dtw_distance(b, a))


def test_time_warped_copy_is_closer_than_another_series():
    rng = np.random.default_rng(10)
    a = np.cumsum(features(rng, 30), axis=0) * 0.05
    a[:, 19:23] = [0, 0, 0, 1]
    stretched = np.repeat(a, 2, axis=0)
    other = np.cumsum(features(rng, 60), axis=0) * 0.05
    other[:, 19:23] = [0, 0, 0, 1]
    assert dtw_distance(a, stretched) == pytest.approx(0.0, abs=1e-9)
    assert dtw_distance(a, other) > 0.1


def test_early_abandon_returns_infinity_only_above_the_cutoff():
    rng = np.random.default_rng(11)
    a, b = features(rng, 30), features(rng, 30)
    exact = dtw_distance(a, b)
    assert dtw_distance(a, b, cutoff=exact * 1.0001) == pytest.approx(exact)
    assert dtw_distance(a, b, cutoff=exact * 0.5) == np.inf


def test_empty_series_are_infinitely_far():
    rng = np.random.default_rng(12)
    assert dtw_distance(np.zeros((0, 23)), features(rng, 3)) == np.inf


@pytest.mark.parametrize('band', [-0.1, float('nan')])
def test_bad_band_is_refused(band):
    with pytest.raises(ValueError, match='band'):
        band_radius(10, 10, band)


def test_weights_change_the_distance():
    rng = np.random.default_rng(13)
    a, b = features(rng, 10), features(rng, 10)
    only_position = DistanceWeights(0, 0, 0, 1, 0)
    assert dtw_distance(a, b, only_position) == pytest.approx(
        dtw_reference(a, b, only_position), rel=1e-9)
    assert dtw_distance(a, b, only_position) != pytest.approx(dtw_distance(a, b))
