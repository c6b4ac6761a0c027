"""Dynamic time warping under the study's per-sample distance.

DTW(a, b) is the minimal cumulative cost of a monotone path of cells (i, j)
from (0, 0) to (n-1, m-1), each step moving by (1, 0), (0, 1) or (1, 1):

    D[i, j] = d(a_i, b_j) + min(D[i-1, j], D[i, j-1], D[i-1, j-1])

(The 2016 tool added the neighbours' *local* costs, which is not DTW.)

An optional Sakoe-Chiba band keeps the path within ``radius`` samples of the
diagonal that joins the two corners, so series of different lengths still
align end to end. The compiled kernel keeps two rows, O(m) memory, and can
abandon early: once every cell of a row exceeds ``cutoff`` no path can finish
below it, and it returns infinity.
"""
from __future__ import annotations

import math

import numpy as np

from ._numba import njit
from .distance import DistanceWeights, cost_matrix

INFINITY = np.inf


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


@njit(cache=True)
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


@njit(cache=True, inline='always')
def _sample_cost(a, i, b, j, weights):
    """The per-sample distance of distance.py, one pair of rows."""
    two_pi = 2.0 * math.pi
    joints = 0.0
    for k in range(6):
        difference = abs(a[i, k] - b[j, k]) % two_pi
        if difference > math.pi:
            difference = two_pi - difference
        joints += difference
    fingers = abs(a[i, 6] - b[j, 6]) + abs(a[i, 7] - b[j, 7])
    velocities = 0.0
    for k in range(8, 16):
        velocities += abs(a[i, k] - b[j, k])
    dx = a[i, 16] - b[j, 16]
    dy = a[i, 17] - b[j, 17]
    dz = a[i, 18] - b[j, 18]
    dot = abs(a[i, 19] * b[j, 19] + a[i, 20] * b[j, 20] + a[i, 21] * b[j, 21] + a[i, 22] * b[j, 22])
    if dot > 1.0:
        dot = 1.0
    return (weights[0] * joints + weights[1] * fingers + weights[2] * velocities
            + weights[3] * math.sqrt(dx * dx + dy * dy + dz * dz)
            + weights[4] * 2.0 * math.acos(dot))


@njit(cache=True)
def dtw_kernel(a, b, weights, radius, cutoff):
    """Cumulative DTW cost of feature rows ``a`` (n, 23) and ``b`` (m, 23).

    Returns infinity when the cost is certain to exceed ``cutoff``.
    """
    n = a.shape[0]
    m = b.shape[0]
    if n == 0 or m == 0:
        return np.inf
    lo, hi = band_limits(n, m, radius)
    previous = np.full(m, np.inf)  # row i-1 (row -1: all infinite)
    current = np.full(m, np.inf)   # row i, written in place of row i-2
    for i in range(n):
        start = lo[i]
        stop = hi[i]
        # The cell left of the band is read as a neighbour: it must be infinite.
        if start > 0:
            current[start - 1] = np.inf
        row_minimum = np.inf
        for j in range(start, stop + 1):
            if i == 0 and j == 0:
                best = 0.0
            else:
                best = previous[j]
                if j > 0:
                    if previous[j - 1] < best:
                        best = previous[j - 1]
                    if current[j - 1] < best:
                        best = current[j - 1]
            value = best + _sample_cost(a, i, b, j, weights)
            current[j] = value
            if value < row_minimum:
                row_minimum = value
        # Every path crosses every row and costs only grow: abandon.
        if row_minimum > cutoff:
            return np.inf
        # The next row reads this one up to its own band's end; cells past
        # this row's band still hold row i-2 and must read as infinite.
        if i + 1 < n:
            for j in range(stop + 1, hi[i + 1] + 1):
                current[j] = np.inf
        previous, current = current, previous
    return previous[m - 1]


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
