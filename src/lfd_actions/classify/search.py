"""Exact k-nearest-neighbour search under DTW, with lower bounds.

The search returns exactly what comparing the query with every stored
demonstration would (the same neighbours, distances and order; ties go to
the lower stored index) but aligns few of them:

1. For every candidate, the envelope bound of ``bounds.py`` (from the
   candidate's envelope, computed once when it was stored), divided by
   n + m like the distance itself.
2. An upper bound of the k-th distance: the 8 candidates with the smallest
   bounds aligned within the narrowest band (a few cells per row), the
   k-th smallest of those costs. It stands for the k-th best until k
   distances are known.
3. Best first: the candidate with the smallest bound known is taken next
   (a heap). A candidate whose bound exceeds the k-th best (or its upper
   bound) cannot enter the k nearest, nor can any other: done.
4. A candidate taken for the first time is checked with the bound from its
   own side (its samples against the query's envelope), then with the
   coarse bound (the query against the envelopes of blocks of the
   candidate, computed when it was stored); if that is no longer the
   smallest bound known, it waits again with it. Otherwise it is aligned by
   the DTW kernel, with the coarse bound telling it what the rest of a path
   must still cost, and under a cutoff: the k-th best or its upper bound
   (a tight cutoff prunes most cells; the cost is exact whenever it comes
   in under the cutoff). With fewer than k candidates, there is no upper
   bound: the cutoff is then a guess above the coarse bound, raised after
   each miss.

The order only decides how much work is done: whatever it is, no candidate
that could be among the k nearest is skipped. Comparisons with the k-th
best carry a relative slack of 1e-9, so rounding in the bounds can only
make the search do more work, never skip a tie.

The series come from a ``store.Snapshot``.
"""
from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from .._numba import njit
from .bounds import coarse_bound, envelope, envelope_bound
from .dtw import band_radius_kernel, columns_of, dtw_columns, lean_columns
from .features import N_FEATURES
from .store import Snapshot

SLACK = 1e-9

# The first cutoff tried, as a multiple of the coarse bound, and its growth
# after each miss (only while no upper bound of the k-th distance is known).
FIRST_GUESS = 2.0
GROWTH = 2.0

# Candidates (those with the smallest envelope bounds) aligned at first
# within the narrowest band, for an upper bound of the k-th distance.
UPPER_CANDIDATES = 8

# counters of knn_search, in this order
COUNTERS = ('candidates', 'pruned_by_bound', 'pruned_by_reverse_bound',
            'pruned_by_coarse_bound', 'abandoned', 'aligned', 'alignments_tried',
            'narrow_alignments')
(CANDIDATES, PRUNED_BY_BOUND, PRUNED_BY_REVERSE_BOUND, PRUNED_BY_COARSE_BOUND, ABANDONED, ALIGNED, TRIED,
 NARROW) = range(len(COUNTERS))


class Query(NamedTuple):
    """The query as the kernels read it."""

    columns: np.ndarray  # (23, n), column by column
    lower: np.ndarray    # its envelope: 23 values
    upper: np.ndarray


class Stored(NamedTuple):
    """A snapshot's series as the kernels read them (``store.Snapshot`` without its Python parts)."""

    arena: np.ndarray
    starts: np.ndarray
    lengths: np.ndarray
    lowers: np.ndarray
    uppers: np.ndarray
    block_lowers: np.ndarray
    block_uppers: np.ndarray
    block_starts: np.ndarray
    block: int
    count: int

    @classmethod
    def of(cls, snapshot: Snapshot) -> 'Stored':
        return cls(snapshot.arena, snapshot.starts, snapshot.lengths, snapshot.lowers, snapshot.uppers,
                   snapshot.block_lowers, snapshot.block_uppers, snapshot.block_starts, snapshot.block,
                   snapshot.count)


class SearchOptions(NamedTuple):
    """What a search is asked for."""

    k: int
    weights: np.ndarray   # of the per-sample distance's terms
    band: float           # Sakoe-Chiba band, a fraction of the length; < 0: none
    beyond: float         # only the nearest at most this far (inf: the k nearest, however far)
    excluded: np.ndarray  # bool per stored series: left out


