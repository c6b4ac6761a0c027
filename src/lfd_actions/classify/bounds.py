"""Lower bounds of the DTW cost under the study's per-sample distance.

They let the k-NN search skip a stored demonstration without aligning it,
and let the DTW kernel abandon a doomed alignment early. Each one rests on
two facts about every warping path between a query ``x`` (n samples) and a
stored series ``y`` (m samples):

* it passes through the corners (0, 0) and (n-1, m-1) (LB_Kim);
* it visits every row at least once, and every column at least once.

So the DTW cost is at least

    d(x_0, y_0) + d(x_{n-1}, y_{m-1}) + sum_{0 < i < n-1} min_j d(x_i, y_j),

the minimum taken over every j that row i may be matched with. Computing
that minimum exactly would cost as much as DTW itself; instead it is bounded
below by the distance from x_i to an *envelope* of the y_j: per feature, the
interval [min, max] they span (LB_Keogh, for our composite distance; the
envelope spans the whole series, so the bound holds with or without a band).
Each term of the distance gets a bound valid for every point of the box:

* wrapped arm joint angles: the angular distance from x to the arc that the
  interval covers (0 inside it, and 0 when the interval spans a full turn);
  the features are unwrapped, so the interval is what the series swept;
* finger angles and joint velocities: distance from x to the interval;
* tool position: the Euclidean length of the per-coordinate distances to the
  intervals, the distance from x to the box;
* orientation, 2 acos |<q, p>|: |<q, p>| over the box is at most
  U = max(sum_c max(q_c lo_c, q_c hi_c), -sum_c min(q_c lo_c, q_c hi_c)),
  and 2 acos(U) >= 2 sqrt(2 (1 - U)) (as asin(s) >= s). The stored
  quaternions are put on the half w >= 0 first (q and -q are one rotation),
  which keeps the box small.

The same holds with the roles swapped (every column is visited): the stored
samples against the query's envelope. Normalising by n + m, as the
classifier does, keeps every bound.

``coarse_bound`` is tighter and keeps the order of the alignment: seen at the
resolution of (query sample, block of the stored series), a warping path is
a monotone path on a coarser grid that holds at least one of its cells in
each coarse cell it crosses, so DTW on that grid, with the distance from the
sample to the block's envelope as cost, bounds the whole cost from below.
Run backwards, it also tells the DTW kernel, for every cell, what the rest
of any path through it must still cost.

Series are stored column by column, (23, n), as the kernels of ``dtw.py``
take them; the loops over samples or blocks vectorise.
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit
from .distance import DistanceWeights
from .dtw import TWO_PI, band_limits, band_radius, cell_cost, columns_of, load_row, weight_tuple
from .features import N_FEATURES

W = 22  # the quaternion's w feature

# Added to the bound U on |<q, p>| so that rounding never makes the
# orientation bound exceed a true distance.
DOT_MARGIN = 1e-12

_INVERSE_TWO_PI = 1.0 / TWO_PI


@njit(cache=True, nogil=True)
def envelope(columns, lower, upper):
    """Per-feature minimum and maximum of a series (23, m) into ``lower``/``upper``.

    Quaternions are taken on the half w >= 0 first.
    """
    m = columns.shape[1]
    for c in range(N_FEATURES):
        lower[c] = np.inf
        upper[c] = -np.inf
    for j in range(m):
        sign = -1.0 if columns[W, j] < 0.0 else 1.0
        for c in range(N_FEATURES):
            value = columns[c, j]
            if c >= 19:
                value = sign * value
            lower[c] = min(lower[c], value)
            upper[c] = max(upper[c], value)


@njit(cache=True, nogil=True)
def block_envelopes(columns, block, lowers, uppers):
    """Envelopes of consecutive blocks of ``block`` samples (the last may be
    shorter) into ``lowers``/``uppers`` (23, blocks), a column per block."""
    m = columns.shape[1]
    for number in range((m + block - 1) // block):
        for c in range(N_FEATURES):
            lowers[c, number] = np.inf
            uppers[c, number] = -np.inf
        for j in range(number * block, min(m, (number + 1) * block)):
            sign = -1.0 if columns[W, j] < 0.0 else 1.0
            for c in range(N_FEATURES):
                value = columns[c, j]
                if c >= 19:
                    value = sign * value
                lowers[c, number] = min(lowers[c, number], value)
                uppers[c, number] = max(uppers[c, number], value)


@njit(cache=True, nogil=True, inline='always')
def load_vector(values):
    """The 23 values of a vector as a tuple."""
    return (values[0], values[1], values[2], values[3], values[4], values[5], values[6],
            values[7], values[8], values[9], values[10], values[11], values[12], values[13],
            values[14], values[15], values[16], values[17], values[18], values[19], values[20],
            values[21], values[22])


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _gap(value, lower, upper):
    return max(lower - value, value - upper, 0.0)


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _arc_gap(value, lower, upper):
    """Angular distance from ``value`` to the arc that [lower, upper] sweeps."""
    width = upper - lower
    # How far the value lies past the arc's start, going round: inside the
    # arc up to its width, else nearer one of its two ends.
    past = value - lower
    past -= TWO_PI * math.floor(past * _INVERSE_TWO_PI)
    gap = min(past - width, TWO_PI - past)
    return gap if (width < TWO_PI and past > width) else 0.0


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _dot_bound(q, lower, upper):
    """Extremes of q * p over p in [lower, upper]: (highest, lowest)."""
    at_lower = q * lower
    at_upper = q * upper
    return max(at_lower, at_upper), min(at_lower, at_upper)


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _box_cost_l1(x, lower, upper, w):
    """The joint, finger and velocity part of ``_box_cost``."""
    joints = (_arc_gap(x[0], lower[0], upper[0]) + _arc_gap(x[1], lower[1], upper[1])
              + _arc_gap(x[2], lower[2], upper[2]) + _arc_gap(x[3], lower[3], upper[3])
              + _arc_gap(x[4], lower[4], upper[4]) + _arc_gap(x[5], lower[5], upper[5]))
    fingers = _gap(x[6], lower[6], upper[6]) + _gap(x[7], lower[7], upper[7])
    velocities = (_gap(x[8], lower[8], upper[8]) + _gap(x[9], lower[9], upper[9])
                  + _gap(x[10], lower[10], upper[10]) + _gap(x[11], lower[11], upper[11])
                  + _gap(x[12], lower[12], upper[12]) + _gap(x[13], lower[13], upper[13])
                  + _gap(x[14], lower[14], upper[14]) + _gap(x[15], lower[15], upper[15]))
    return w[0] * joints + w[1] * fingers + w[2] * velocities


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _box_cost_lean(x, lower, upper, w):
    """``_box_cost_l1`` when sample and box are zero in ``dtw.LEAN_ZEROS``'s
    columns: their gaps are exact zeros, so this is the same to the bit."""
    fingers = _gap(x[6], lower[6], upper[6]) + _gap(x[7], lower[7], upper[7])
    velocities = (_gap(x[8], lower[8], upper[8]) + _gap(x[9], lower[9], upper[9])
                  + _gap(x[10], lower[10], upper[10]) + _gap(x[11], lower[11], upper[11])
                  + _gap(x[12], lower[12], upper[12]))
    return w[1] * fingers + w[2] * velocities


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _box_cost_pose(x, lower, upper, w):
    """The position and orientation part of ``_box_cost``."""
    gap_x = _gap(x[16], lower[16], upper[16])
    gap_y = _gap(x[17], lower[17], upper[17])
    gap_z = _gap(x[18], lower[18], upper[18])
    high_x, low_x = _dot_bound(x[19], lower[19], upper[19])
    high_y, low_y = _dot_bound(x[20], lower[20], upper[20])
    high_z, low_z = _dot_bound(x[21], lower[21], upper[21])
    high_w, low_w = _dot_bound(x[22], lower[22], upper[22])
    dot = max(high_x + high_y + high_z + high_w, -(low_x + low_y + low_z + low_w)) + DOT_MARGIN
    rotation = 2.0 * math.sqrt(2.0 * max(0.0, 1.0 - dot))
    return (w[3] * math.sqrt(gap_x * gap_x + gap_y * gap_y + gap_z * gap_z)
            + w[4] * rotation)


@njit(cache=True, nogil=True, error_model='numpy')
def series_box_costs(columns, first, last, lower, upper, w, out, lean=False):
    """out[i] = bound of d(sample i, box) for i in first..last; the box as tuples.

    ``lean``: series and box are zero in ``dtw.LEAN_ZEROS``'s columns.
    (Feature by feature, in two loops: loops over tuple entries the
    compiler does not unroll, or too long a body, keep it from vectorising.
    Unsigned indices, as in ``dtw.row_costs``: no gathers.)
    """
    if lean:
        for i in range(first, last + 1):
            sample = np.uint64(i)
            out[sample] = _box_cost_lean(load_row(columns, sample), lower, upper, w)
    else:
        for i in range(first, last + 1):
            sample = np.uint64(i)
            out[sample] = _box_cost_l1(load_row(columns, sample), lower, upper, w)
    for i in range(first, last + 1):
        sample = np.uint64(i)
        out[sample] += _box_cost_pose(load_row(columns, sample), lower, upper, w)


@njit(cache=True, nogil=True)
def kim_bound(a, b, weights):
    """LB_Kim: the cost of the two corner cells every path passes through."""
    n = a.shape[1]
    m = b.shape[1]
    if n == 0 or m == 0:
        return 0.0
    w = weight_tuple(weights)
    start = np.int64(0)  # (a literal 0 would compile cell_cost once more, for it alone)
    total = cell_cost(load_row(a, start), b, start, w)
    if n > 1 or m > 1:
        total += cell_cost(load_row(a, n - 1), b, m - 1, w)
    return total


@njit(cache=True, nogil=True)
def envelope_bound(a, b, lower, upper, weights, scratch, lean=False):
    """Lower bound of DTW(a, b) (series as columns) from the envelope of b.

    ``lower``/``upper`` (23 values) hold the envelope, ``scratch`` at least
    n values. The exact corner costs, plus the envelope bound of every row in
    between.
    """
    n = a.shape[1]
    total = kim_bound(a, b, weights)
    if n < 3:
        return total
    series_box_costs(a, np.int64(1), n - 2, load_vector(lower), load_vector(upper),
                     weight_tuple(weights), scratch, lean)
    for i in range(1, n - 1):
        total += scratch[i]
    return total


@njit(cache=True, nogil=True)
def coarse_bound(a, b, block_lowers, block_uppers, block, weights, radius, future, lean=False):
    """Lower bound of DTW(a, b) from the envelopes of blocks of b.

    ``block_lowers``/``block_uppers`` (23, blocks) are the envelopes of b's
    blocks of ``block`` samples. Writes ``future[i, J]`` (n rows, a column
    per block) for ``dtw.dtw_columns``: a lower bound of what a warping path
    still costs after its cell (i, j) in block J. Coarse cells outside the
    band (``radius``, -1 for none) are impassable. Returns the bound on the
    whole cost: the start corner's cost plus what must follow it.
    """
    n = a.shape[1]
    m = b.shape[1]
    if n == 0 or m == 0:
        return 0.0
    blocks = (m + block - 1) // block
    w = weight_tuple(weights)
    if n == 1 and blocks == 1:
        future[0, 0] = 0.0
        return kim_bound(a, b, weights)
    lo, hi = band_limits(n, m, radius)
    # Every sample of a against each block first: loops over the samples
    # are long enough to vectorise, those over a row's few blocks are not.
    costs = np.empty((blocks, n))
    for number in range(blocks):
        series_box_costs(a, np.int64(0), n - 1, load_row(block_lowers, number),
                         load_row(block_uppers, number), w, costs[number], lean)
    below = np.full(blocks + 1, np.inf)  # cheapest coarse path on from row i+1
    here = np.full(blocks + 1, np.inf)   # ... from row i
    for i in range(n - 1, -1, -1):
        first_block = lo[i] // block
        last_block = hi[i] // block
        here[blocks] = np.inf
        for number in range(blocks - 1, -1, -1):
            if i == n - 1 and number == blocks - 1:
                after = 0.0
                cost = cell_cost(load_row(a, i), b, m - 1, w)  # the end corner itself
            else:
                after = min(below[number], here[number + 1], below[number + 1])
                cost = costs[number, i] if first_block <= number <= last_block else np.inf
            future[i, number] = after
            here[number] = cost + after
        below, here = here, below
    start = np.int64(0)
    return cell_cost(load_row(a, start), b, start, w) + future[0, 0]


def series_envelope(features: np.ndarray):
    """(lower, upper), 23 values each: the envelope of a whole series of feature rows."""
    lower = np.empty(N_FEATURES)
    upper = np.empty(N_FEATURES)
    envelope(columns_of(features), lower, upper)
    return lower, upper


def series_block_envelopes(features: np.ndarray, block: int):
    """(lowers, uppers), each (23, blocks): envelopes of blocks of ``block`` samples."""
    columns = columns_of(features)
    blocks = (columns.shape[1] + block - 1) // block
    lowers = np.empty((N_FEATURES, blocks))
    uppers = np.empty((N_FEATURES, blocks))
    block_envelopes(columns, block, lowers, uppers)
    return lowers, uppers


def lower_bounds(features_a: np.ndarray, features_b: np.ndarray,
                 weights: DistanceWeights = DistanceWeights(), band=None,
                 block: int = 8) -> dict:
    """Every bound of DTW(a, b) by name (feature rows in, costs out), for tests and study."""
    a, b = columns_of(features_a), columns_of(features_b)
    w = weights.as_array()
    n, m = a.shape[1], b.shape[1]
    radius = band_radius(n, m, band)
    future = np.empty((n, (m + block - 1) // block))
    scratch = np.empty(max(n, m, 1))
    return {
        'kim': float(kim_bound(a, b, w)),
        'envelope': float(envelope_bound(a, b, *series_envelope(features_b), w, scratch)),
        'reverse_envelope': float(envelope_bound(b, a, *series_envelope(features_a), w, scratch)),
        'coarse': float(coarse_bound(a, b, *series_block_envelopes(features_b, block), block, w,
                                     radius, future)),
    }
