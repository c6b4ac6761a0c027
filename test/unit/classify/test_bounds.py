"""Lower bounds of DTW: never above the exact cost, on awkward random inputs."""
import math

import numpy as np
import pytest

from lfd_actions.classify.bounds import (
    coarse_bound, envelope, lower_bounds, series_block_envelopes, series_envelope)
from lfd_actions.classify.distance import DistanceWeights, cost_matrix
from lfd_actions.classify.dtw import band_limits, band_radius, columns_of, dtw_columns, dtw_reference

TOLERANCE = 1e-9


def awkward_series(rng, n, turns=True, flips=True):
    """Feature rows with joint angles that wander over several turns, signs of
    quaternions that flip at random, and other features at several scales."""
    rows = np.empty((n, 23))
    steps = rng.normal(scale=rng.choice([0.05, 0.5, 2.5]) if turns else 0.05, size=(n, 6))
    rows[:, :6] = np.cumsum(steps, axis=0) + rng.uniform(-10, 10, 6)
    rows[:, 6:8] = rng.uniform(0, 1.2, size=(n, 2))
    rows[:, 8:16] = rng.normal(scale=rng.choice([0.01, 0.5]), size=(n, 8))
    rows[:, 16:19] = np.cumsum(rng.normal(scale=0.02, size=(n, 3)), axis=0)
    quaternions = np.cumsum(rng.normal(scale=rng.choice([0.02, 0.5]), size=(n, 4)), axis=0)
    quaternions[:, 3] += 1.0
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    if flips:
        quaternions *= rng.choice([-1.0, 1.0], size=(n, 1))
    rows[:, 19:23] = quaternions
    return rows


def weights_for(rng):
    if rng.random() < 0.5:
        return DistanceWeights()
    return DistanceWeights(*rng.uniform(0, 2, 5))


@pytest.mark.parametrize('seed', range(60))
def test_every_bound_is_at_most_the_exact_cost(seed):
    rng = np.random.default_rng(seed)
    n, m = rng.integers(1, 40, size=2)
    a, b = awkward_series(rng, n), awkward_series(rng, m)
    band = [None, 0.0, 0.1, 0.3][seed % 4]
    block = int(rng.choice([1, 3, 8, 16]))
    weights = weights_for(rng)
    exact = dtw_reference(a, b, weights, band)
    for name, bound in lower_bounds(a, b, weights, band, block).items():
        assert bound <= exact * (1 + TOLERANCE) + TOLERANCE, name
        assert bound >= 0.0, name


@pytest.mark.parametrize('seed', range(20))
def test_bounds_hold_for_near_copies_where_they_are_tight(seed):
    # A warped, slightly perturbed copy: DTW is small and the bounds close to it.
    rng = np.random.default_rng(1000 + seed)
    a = awkward_series(rng, int(rng.integers(5, 40)), flips=False)
    b = np.repeat(a, rng.integers(1, 3, size=a.shape[0]), axis=0)
    b[:, :16] += rng.normal(scale=1e-4, size=(b.shape[0], 16))
    b[:, 19:23] *= rng.choice([-1.0, 1.0], size=(b.shape[0], 1))  # q and -q
    band = [None, 0.5][seed % 2]
    exact = dtw_reference(a, b, band=band)
    bounds = lower_bounds(a, b, band=band, block=int(rng.choice([1, 4])))
    for name, bound in bounds.items():
        assert bound <= exact * (1 + TOLERANCE) + TOLERANCE, name
    assert bounds['coarse'] >= bounds['kim'] - TOLERANCE  # the coarse bound includes the start


def test_identical_series_bound_zero():
    rng = np.random.default_rng(3)
    a = awkward_series(rng, 25)
    assert max(lower_bounds(a, a).values()) == pytest.approx(0.0, abs=1e-6)


def test_bounds_are_not_trivial_for_different_motions():
    rng = np.random.default_rng(4)
    a = awkward_series(rng, 30, turns=False)
    b = a.copy()
    b[:, 16:19] += 0.5  # the tool half a metre away all along
    bounds = lower_bounds(a, b, block=4)
    exact = dtw_reference(a, b)
    assert bounds['envelope'] > 0.2 * exact and bounds['coarse'] > 0.5 * exact


def exact_cost_to_go(a, b, weights, band):
    """after[i, j]: the cheapest cost of a path from cell (i, j) to the end, without (i, j)."""
    costs = cost_matrix(a, b, weights)
    n, m = costs.shape
    lo, hi = band_limits(n, m, band_radius(n, m, band))
    total = np.full((n + 1, m + 1), np.inf)  # cost from (i, j) on, including it
    after = np.full((n, m), np.inf)
    for i in range(n - 1, -1, -1):
        for j in range(m - 1, -1, -1):
            if not lo[i] <= j <= hi[i]:
                continue
            following = 0.0 if (i, j) == (n - 1, m - 1) else min(
                total[i + 1, j], total[i, j + 1], total[i + 1, j + 1])
            after[i, j] = following
            total[i, j] = costs[i, j] + following
    return after