class Found(NamedTuple):
    """Where the search writes the k nearest, in order, and its counters."""

    index: np.ndarray     # (k,) int64
    distance: np.ndarray  # (k,)
    counters: np.ndarray  # (len(COUNTERS),) int64


@njit(cache=True, nogil=True)
def _insert(distance, index, found, k, out_index, out_distance):
    """Insert (distance, index) into the sorted k best; returns the new count."""
    if found == k:
        worst = k - 1
        if distance > out_distance[worst] or (distance == out_distance[worst]
                                               and index > out_index[worst]):
            return found
        position = worst
    else:
        position = found
        found += 1
    while position > 0 and (out_distance[position - 1] > distance
                            or (out_distance[position - 1] == distance
                                and out_index[position - 1] > index)):
        out_distance[position] = out_distance[position - 1]
        out_index[position] = out_index[position - 1]
        position -= 1
    out_distance[position] = distance
    out_index[position] = index
    return found


@njit(cache=True, nogil=True)
def _heap_push(keys, items, size, key, item):
    """Push onto a binary min-heap of (key, item) pairs; returns the new size."""
    position = size
    while position > 0:
        parent = (position - 1) // 2
        if keys[parent] < key or (keys[parent] == key and items[parent] < item):
            break
        keys[position] = keys[parent]
        items[position] = items[parent]
        position = parent
    keys[position] = key
    items[position] = item
    return size + 1


@njit(cache=True, nogil=True)
def _heap_pop(keys, items, size):
    """Remove the smallest pair (read it at index 0 first); returns the new size."""
    size -= 1
    key = keys[size]
    item = items[size]
    position = 0
    while True:
        child = 2 * position + 1
        if child >= size:
            break
        if child + 1 < size and (keys[child + 1] < keys[child] or (
                keys[child + 1] == keys[child] and items[child + 1] < items[child])):
            child += 1
        if key < keys[child] or (key == keys[child] and item < items[child]):
            break
        keys[position] = keys[child]
        items[position] = items[child]
        position = child
    keys[position] = key
    items[position] = item
    return size


@njit(cache=True, nogil=True)
def _stored(arena, starts, lengths, c):
    m = lengths[c]
    return arena[starts[c]:starts[c] + N_FEATURES * m].reshape((N_FEATURES, m))


@njit(cache=True, nogil=True)
def _coarse(query, stored, block_lowers, block_uppers, first, block, weights, radius, future,
            lean):
    blocks = (stored.shape[1] + block - 1) // block
    return coarse_bound(
        query, stored,
        block_lowers[first:first + N_FEATURES * blocks].reshape((N_FEATURES, blocks)),
        block_uppers[first:first + N_FEATURES * blocks].reshape((N_FEATURES, blocks)),
        block, weights, radius, future, lean)


@njit(cache=True, nogil=True)
def _upper_threshold(query, stored, options, keys, items, size, lean):
    """An upper bound of the k-th distance (inf if fewer than k candidates),
    and how many narrow alignments it took.

    The candidates with the smallest envelope bounds (the heap's first) are
    aligned within the narrowest band that keeps the diagonal connected
    (inside the classifier's band, if any): a band only removes paths, so
    each cost is at least the candidate's DTW cost, bit for bit (every cell
    is the same sums, minimised over fewer of them), and the k-th smallest
    is at least the k-th distance.
    """
    n = query.columns.shape[1]
    taken = min(size, UPPER_CANDIDATES)
    if taken < options.k:
        return np.inf, 0
    popped_keys = np.empty(taken)
    popped_items = np.empty(taken, dtype=np.int64)
    upper = np.empty(taken)
    nothing_after = np.zeros((n, 1))
    for t in range(taken):
        popped_keys[t] = keys[0]
        popped_items[t] = items[0]
        size = _heap_pop(keys, items, size)
    for t in range(taken):
        c = popped_items[t]
        m = stored.lengths[c]
        radius = band_radius_kernel(n, m, 0.0)
        wide = band_radius_kernel(n, m, options.band)
        if 0 <= wide < radius:
            radius = wide
        upper[t] = dtw_columns(query.columns, _stored(stored.arena, stored.starts, stored.lengths, c),
                               options.weights, radius, np.inf, nothing_after, max(m, 1), lean[c]) / (n + m)
        size = _heap_push(keys, items, size, popped_keys[t], c)
    # Insertion sort: at most UPPER_CANDIDATES values (numba's sort would add
    # about two seconds to the first compilation).
    for t in range(1, taken):
        value = upper[t]
        position = t
        while position > 0 and upper[position - 1] > value:
            upper[position] = upper[position - 1]
            position -= 1
        upper[position] = value
    return upper[options.k - 1], taken


