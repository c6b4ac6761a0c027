"""Open-ended DTW: one stored primitive against every prefix of a recording.

The segmenter needs the classifier's distance between a stored primitive
``b`` (m rows) and every candidate segment ``a[0:e]`` of a recording that
starts at a given sample, for many ends ``e``. DTW with the recording's end
left open gives them all in one pass: filling the cumulative cost matrix row
by row over the stored primitive,

    D[i, j] = d(b_i, a_j) + min(D[i-1, j], D[i, j-1], D[i-1, j-1]),  D[0, 0] = d(b_0, a_0)

its last row ``D[m-1, j]`` is the DTW cost between the whole primitive and
``a[0:j+1]``: exactly what ``dtw.dtw_kernel`` returns for that pair, so
``D[m-1, e-1] / (m + e)`` is the classifier's distance to the segment
``a[0:e]`` (no band: the classifier's default). The features ``a`` must be
those of the segment's own start (they are relative to it), so the caller
featurises the recording afresh from every start it tries.

The per-sample distance is written out here rather than imported from
dtw.py, whose internals are free to change; a test checks it against
``distance.cost_matrix``.
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit


@njit(cache=True, nogil=True, inline='always')
def _sample_cost(a, i, b, j, weights):
    """The per-sample distance of distance.py between rows a[i] and b[j]."""
    joints = 0.0
    for k in range(6):
        difference = abs(a[i, k] - b[j, k])
        if difference > math.pi:
            # Rare (unwrapped angles start-relative): fold into [0, pi].
            difference = difference % (2.0 * math.pi)
            if difference > math.pi:
                difference = 2.0 * math.pi - difference
        joints += difference
    fingers = abs(a[i, 6] - b[j, 6]) + abs(a[i, 7] - b[j, 7])
    velocities = 0.0
    for k in range(8, 16):
        velocities += abs(a[i, k] - b[j, k])
    dx = a[i, 16] - b[j, 16]
    dy = a[i, 17] - b[j, 17]
    dz = a[i, 18] - b[j, 18]
    dot = abs(a[i, 19] * b[j, 19] + a[i, 20] * b[j, 20] + a[i, 21] * b[j, 21]
              + a[i, 22] * b[j, 22])
    if dot > 1.0:
        dot = 1.0
    return (weights[0] * joints + weights[1] * fingers + weights[2] * velocities
            + weights[3] * math.sqrt(dx * dx + dy * dy + dz * dz)
            + weights[4] * 2.0 * math.acos(dot))


@njit(cache=True, nogil=True)
def open_end_costs(stored, recording, weights, length):
    """DTW cost of all of ``stored`` against ``recording[0:e]`` for e = 1..length.

    ``stored`` (m, 23) and ``recording`` (L, 23) are feature rows; only the
    first ``length`` (<= L) rows of the recording are used. Returns an array
    of ``length`` costs, entry e-1 for the prefix of e rows.
    """
    m = stored.shape[0]
    n = min(length, recording.shape[0])
    out = np.full(length, np.inf)
    if m == 0 or n == 0:
        return out
    previous = np.empty(n)
    current = np.empty(n)
    # Row 0: the first stored row against a growing prefix, a horizontal run.
    total = 0.0
    for j in range(n):
        total += _sample_cost(stored, 0, recording, j, weights)
        previous[j] = total
    for i in range(1, m):
        current[0] = previous[0] + _sample_cost(stored, i, recording, 0, weights)
        for j in range(1, n):
            best = previous[j]
            if previous[j - 1] < best:
                best = previous[j - 1]
            if current[j - 1] < best:
                best = current[j - 1]
            current[j] = best + _sample_cost(stored, i, recording, j, weights)
        previous, current = current, previous
    for j in range(n):
        out[j] = previous[j]
    return out


@njit(cache=True, nogil=True)
def open_end_costs_slope(stored, recording, weights, length):
    """As ``open_end_costs``, with the path's slope kept between 1/2 and 2.

    Sakoe and Chiba's symmetric step pattern with slope constraint P = 1:

        g[i, j] = min(g[i-1, j-2] + 2 d[i, j-1] + d[i, j],
                      g[i-1, j-1] + 2 d[i, j],
                      g[i-2, j-1] + 2 d[i-1, j] + d[i, j]),   g[0, 0] = 2 d[0, 0]

    Every path weighs n + m in total, like the unconstrained one, but no
    stretch of one series can wait on a single sample of the other for more
    than one step: a stored primitive cannot swallow a whole other motion
    by resting through it. Prefixes shorter than half or longer than twice
    the stored primitive stay infinite.
    """
    m = stored.shape[0]
    n = min(length, recording.shape[0])
    out = np.full(length, np.inf)
    if m == 0 or n == 0:
        return out
    older = np.full(n, np.inf)      # g, row i-2
    previous = np.full(n, np.inf)   # g, row i-1
    current = np.full(n, np.inf)    # g, row i
    local_previous = np.zeros(n)    # d, row i-1
    local = np.zeros(n)             # d, row i
    for i in range(m):
        # Row i is reachable up to column 2i + 1 at most (slope <= 2).
        reach = min(n, 2 * i + 2)
        for j in range(reach):
            local[j] = _sample_cost(stored, i, recording, j, weights)
        for j in range(n):
            current[j] = np.inf
        if i == 0:
            current[0] = 2.0 * local[0]
        else:
            for j in range(1, reach):
                best = previous[j - 1] + 2.0 * local[j]
                if j >= 2:
                    candidate = previous[j - 2] + 2.0 * local[j - 1] + local[j]
                    if candidate < best:
                        best = candidate
                if i >= 2:
                    candidate = older[j - 1] + 2.0 * local_previous[j] + local[j]
                    if candidate < best:
                        best = candidate
                current[j] = best
        older, previous, current = previous, current, older
        local_previous, local = local, local_previous
    for j in range(n):
        out[j] = previous[j]
    return out


@njit(cache=True, nogil=True)
def open_end_distances(stored_features, stored_lengths, recording, weights, length, max_ratio,
                       slope=False):
    """Normalised distances (n_stored, length) of every stored primitive to every prefix.

    ``stored_features`` is the stored primitives' rows stacked, primitive r
    taking ``stored_lengths[r]`` rows. Entry [r, e-1] is the DTW cost of
    primitive r against ``recording[0:e]`` divided by (m_r + e): the
    classifier's distance. Prefixes longer than ``max_ratio`` times the
    primitive are not computed (left infinite): such a stretch is never the
    nearest match, and skipping them bounds the work. With ``slope`` the
    path's slope is constrained (``open_end_costs_slope``).
    """
    count = stored_lengths.shape[0]
    out = np.full((count, length), np.inf)
    offset = 0
    for r in range(count):
        m = stored_lengths[r]
        limit = length
        if max_ratio * m < length:
            limit = int(math.ceil(max_ratio * m))
        if limit > 0:
            if slope:
                costs = open_end_costs_slope(stored_features[offset:offset + m], recording,
                                             weights, limit)
            else:
                costs = open_end_costs(stored_features[offset:offset + m], recording, weights, limit)
            for j in range(limit):
                out[r, j] = costs[j] / (m + j + 1)
        offset += m
    return out


def stack_features(features_list):
    """Stored primitives' feature rows stacked into one array, and their lengths."""
    lengths = np.array([f.shape[0] for f in features_list], dtype=np.int64)
    if len(features_list) == 0:
        return np.empty((0, 23)), lengths
    return np.ascontiguousarray(np.concatenate(features_list, axis=0), dtype=np.float64), lengths


