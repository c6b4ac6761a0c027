"""The study's temporal-bins baseline.

Each demonstration is averaged into a fixed number of equal time bins and two
demonstrations are compared bin by bin with the per-sample distance. It
ignores how fast each part of a motion went, which is why DTW beat it: kept
selectable (``--method bins``) so users can see the difference.
"""
from __future__ import annotations

import numpy as np

from .distance import DistanceWeights, cost_matrix
from ..rotations import normalise_quaternions
from .features import ORIENTATION

DEFAULT_BINS = 10


def temporal_bins(features: np.ndarray, times: np.ndarray, n_bins: int = DEFAULT_BINS) -> np.ndarray:
    """Mean feature row of each of ``n_bins`` equal spans of time, shape (n_bins, 23).

    A bin that no sample falls in (a gap in the recording) takes the sample
    nearest its centre. Quaternions are averaged after aligning their signs
    with the first one (q and -q are one rotation) and renormalised.
    """
    if n_bins < 1:
        raise ValueError(f'n_bins must be >= 1, got {n_bins!r}')
    features = np.asarray(features, dtype=np.float64)
    times = np.asarray(times, dtype=np.float64)
    if features.shape[0] == 0:
        raise ValueError('cannot bin an empty demonstration')
    aligned = features.copy()
    signs = np.sign(aligned[:, ORIENTATION] @ aligned[0, ORIENTATION])
    signs[signs == 0] = 1.0
    aligned[:, ORIENTATION] *= signs[:, None]
    start, stop = times[0], times[-1]
    edges = np.linspace(start, stop, n_bins + 1)
    index = np.clip(np.searchsorted(edges, times, side='right') - 1, 0, n_bins - 1)
    binned = np.empty((n_bins, features.shape[1]))
    for b in range(n_bins):
        members = aligned[index == b]
        if members.shape[0]:
            binned[b] = members.mean(axis=0)
        else:
            centre = 0.5 * (edges[b] + edges[b + 1])
            binned[b] = aligned[int(np.argmin(np.abs(times - centre)))]
    binned[:, ORIENTATION] = normalise_quaternions(binned[:, ORIENTATION])
    return binned


def bins_distance(bins_a: np.ndarray, bins_b: np.ndarray,
                  weights: DistanceWeights = DistanceWeights()) -> float:
    """Mean per-sample distance between corresponding bins."""
    if bins_a.shape != bins_b.shape:
        raise ValueError(f'bin counts differ: {bins_a.shape[0]} and {bins_b.shape[0]}')
    return float(np.mean(np.diag(cost_matrix(bins_a, bins_b, weights))))