@njit(cache=True, nogil=True)
def _longest(stored, excluded):
    """The longest candidate's length (at least 1)."""
    longest = 1
    for c in range(stored.count):
        if not excluded[c]:
            longest = max(longest, stored.lengths[c])
    return longest


@njit(cache=True, nogil=True)
def _envelope_bounds(query, stored, options, scratch):
    """Step 1: every candidate's envelope bound (divided by n + m), whether it is lean, and how many there are.

    Lean: query and candidate are both zero where travel features are (the
    kernels then skip those terms: the same results, to the bit).
    """
    n = query.columns.shape[1]
    bounds = np.empty(stored.count)
    lean = np.zeros(stored.count, dtype=np.bool_)
    query_lean = lean_columns(query.lower, query.upper)
    candidates = 0
    for c in range(stored.count):
        if options.excluded[c]:
            continue
        candidates += 1
        lower = stored.lowers[N_FEATURES * c:N_FEATURES * (c + 1)]
        upper = stored.uppers[N_FEATURES * c:N_FEATURES * (c + 1)]
        lean[c] = query_lean and lean_columns(lower, upper)
        bounds[c] = envelope_bound(query.columns, _stored(stored.arena, stored.starts, stored.lengths, c),
                                   lower, upper, options.weights, scratch, lean[c]) / (n + stored.lengths[c])
    return bounds, lean, candidates


@njit(cache=True, nogil=True)
def _candidate_heap(bounds, excluded, candidates):
    """One heap for every candidate: c, keyed by its envelope bound, until taken;
    then count + c, keyed by its coarse bound, if it has to wait."""
    keys = np.empty(2 * max(candidates, 1))
    items = np.empty(2 * max(candidates, 1), dtype=np.int64)
    # Not a literal 0: numba would compile every function these go to once
    # more, for the literal (half a second on an empty cache).
    size = np.int64(0)
    for c in range(len(bounds)):
        if not excluded[c]:
            size = _heap_push(keys, items, size, bounds[c], c)
    return keys, items, size


@njit(cache=True, nogil=True)
def _with_slack(distance):
    """A distance raised by the relative slack: what still counts as a tie."""
    return distance * (1.0 + SLACK) + SLACK * 1e-3


@njit(cache=True, nogil=True)
def _align_under_cutoff(query_columns, series, weights, radius, limit, lower_bound, future, block, lean,
                        counters):
    """Step 4's alignment: the DTW cost if under ``limit`` (inf otherwise).

    Under a cutoff a little above the bound first (when no better cutoff is
    known), raised after each miss: a tight cutoff prunes most cells, and the
    cost is exact whenever it comes in under the cutoff.
    """
    guess = lower_bound * FIRST_GUESS if lower_bound > 0.0 and limit == np.inf else limit
    while True:
        cutoff = min(guess, limit)
        counters[TRIED] += 1
        cost = dtw_columns(query_columns, series, weights, radius, cutoff, future, block, lean)
        if cost < np.inf or cutoff >= limit:
            return cost
        guess *= GROWTH


