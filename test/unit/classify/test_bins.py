"""The temporal-bins baseline."""
import numpy as np
import pytest

from lfd_actions.classify.bins import bins_distance, temporal_bins


def test_bins_average_equal_spans_of_time():
    times = np.arange(20, dtype=float)
    features = np.zeros((20, 23))
    features[:, 22] = 1.0
    features[:, 16] = times
    binned = temporal_bins(features, times, n_bins=4)
    assert binned.shape == (4, 23)
    # edges 0, 4.75, 9.5, 14.25, 19: samples 0-4, 5-9, 10-14, 15-19
    assert np.allclose(binned[:, 16], [2.0, 7.0, 12.0, 17.0])


def test_empty_bins_take_the_nearest_sample():
    times = np.array([0.0, 0.1, 10.0])
    features = np.zeros((3, 23))
    features[:, 22] = 1.0
    features[:, 16] = [1.0, 1.0, 5.0]
    binned = temporal_bins(features, times, n_bins=5)
    assert np.all(np.isfinite(binned))
    assert binned[2, 16] in (1.0, 5.0)


def test_quaternion_signs_are_aligned_before_averaging():
    times = np.arange(4, dtype=float)
    features = np.zeros((4, 23))
    features[:, 22] = [1.0, -1.0, 1.0, -1.0]  # the same rotation, both signs
    binned = temporal_bins(features, times, n_bins=1)
    assert np.allclose(np.abs(binned[0, 19:23]), [0, 0, 0, 1])


def test_distance_compares_bin_by_bin():
    times = np.arange(10, dtype=float)
    a = np.zeros((10, 23))
    a[:, 22] = 1.0
    b = a.copy()
    b[:, 16] = 0.5
    assert bins_distance(temporal_bins(a, times), temporal_bins(b, times)) == pytest.approx(0.5)


@pytest.mark.parametrize('n_bins', [0, -3])
def test_bad_bin_count_is_refused(n_bins):
    with pytest.raises(ValueError, match='n_bins'):
        temporal_bins(np.zeros((3, 23)), np.arange(3.0), n_bins)