@njit(cache=True, nogil=True)
def extend_columns(stored_features, stored_lengths, columns, done, recording, weights,
                   max_ratio, full, prefix, where):
    """Grow the alignments of every stored primitive with a recording by new rows.

    The streaming form of ``open_end_costs``, with both ends open: ``columns``
    (the stored primitives' lengths summed) holds each stored primitive's
    last column ``D[:, j]`` of the cumulative cost matrix against the
    ``done`` recording rows seen so far (anything when ``done`` is 0), and is
    updated in place for each row of ``recording`` in turn. For new row q
    (recording row ``done + q``) and stored primitive r it writes

    * ``full[q, r]``: the DTW cost of all of r against the recording so far
      (``open_end_costs``'s entry: the last row of the matrix);
    * ``prefix[q, r]``: the cost of r's best prefix against the recording
      so far, ``min_i D[i, j]``, over the prefixes at most ``max_ratio`` times
      longer or shorter than the recording (as the segmentation compares
      parts); infinite when none is. It is not divided by the prefix's
      length: a stored primitive's long rest, cheap per sample, would then
      make any short beginning look like it;
    * ``where[q, r]``: that prefix's last row i (how far through r the
      recording has come).

    Each new row costs one pass over the stored rows, however long the
    recording already is.
    """
    count = stored_lengths.shape[0]
    for q in range(recording.shape[0]):
        j = done + q
        offset = 0
        for r in range(count):
            m = stored_lengths[r]
            if m == 0:
                full[q, r] = np.inf
                prefix[q, r] = np.inf
                where[q, r] = 0
                continue
            best = np.inf
            best_i = 0
            # Prefixes of i + 1 rows with (j + 1) / max_ratio <= i + 1 <= max_ratio (j + 1).
            shortest = -1
            longest = m
            if math.isfinite(max_ratio):
                shortest = int(math.ceil((j + 1) / max_ratio - 1e-9)) - 1
                longest = int(math.floor(max_ratio * (j + 1) + 1e-9)) - 1
            if j == 0:
                total = 0.0
                for i in range(m):
                    total += _sample_cost(stored_features, offset + i, recording, q, weights)
                    columns[offset + i] = total
                    if shortest <= i <= longest and total < best:
                        best = total
                        best_i = i
            else:
                diagonal = columns[offset]
                value = diagonal + _sample_cost(stored_features, offset, recording, q, weights)
                columns[offset] = value
                if shortest <= 0:
                    best = value
                below = value
                for i in range(1, m):
                    left = columns[offset + i]
                    step = left
                    if diagonal < step:
                        step = diagonal
                    if below < step:
                        step = below
                    value = step + _sample_cost(stored_features, offset + i, recording, q, weights)
                    diagonal = left
                    columns[offset + i] = value
                    below = value
                    if shortest <= i <= longest and value < best:
                        best = value
                        best_i = i
            full[q, r] = columns[offset + m - 1]
            prefix[q, r] = best
            where[q, r] = best_i
            offset += m
    return full