@njit(cache=True, nogil=True)
def knn_search(query, stored, options, found):
    """The k nearest of the stored series; returns how many were found.

    ``query`` (a ``Query``) is (23, n), column by column, with its envelope
    (23 values). ``stored`` (a ``Stored``) holds series c as
    ``arena[starts[c]:][:23 * lengths[c]]`` (23, m), its envelope
    ``lowers``/``uppers[23 c:][:23]``, its block envelopes (23, blocks) at
    ``block_starts[c]`` of the flat block arrays. ``options`` (a
    ``SearchOptions``): ``k``, the ``weights``, the ``band`` (< 0: none),
    the series ``excluded``, and ``beyond``: only the nearest at most this
    far are wanted (inf: the k nearest, however far): fewer than k may come
    back, and the first upper bound of the k-th distance is not needed (the
    mirrored search of ``classifier.py`` gives the direct one's k-th:
    nothing farther can enter the k nearest of the two). Distances are DTW
    costs divided by n + m; ``found`` (a ``Found``) receives the nearest, in
    order, and the figures named in ``COUNTERS``.

    Best first: the candidate with the smallest bound known is taken next.
    Taken for the first time, it gets its coarse bound, and is aligned at
    once if that is still the smallest bound known, else waits again with it.
    From the start, an upper bound of the k-th distance (``_upper_threshold``)
    prunes and cuts off as the k-th best will once known.
    """
    n = query.columns.shape[1]
    count, block, k = stored.count, stored.block, options.k
    longest = _longest(stored, options.excluded)
    scratch = np.empty(max(n, longest))
    future = np.empty((n, (longest + block - 1) // block))
    bounds, lean, candidates = _envelope_bounds(query, stored, options, scratch)
    keys, items, size = _candidate_heap(bounds, options.excluded, candidates)
    counters = found.counters
    counters[:] = 0
    counters[CANDIDATES] = candidates
    counters[PRUNED_BY_BOUND] = candidates  # less each one visited
    if options.beyond < np.inf:
        upper, narrow = options.beyond, 0
    else:
        upper, narrow = _upper_threshold(query, stored, options, keys, items, size, lean)
    counters[NARROW] = narrow
    threshold = _with_slack(upper)
    nearest = np.int64(0)
    while size > 0 and keys[0] <= threshold:
        # The smallest bound known; every other is at least as large.
        c = items[0]
        size = _heap_pop(keys, items, size)
        fresh = c < count
        if not fresh:
            c -= count
        m = stored.lengths[c]
        length = n + m
        series = _stored(stored.arena, stored.starts, stored.lengths, c)
        radius = band_radius_kernel(n, m, options.band)
        if fresh:
            counters[PRUNED_BY_BOUND] -= 1
            if envelope_bound(series, query.columns, query.lower, query.upper, options.weights,
                              scratch, lean[c]) / length > threshold:
                counters[PRUNED_BY_REVERSE_BOUND] += 1
                continue
        lower_bound = _coarse(query.columns, series, stored.block_lowers, stored.block_uppers,
                              stored.block_starts[c], block, options.weights, radius, future, lean[c])
        if lower_bound / length > threshold:
            counters[PRUNED_BY_COARSE_BOUND] += 1
            continue
        if fresh and size > 0 and lower_bound / length > keys[0]:
            size = _heap_push(keys, items, size, lower_bound / length, count + c)
            continue
        cost = _align_under_cutoff(query.columns, series, options.weights, radius, threshold * length,
                                   lower_bound, future, block, lean[c], counters)
        if cost == np.inf:
            counters[ABANDONED] += 1
            continue
        counters[ALIGNED] += 1
        nearest = _insert(cost / length, c, nearest, k, found.index, found.distance)
        if nearest == k:
            threshold = min(threshold, _with_slack(found.distance[k - 1]))
    for position in range(size):  # left waiting on a coarse bound too high
        if items[position] >= count:
            counters[PRUNED_BY_COARSE_BOUND] += 1
    return nearest


def search(snapshot: Snapshot, query_features: np.ndarray, k: int, weights: np.ndarray, band,
           exclude: Sequence[int] = (), beyond: float = np.inf):
    """Run ``knn_search`` on a snapshot: (indices, distances, counters dict).

    ``beyond``: leave out what is farther (see ``knn_search``).
    """
    excluded = np.zeros(snapshot.count, dtype=np.bool_)
    excluded[list(exclude)] = True
    columns = columns_of(query_features)
    query = Query(columns, np.empty(N_FEATURES), np.empty(N_FEATURES))
    envelope(columns, query.lower, query.upper)
    options = SearchOptions(k, weights, -1.0 if band is None else float(band), float(beyond), excluded)
    found = Found(np.empty(k, dtype=np.int64), np.empty(k), np.zeros(len(COUNTERS), dtype=np.int64))
    count = knn_search(query, Stored.of(snapshot), options, found)
    return (found.index[:count], found.distance[:count],
            dict(zip(COUNTERS, (int(c) for c in found.counters))))
