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

from typing import Sequence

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
def _upper_threshold(query, arena, starts, lengths, weights, band, k, keys, items, size, lean):
    """An upper bound of the k-th distance (inf if fewer than k candidates),
    and how many narrow alignments it took.

    The candidates with the smallest envelope bounds (the heap's first) are
    aligned within the narrowest band that keeps the diagonal connected
    (inside the classifier's band, if any): a band only removes paths, so
    each cost is at least the candidate's DTW cost, bit for bit (every cell
    is the same sums, minimised over fewer of them), and the k-th smallest
    is at least the k-th distance.
    """
    n = query.shape[1]
    taken = min(size, UPPER_CANDIDATES)
    if taken < k:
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
        m = lengths[c]
        radius = band_radius_kernel(n, m, 0.0)
        wide = band_radius_kernel(n, m, band)
        if 0 <= wide < radius:
            radius = wide
        upper[t] = dtw_columns(query, _stored(arena, starts, lengths, c), weights, radius,
                               np.inf, nothing_after, max(m, 1), lean[c]) / (n + m)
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
    return upper[k - 1], taken


@njit(cache=True, nogil=True)
def knn_search(query, query_lower, query_upper, arena, starts, lengths, lowers, uppers,
               block_lowers, block_uppers, block_starts, block, count, excluded, k,
               weights, band, out_index, out_distance, counters, beyond):
    """The k nearest of the first ``count`` stored series; returns how many were found.

    ``query`` is (23, n), column by column, with its envelope (23 values).
    Stored series c is ``arena[starts[c]:][:23 * lengths[c]]`` as (23, m),
    its envelope ``lowers``/``uppers[23 c:][:23]``, its
    block envelopes (23, blocks) at ``block_starts[c]`` of the flat block
    arrays. Distances are DTW costs divided by n + m. ``band`` < 0 means no
    band. ``counters`` receives the figures named in ``COUNTERS``.
    ``beyond``: only the nearest at most this far are wanted (inf: the k
    nearest, however far): fewer than k may come back, and the first upper
    bound of the k-th distance is not needed (the mirrored search of
    ``classifier.py`` gives the direct one's k-th: nothing farther can
    enter the k nearest of the two).

    Best first: the candidate with the smallest bound known is taken next.
    Taken for the first time, it gets its coarse bound, and is aligned at
    once if that is still the smallest bound known, else waits again with it.
    From the start, an upper bound of the k-th distance (``_upper_threshold``)
    prunes and cuts off as the k-th best will once known.
    """
    n = query.shape[1]
    bounds = np.empty(count)
    longest = 1
    candidates = 0
    for c in range(count):
        if not excluded[c]:
            longest = max(longest, lengths[c])
    scratch = np.empty(max(n, longest))
    future = np.empty((n, (longest + block - 1) // block))
    # Whether query and candidate are both zero where travel features are
    # (the kernels then skip those terms: the same results, to the bit).
    lean = np.zeros(count, dtype=np.bool_)
    query_lean = lean_columns(query_lower, query_upper)
    for c in range(count):
        if excluded[c]:
            continue
        candidates += 1
        m = lengths[c]
        lower = lowers[N_FEATURES * c:N_FEATURES * (c + 1)]
        upper = uppers[N_FEATURES * c:N_FEATURES * (c + 1)]
        lean[c] = query_lean and lean_columns(lower, upper)
        bounds[c] = envelope_bound(query, _stored(arena, starts, lengths, c), lower, upper,
                                   weights, scratch, lean[c]) / (n + m)
    # One heap holds every candidate: c, keyed by its envelope bound, until
    # taken; then count + c, keyed by its coarse bound, if it has to wait.
    keys = np.empty(2 * max(candidates, 1))
    items = np.empty(2 * max(candidates, 1), dtype=np.int64)
    # Not a literal 0: numba would compile every function these go to once
    # more, for the literal (half a second on an empty cache).
    size = np.int64(0)
    for c in range(count):
        if not excluded[c]:
            size = _heap_push(keys, items, size, bounds[c], c)
    found = np.int64(0)
    if beyond < np.inf:
        upper, narrow = beyond, 0
    else:
        upper, narrow = _upper_threshold(query, arena, starts, lengths, weights, band, k, keys,
                                         items, size, lean)
    threshold = upper * (1.0 + SLACK) + SLACK * 1e-3
    visited = 0
    pruned_reverse = 0
    pruned_coarse = 0
    abandoned = 0
    aligned = 0
    tried = 0
    while size > 0 and keys[0] <= threshold:
        # The smallest bound known; every other is at least as large.
        c = items[0]
        size = _heap_pop(keys, items, size)
        fresh = c < count
        if not fresh:
            c -= count
        m = lengths[c]
        length = n + m
        stored = _stored(arena, starts, lengths, c)
        radius = band_radius_kernel(n, m, band)
        if fresh:
            visited += 1
            if envelope_bound(stored, query, query_lower, query_upper, weights,
                              scratch, lean[c]) / length > threshold:
                pruned_reverse += 1
                continue
        lower_bound = _coarse(query, stored, block_lowers, block_uppers, block_starts[c],
                              block, weights, radius, future, lean[c])
        if lower_bound / length > threshold:
            pruned_coarse += 1
            continue
        if fresh and size > 0 and lower_bound / length > keys[0]:
            size = _heap_push(keys, items, size, lower_bound / length, count + c)
            continue
        # Align under a cutoff a little above the bound first, raising it
        # after each miss: a tight cutoff prunes most cells, and the cost
        # is exact whenever it comes in under the cutoff.
        limit = threshold * length
        guess = lower_bound * FIRST_GUESS if lower_bound > 0.0 and limit == np.inf else limit
        while True:
            cutoff = min(guess, limit)
            tried += 1
            cost = dtw_columns(query, stored, weights, radius, cutoff, future, block, lean[c])
            if cost < np.inf or cutoff >= limit:
                break
            guess *= GROWTH
        if cost == np.inf:
            abandoned += 1
            continue
        aligned += 1
        found = _insert(cost / length, c, found, k, out_index, out_distance)
        if found == k:
            threshold = min(threshold, out_distance[k - 1] * (1.0 + SLACK) + SLACK * 1e-3)
    counters[0] = candidates
    counters[1] = candidates - visited
    counters[2] = pruned_reverse
    for position in range(size):  # left waiting on a coarse bound too high
        if items[position] >= count:
            pruned_coarse += 1
    counters[3] = pruned_coarse
    counters[4] = abandoned
    counters[5] = aligned
    counters[6] = tried
    counters[7] = narrow
    return found


def search(snapshot: Snapshot, query_features: np.ndarray, k: int, weights: np.ndarray, band,
           exclude: Sequence[int] = (), beyond: float = np.inf):
    """Run ``knn_search`` on a snapshot: (indices, distances, counters dict).

    ``beyond``: leave out what is farther (see ``knn_search``).
    """
    excluded = np.zeros(snapshot.count, dtype=np.bool_)
    excluded[list(exclude)] = True
    query = columns_of(query_features)
    query_lower = np.empty(N_FEATURES)
    query_upper = np.empty(N_FEATURES)
    envelope(query, query_lower, query_upper)
    out_index = np.empty(k, dtype=np.int64)
    out_distance = np.empty(k)
    counters = np.zeros(len(COUNTERS), dtype=np.int64)
    found = knn_search(query, query_lower, query_upper, snapshot.arena, snapshot.starts,
                       snapshot.lengths, snapshot.lowers, snapshot.uppers,
                       snapshot.block_lowers, snapshot.block_uppers, snapshot.block_starts,
                       snapshot.block, snapshot.count, excluded, k, weights,
                       -1.0 if band is None else float(band), out_index, out_distance, counters,
                       float(beyond))
    return (out_index[:found], out_distance[:found],
            dict(zip(COUNTERS, (int(c) for c in counters))))
