"""Dynamic time warping under the study's per-sample distance.

DTW(a, b) is the minimal cumulative cost of a monotone path of cells (i, j)
from (0, 0) to (n-1, m-1), each step moving by (1, 0), (0, 1) or (1, 1):

    D[i, j] = d(a_i, b_j) + min(D[i-1, j], D[i, j-1], D[i-1, j-1])

(The 2016 tool added the neighbours' *local* costs, which is not DTW.)

An optional Sakoe-Chiba band keeps the path within ``radius`` samples of the
diagonal that joins the two corners, so series of different lengths still
align end to end. The compiled kernel keeps two rows, O(m) memory.

The kernel works on series stored column by column ("columns": shape
(23, n), one feature per row), so that the costs of a whole row of cells
are computed by one loop the compiler vectorises. For that, the arc cosine
of the orientation term is evaluated by a polynomial (``acos_unit``, within
a unit in the last place of the C library's) instead of a library call.

Given a ``cutoff`` the kernel returns the exact cost when it is at most
``cutoff`` and infinity otherwise, and does only the work that can matter:

* Costs only grow along a path, so a cell whose cumulative cost exceeds the
  cutoff cannot be on a path that ends below it. Such cells count as
  infinite; each row is computed only from the first to the last column a
  surviving cell of the row above can reach (the pruning of EAPrunedDTW,
  Herrmann & Webb 2021), and once a row has no surviving cell the kernel
  abandons.
* With a lower bound of what a path must still cost after a cell
  (``future``, from ``bounds.coarse_bound``), a cell survives only if its
  cost plus that bound stays under the cutoff.

A cell's cost is a pure function of its two samples, and a surviving cell's
value is computed with the same floating-point operations as without a
cutoff, so results under the cutoff are identical to the bit to a full
computation, and the pruned k-NN search returns exactly what brute force
returns.
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit
from .distance import DistanceWeights, cost_matrix

INFINITY = np.inf

# Relative and absolute slack on the cutoff when a lower bound of the rest
# of the path is used: the bounds are summed in another order than the path
# costs, and rounding must never prune a cell of the optimal path.
BOUND_SLACK = 1e-9

TWO_PI = 2.0 * math.pi

# asin(t) = t + t u P(u), u = t^2: for t <= 1/2 (u <= 1/4) P's polynomial of
# 13 terms, interpolated at Chebyshev nodes (tools/asin_coefficients.py
# derives them), is within a unit in the last place where its Taylor series
# needs 22 terms.
_ASIN = (0.16666666666666669,
         0.07499999999998433,
         0.04464285714635543,
         0.030381944138531247,
         0.02237217294214989,
         0.017352392720869973,
         0.013971212973552933,
         0.011479177415184906,
         0.01032281435018578,
         0.005457506718640357,
         0.017400879442694025,
         -0.014851887071247207,
         0.028757851367421566)

# The columns the travel features leave at zero (the arm's joint angles and
# three velocity columns): ``lean`` kernels skip their terms.
LEAN_ZEROS = (0, 1, 2, 3, 4, 5, 13, 14, 15)

# Columns a row of costs is computed in at a time beyond the part of the
# row that the row above reaches.
CHUNK = 8


def band_radius(n: int, m: int, band) -> int:
    """The band's half-width in samples for a band given as a fraction.

    ``band`` is None (or >= 1) for no band: returns -1. Otherwise the radius
    is ``band * max(n, m)``, but never so narrow that the sloped diagonal's
    consecutive rows lose contact (at least 1 + max(n, m) / min(n, m)).
    """
    if band is None or band >= 1:
        return -1
    if band < 0 or not math.isfinite(band):
        raise ValueError(f'band must be a fraction in [0, 1], got {band!r}')
    longer, shorter = max(n, m), max(1, min(n, m))
    return int(max(math.ceil(band * longer), 1 + math.ceil(longer / shorter)))


@njit(cache=True, nogil=True)
def band_radius_kernel(n, m, band):
    """``band_radius`` for compiled code; ``band`` < 0 means no band."""
    if band < 0.0 or band >= 1.0:
        return -1
    longer = max(n, m)
    shorter = max(1, min(n, m))
    return max(int(math.ceil(band * longer)), 1 + int(math.ceil(longer / shorter)))


@njit(cache=True, nogil=True)
def band_limits(n, m, radius):
    """For each row i, the first and last column j inside the band."""
    lo = np.zeros(n, dtype=np.int64)
    hi = np.full(n, m - 1, dtype=np.int64)
    if radius < 0 or n < 2:
        return lo, hi
    slope = (m - 1) / (n - 1)
    for i in range(n):
        centre = i * slope
        lo[i] = max(0, int(math.ceil(centre - radius)))
        hi[i] = min(m - 1, int(math.floor(centre + radius)))
    return lo, hi


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _asin_half(t):
    """asin(t) for 0 <= t <= 1/2: t + t u P(u), P by Estrin's scheme.

    (Horner's rule would chain 12 multiply-adds one after another; in
    pairs, then pairs of pairs, the chain is four deep and the processor
    overlaps the rest.)
    """
    u = t * t
    u2 = u * u
    u4 = u2 * u2
    u8 = u4 * u4
    low = ((_ASIN[0] + _ASIN[1] * u) + (_ASIN[2] + _ASIN[3] * u) * u2
           + ((_ASIN[4] + _ASIN[5] * u) + (_ASIN[6] + _ASIN[7] * u) * u2) * u4)
    high = (_ASIN[8] + _ASIN[9] * u) + (_ASIN[10] + _ASIN[11] * u) * u2 + _ASIN[12] * u4
    return t + t * u * (low + high * u8)


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def acos_unit(x):
    """acos(x) for 0 <= x <= 1, branch-free so that loops over it vectorise.

    acos(x) = 2 asin(sqrt((1 - x) / 2)) near 1 and pi/2 - asin(x) below 1/2;
    either way the argument of asin stays within [0, 1/2].
    """
    near_one = x >= 0.5
    half = math.sqrt((1.0 - x) * 0.5)
    s = _asin_half(half if near_one else x)
    return 2.0 * s if near_one else 0.5 * math.pi - s


@njit(cache=True, nogil=True, inline='always')
def load_row(columns, i):
    """Sample i of a series stored column by column, as a tuple of 23 values."""
    return (columns[0, i], columns[1, i], columns[2, i], columns[3, i], columns[4, i],
            columns[5, i], columns[6, i], columns[7, i], columns[8, i], columns[9, i],
            columns[10, i], columns[11, i], columns[12, i], columns[13, i], columns[14, i],
            columns[15, i], columns[16, i], columns[17, i], columns[18, i], columns[19, i],
            columns[20, i], columns[21, i], columns[22, i])


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _pose_terms(partial, x, b, j, w):
    """``partial`` plus the weighted position and orientation terms of d(x, b_j)."""
    dx = x[16] - b[16, j]
    dy = x[17] - b[17, j]
    dz = x[18] - b[18, j]
    dot = min(abs(x[19] * b[19, j] + x[20] * b[20, j] + x[21] * b[21, j] + x[22] * b[22, j]),
              1.0)
    return (partial + w[3] * math.sqrt(dx * dx + dy * dy + dz * dz)
            + w[4] * 2.0 * acos_unit(dot))


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _fast_cost(x, b, j, w):
    """d(x, b_j) and whether an arm joint differs by 2 pi or more.

    Only then does the wrap need a remainder (slow, and not vectorisable);
    ``cell_cost`` gives that case, and equals this one bit for bit otherwise.
    """
    joints = 0.0
    wide = 0
    for k in range(6):
        difference = abs(x[k] - b[k, j])
        wide += difference >= TWO_PI
        joints += TWO_PI - difference if difference > math.pi else difference
    fingers = abs(x[6] - b[6, j]) + abs(x[7] - b[7, j])
    velocities = 0.0
    for k in range(8, 16):
        velocities += abs(x[k] - b[k, j])
    partial = w[0] * joints + w[1] * fingers + w[2] * velocities
    return _pose_terms(partial, x, b, j, w), wide


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _lean_cost(x, b, j, w):
    """d(x, b_j) when the columns of ``LEAN_ZEROS`` are zero in both series.

    Those terms each add an exact zero to their sums, so leaving them out
    changes no bit of the result: this equals ``_fast_cost``'s cost.
    """
    fingers = abs(x[6] - b[6, j]) + abs(x[7] - b[7, j])
    velocities = (abs(x[8] - b[8, j]) + abs(x[9] - b[9, j]) + abs(x[10] - b[10, j])
                  + abs(x[11] - b[11, j]) + abs(x[12] - b[12, j]))
    return _pose_terms(w[1] * fingers + w[2] * velocities, x, b, j, w)


@njit(cache=True, nogil=True)
def lean_columns(lower, upper):
    """Whether a series with this envelope (23 values each) is zero in every
    column of ``LEAN_ZEROS``: then ``lean`` kernels apply to it."""
    for c in LEAN_ZEROS:
        if lower[c] != 0.0 or upper[c] != 0.0:
            return False
    return True


@njit(cache=True, nogil=True, error_model='numpy')
def cell_cost(x, b, j, w):
    """The per-sample distance of distance.py between x (a tuple from
    ``load_row``) and sample j of ``b`` (columns); ``w`` the 5 weights."""
    joints = 0.0
    for k in range(6):
        difference = abs(x[k] - b[k, j])
        if difference >= TWO_PI:
            difference = difference % TWO_PI
        joints += TWO_PI - difference if difference > math.pi else difference
    fingers = abs(x[6] - b[6, j]) + abs(x[7] - b[7, j])
    velocities = 0.0
    for k in range(8, 16):
        velocities += abs(x[k] - b[k, j])
    partial = w[0] * joints + w[1] * fingers + w[2] * velocities
    return _pose_terms(partial, x, b, j, w)


@njit(cache=True, nogil=True, error_model='numpy')
def row_costs(x, b, first, last, w, out, lean=False):
    """out[j] = d(x, b_j) for j in first..last (a loop the compiler vectorises).

    ``lean``: both series are zero in the columns of ``LEAN_ZEROS`` (travel
    features), whose terms are then skipped. Indexed by unsigned integers:
    numba wraps a negative signed index around the array's end, which would
    turn every load into a gather.
    """
    if lean:
        for j in range(first, last + 1):
            column = np.uint64(j)
            out[column] = _lean_cost(x, b, column, w)
        return
    wide = 0
    for j in range(first, last + 1):
        column = np.uint64(j)
        cost, far = _fast_cost(x, b, column, w)
        out[column] = cost
        wide += far
    if wide:
        for j in range(first, last + 1):
            out[j] = cell_cost(x, b, j, w)


@njit(cache=True, nogil=True, inline='always')
def weight_tuple(weights):
    return (weights[0], weights[1], weights[2], weights[3], weights[4])


@njit(cache=True, nogil=True, error_model='numpy')
def dtw_columns(a, b, weights, radius, cutoff, future, block, lean=False):
    """Cumulative DTW cost of series ``a`` (23, n) and ``b`` (23, m), stored column by column.

    Returns the cost if it is at most ``cutoff``, else infinity.
    ``future[i, j // block]`` (shape (n, ceil(m / block))) is a lower bound
    of what any warping path still costs after its cell (i, j), not counting
    that cell (0 after the last one); zeros are always valid. ``lean``: both
    series are zero in the columns of ``LEAN_ZEROS`` (``lean_columns``).
    """
    n = a.shape[1]
    m = b.shape[1]
    if n == 0 or m == 0:
        return np.inf
    if block < 1 or future.shape[0] < n or future.shape[1] * block < m:
        raise ValueError('future needs a row per sample of a and a column per block of b')
    w = weight_tuple(weights)
    lo, hi = band_limits(n, m, radius)
    # A cell survives only if it can still end under the cutoff.
    relaxed = cutoff + BOUND_SLACK * (abs(cutoff) + 1.0)
    # Rows i-1 and i, column j at index j + 1; index 0 stays infinite (the
    # cell left of column 0), so that no index is ever negative.
    previous = np.full(m + 1, np.inf)
    current = np.full(m + 1, np.inf)
    costs = np.empty(m)
    previous_first = 0  # row i-1's survivors lie in previous_first..previous_last
    previous_last = -1
    for i in range(n):
        x = load_row(a, i)
        stop = hi[i]
        first = -1
        last = -1
        if i == 0:
            left = 0.0  # as if a cell left of (0, 0) cost nothing
            tail = 0
        else:
            # Columns left of the row above's first survivor, or right of
            # its last but one, have no surviving neighbour above or
            # diagonally; of the latter, only a surviving left neighbour
            # reaches them (the tail, below).
            start = max(lo[i], previous_first)
            reach = min(stop, previous_last + 1)
            left = np.inf
            tail = max(start, reach + 1)
            if start <= reach:
                row_costs(x, b, start, reach, w, costs, lean)
                first, last, left = _row_from_above(previous, current, costs, start, reach,
                                                    future[i], block, relaxed)
        # The tail: reached from the left only, a few columns at a time.
        chunk = CHUNK
        j = tail
        while j <= stop and left < np.inf:
            chunk_stop = min(stop, j + chunk - 1)
            chunk *= 2
            row_costs(x, b, j, chunk_stop, w, costs, lean)
            column_block = j // block
            next_block = (column_block + 1) * block
            still = future[i, column_block]
            while j <= chunk_stop:
                if j == next_block:
                    column_block += 1
                    next_block += block
                    still = future[i, column_block]
                value = left + costs[j]
                if value + still > relaxed:
                    value = np.inf
                current[j + 1] = value
                left = value
                if value == np.inf:
                    break
                if first < 0:
                    first = j
                last = j
                j += 1
        if first < 0:
            return np.inf
        # Make the next row see infinity just outside this row's survivors.
        current[first] = np.inf
        if last + 1 < m:
            current[last + 2] = np.inf
        previous_first = first
        previous_last = last
        previous, current = current, previous
    if previous_last != m - 1:
        return np.inf
    total = previous[m]
    return total if total <= cutoff else np.inf


@njit(cache=True, nogil=True, inline='always', error_model='numpy')
def _row_from_above(previous, current, costs, start, reach, future, block, relaxed):
    """Cells start..reach of a row whose row above survives in start-1..reach-1.

    D[j] = cost[j] + min(D[j-1], above[j], above[j-1]), written as
    min(D[j-1] + cost[j], min(above[j], above[j-1]) + cost[j]): exactly the
    same, as rounding is monotone, and the second part does not wait on the
    cell before. A cell whose value plus the bound of what must follow
    exceeds the cutoff is stored as infinity; the chain along the row goes
    on with its value, which is a real path's cost (any value computed is,
    and those on the cheapest path are exact, so the result is too).
    Returns the first and last surviving columns (-1 if none) and the
    stored value of the last cell.
    """
    first = -1
    last = -1
    left = np.inf
    j = start
    while j <= reach:
        number = j // block
        block_stop = min(reach, (number + 1) * block - 1)
        limit = relaxed - future[number]
        for column in range(j, block_stop + 1):
            here = np.uint64(column + 1)
            cost = costs[here - np.uint64(1)]
            left = min(left + cost, min(previous[here], previous[here - np.uint64(1)]) + cost)
            keep = left <= limit
            current[here] = left if keep else np.inf
            last = column if keep else last
            first = column if keep and first < 0 else first
        j = block_stop + 1
    return first, last, current[reach + 1]


@njit(cache=True, nogil=True)
def dtw_kernel(a, b, weights, radius, cutoff):
    """Cumulative DTW cost of feature rows ``a`` (n, 23) and ``b`` (m, 23).

    Returns the cost if it is at most ``cutoff``, else infinity.
    """
    m = b.shape[0]
    lean = True
    for c in LEAN_ZEROS:
        lean = lean and not (a[:, c].any() or b[:, c].any())
    return dtw_columns(np.ascontiguousarray(a.T), np.ascontiguousarray(b.T), weights, radius,
                       cutoff, np.zeros((a.shape[0], 1)), max(m, 1), lean)


def columns_of(features: np.ndarray) -> np.ndarray:
    """A series stored column by column (23, n), as the kernels take it."""
    return np.ascontiguousarray(np.asarray(features, dtype=np.float64).T)


def dtw_distance(features_a: np.ndarray, features_b: np.ndarray,
                 weights: DistanceWeights = DistanceWeights(), band=None,
                 cutoff: float = INFINITY) -> float:
    """Cumulative DTW cost between two feature series (compiled kernel)."""
    a = np.ascontiguousarray(features_a, dtype=np.float64)
    b = np.ascontiguousarray(features_b, dtype=np.float64)
    radius = band_radius(a.shape[0], b.shape[0], band)
    return float(dtw_kernel(a, b, weights.as_array(), radius, float(cutoff)))


def dtw_reference(features_a: np.ndarray, features_b: np.ndarray,
                  weights: DistanceWeights = DistanceWeights(), band=None) -> float:
    """Plain-numpy DTW on the full cost matrix: the reference the tests trust."""
    costs = cost_matrix(features_a, features_b, weights)
    n, m = costs.shape
    if n == 0 or m == 0:
        return INFINITY
    radius = band_radius(n, m, band)
    lo, hi = band_limits(n, m, radius)
    inside = np.zeros((n, m), dtype=bool)
    for i in range(n):
        inside[i, lo[i]:hi[i] + 1] = True
    total = np.full((n + 1, m + 1), INFINITY)
    total[0, 0] = 0.0
    for i in range(n):
        for j in range(m):
            if inside[i, j]:
                total[i + 1, j + 1] = costs[i, j] + min(total[i, j + 1], total[i + 1, j], total[i, j])
    return float(total[n, m])