@pytest.mark.parametrize('seed', range(30))
def test_future_bounds_the_rest_of_every_path(seed):
    rng = np.random.default_rng(2000 + seed)
    n, m = rng.integers(1, 25, size=2)
    a, b = awkward_series(rng, n), awkward_series(rng, m)
    band = [None, 0.2][seed % 2]
    block = int(rng.choice([1, 2, 5, 16]))
    weights = weights_for(rng)
    lowers, uppers = series_block_envelopes(b, block)
    future = np.empty((n, lowers.shape[1]))
    coarse_bound(columns_of(a), columns_of(b), lowers, uppers, block, weights.as_array(),
                 band_radius(n, m, band), future)
    after = exact_cost_to_go(a, b, weights, band)
    for i in range(n):
        for j in range(m):
            if np.isfinite(after[i, j]):
                assert future[i, j // block] <= after[i, j] * (1 + TOLERANCE) + TOLERANCE


@pytest.mark.parametrize('seed', range(30))
def test_kernel_with_the_coarse_future_is_exact_under_the_cutoff(seed):
    rng = np.random.default_rng(3000 + seed)
    n, m = rng.integers(2, 40, size=2)
    a, b = awkward_series(rng, n), awkward_series(rng, m)
    band = [None, 0.1, 0.4][seed % 3]
    block = int(rng.choice([1, 4, 16]))
    w = DistanceWeights().as_array()
    columns_a, columns_b = columns_of(a), columns_of(b)
    radius = band_radius(n, m, band)
    lowers, uppers = series_block_envelopes(b, block)
    future = np.empty((n, lowers.shape[1]))
    coarse_bound(columns_a, columns_b, lowers, uppers, block, w, radius, future)
    full = dtw_columns(columns_a, columns_b, w, radius, np.inf, np.zeros((n, 1)), m)
    assert full == pytest.approx(dtw_reference(a, b, band=band), rel=1e-9)
    # Exactly the same bits with the future and a cutoff at (or above) the cost...
    for cutoff in (full, full * 1.01, full * 3, np.inf):
        assert dtw_columns(columns_a, columns_b, w, radius, cutoff, future, block) == full
    # ... and infinity under it.
    assert dtw_columns(columns_a, columns_b, w, radius, full * 0.999, future, block) == np.inf


def test_envelope_takes_quaternions_on_the_upper_half():
    rng = np.random.default_rng(5)
    rows = awkward_series(rng, 20)
    lower, upper = series_envelope(rows)
    signs = np.where(rows[:, 22] < 0, -1.0, 1.0)[:, None]
    halved = rows.copy()
    halved[:, 19:23] *= signs
    np.testing.assert_array_equal(lower, halved.min(axis=0))
    np.testing.assert_array_equal(upper, halved.max(axis=0))
    assert lower[22] >= 0.0


def test_envelope_of_a_series_stored_column_by_column():
    rows = np.arange(3 * 23, dtype=float).reshape(3, 23)
    lower, upper = np.empty(23), np.empty(23)
    envelope(columns_of(rows), lower, upper)
    np.testing.assert_array_equal(lower, rows[0])
    np.testing.assert_array_equal(upper, rows[2])


def test_wrap_safe_joint_bound_across_a_turn():
    # The stored joint sweeps 3.0 .. 3.4 rad; a query at -2.9 rad is -2.9 + 2 pi = 3.38 rad,
    # inside that arc: no cost, where a bound blind to turns would see 5.9 rad.
    stored = np.zeros((2, 23))
    stored[:, 22] = 1.0
    stored[:, 0] = [3.0, 3.4]
    query = np.zeros((3, 23))
    query[:, 22] = 1.0
    query[:, 0] = -2.9
    bound = lower_bounds(query, stored, DistanceWeights(1, 0, 0, 0, 0))['envelope']
    exact = dtw_reference(query, stored, DistanceWeights(1, 0, 0, 0, 0))
    expected = (2 * math.pi - 5.9) + (6.3 - 2 * math.pi)  # the corners; the middle row is inside
    assert bound == pytest.approx(expected, abs=1e-9)
    assert bound <= exact + 1e-9


def test_lean_kernels_give_the_full_kernels_bits_on_travel_shaped_series():
    # Travel features leave the LEAN_ZEROS columns at zero; the lean kernels
    # skip those terms, which must change no bit of any cost or bound.
    from lfd_actions.classify.bounds import envelope_bound
    from lfd_actions.classify.dtw import LEAN_ZEROS, dtw_kernel, lean_columns
    rng = np.random.default_rng(18)
    w = DistanceWeights().as_array()
    for _ in range(5):
        a, b = awkward_series(rng, 37), awkward_series(rng, 53)
        a[:, list(LEAN_ZEROS)] = 0.0
        b[:, list(LEAN_ZEROS)] = 0.0
        columns_a, columns_b = columns_of(a), columns_of(b)
        lower, upper = series_envelope(b)
        assert lean_columns(lower, upper)
        scratch = np.empty(64)
        assert (envelope_bound(columns_a, columns_b, lower, upper, w, scratch, True)
                == envelope_bound(columns_a, columns_b, lower, upper, w, scratch, False))
        lowers, uppers = series_block_envelopes(b, 8)
        future_lean, future_full = np.empty((37, 7)), np.empty((37, 7))
        assert (coarse_bound(columns_a, columns_b, lowers, uppers, 8, w, -1, future_lean, True)
                == coarse_bound(columns_a, columns_b, lowers, uppers, 8, w, -1, future_full,
                                False))
        assert np.array_equal(future_lean, future_full)
        full = dtw_columns(columns_a, columns_b, w, -1, np.inf, future_full, 8, False)
        assert dtw_columns(columns_a, columns_b, w, -1, np.inf, future_full, 8, True) == full
        assert dtw_kernel(a, b, w, -1, np.inf) == full  # it finds the lean case itself
        assert full == pytest.approx(dtw_reference(a, b), rel=1e-12)
    b[0, 3] = 0.5  # a joint angle: no longer lean
    assert not lean_columns(*series_envelope(b))
