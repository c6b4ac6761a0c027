"""The stored primitives against the motion since a possible start of a part, kept up to date.

A live part may begin at any of a few recent samples (the motion's
proposals). For each such start an ``Alignment`` holds, per stored
primitive, the last column of the open-ended DTW matrix (``open_dtw.
extend_columns``), so a new sample costs one pass over the stored rows
whatever the part's length. From it come, at every sample since the start:

* the per-label cost of the samples so far as a *whole* stored primitive
  (what the segmentation's search charges a part: the raw DTW cost, the
  classifier's distance times the two lengths, with the same stretch limit);
* the per-label cost and distance of the samples so far as the *beginning*
  of a stored primitive (its best prefix), and how far through it they are.

Features are those of the part's own first sample (they are relative to
it), compared every ``stride``-th sample, as the search compares them.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import List, Optional, Sequence

import numpy as np

from ..classify.features import features_from_samples
from ..segment.open_dtw import extend_columns, stack_features


@dataclass
class StoredSet:
    """The classifier's stored primitives as the live alignments use them (one snapshot)."""

    features: np.ndarray        # stacked rows, every stride-th of each primitive
    lengths: np.ndarray         # strided rows per primitive
    samples: np.ndarray         # samples per primitive (unstrided)
    labels: List[str]           # sorted distinct labels
    label_of: np.ndarray        # label index per primitive
    names: List[str]            # each primitive's label
    sources: List[str]
    end_position: np.ndarray    # (R, 3) the tool's travel from start to end
    end_rotation: np.ndarray    # (R, 4) the rotation from start to end (x, y, z, w)
    weights: np.ndarray
    stride: int

    @classmethod
    def of(cls, classifier, stride: int) -> 'StoredSet':
        stored = list(classifier.stored_)
        features, lengths = stack_features([p.features[::stride] for p in stored])
        names = [p.demo.label for p in stored]
        labels = sorted(set(names))
        index = {label: i for i, label in enumerate(labels)}
        return cls(features, lengths, np.array([len(p) for p in stored], dtype=np.float64),
                   labels, np.array([index[name] for name in names], dtype=np.int64), names,
                   [p.demo.source for p in stored],
                   np.array([p.features[-1, 16:19] for p in stored]).reshape(-1, 3),
                   np.array([p.features[-1, 19:23] for p in stored]).reshape(-1, 4),
                   classifier.weights.as_array(), stride)

    def __len__(self) -> int:
        return int(self.lengths.shape[0])


class Alignment:
    """The stored primitives aligned with the samples from ``start`` on (absolute index).

    ``lead`` rows of rest (the first sample, standing) go before them: a part
    cut in mid-motion then begins as the stored primitives do, with the rest
    they were recorded from.
    """

    def __init__(self, stored: StoredSet, start: int, stretch: float, feature_options,
                 lead: int = 0):
        self.stored = stored
        self.start = start
        self.lead = lead
        self.stretch = stretch
        self.options = replace(feature_options, drop_stale_first=False)
        self.columns = np.zeros(int(stored.lengths.sum()))
        self.rows = 0                  # strided rows aligned so far
        n_labels = len(stored.labels)
        self._whole: List[np.ndarray] = []   # per strided row: per-label cost as a whole primitive
        self.prefix = np.full(len(stored), np.inf)   # latest: each primitive's best prefix distance
        self.where = np.zeros(len(stored), dtype=np.int64)
        self._prefix_raw = np.full(len(stored), np.inf)
        self.samples = 0               # samples covered by the latest row
        self.travel = 0.0              # farthest the motion has gone from its start (m, see extend)
        self._n_labels = n_labels

    def extend(self, samples: np.ndarray) -> None:
        """Align the samples ``samples[start:]`` not aligned yet (``samples``: the stream's rows)."""
        stride = self.stored.stride
        lead = self.lead
        available = samples.shape[0] - self.start
        wanted = (lead + available - 1) // stride + 1 if available > 0 else 0
        if wanted <= self.rows or len(self.stored) == 0:
            return
        real = features_from_samples(samples[self.start:self.start + (wanted - 1) * stride + 1 - lead],
                                     self.options)
        if lead:
            rest = np.repeat(real[:1], lead, axis=0)
            rest[:, 8:16] = 0.0  # standing
            real = np.concatenate([rest, real])
        rows = np.ascontiguousarray(real[::stride][self.rows:wanted])
        self.travel = max(self.travel, float(travel(rows, self._first_fingers(samples),
                                                    self.stored.weights).max()))
        count = rows.shape[0]
        whole = np.empty((count, len(self.stored)))
        prefix = np.empty((count, len(self.stored)))
        where = np.empty((count, len(self.stored)), dtype=np.int64)
        extend_columns(self.stored.features, self.stored.lengths, self.columns, self.rows, rows,
                       self.stored.weights, self.stretch, whole, prefix, where)
        m = self.stored.samples
        strided = self.stored.lengths
        for q in range(count):
            j = self.rows + q
            n = j * stride + 1                       # samples of the part ending at this row
            comparable = (m <= self.stretch * n) & (n <= self.stretch * m)
            # As the search charges a part: its distance times the two lengths.
            cost = np.where(comparable, whole[q] / (strided + j + 1) * (n + m), np.inf)
            per_label = np.full(self._n_labels, np.inf)
            np.minimum.at(per_label, self.stored.label_of, cost)
            self._whole.append(per_label)
        self.rows = wanted
        # A distance per recording sample (see extend_columns: not per path).
        self.prefix = prefix[-1] / (2.0 * wanted)
        self.where = where[-1]
        self._prefix_raw = prefix[-1]
        self.samples = (wanted - 1) * stride + 1

    def _first_fingers(self, samples: np.ndarray) -> np.ndarray:
        return samples[self.start, 19:25:3]

    def whole_cost(self, end: int) -> Optional[np.ndarray]:
        """Per-label cost of samples [start, end) as one whole stored primitive (None: not aligned)."""
        n = end - self.start + self.lead
        if end - self.start < 1:
            return None
        row = (n - 1) // self.stored.stride
        return self._whole[row] if row < len(self._whole) else None

    def prefix_costs(self, exclude: int = -1) -> np.ndarray:
        """Per-label cost of the samples so far as the beginning of a stored primitive.

        The raw cost of the best prefix (its distance times the two lengths),
        comparable with ``whole_cost``; label ``exclude`` gets infinity.
        """
        # As whole_cost scales a whole primitive's: the distance over the
        # strided path times the unstrided lengths.
        strided = self.rows + self.where + 1
        cost = self._prefix_raw / strided * (self.samples + self.stored.stride * (self.where + 1))
        per_label = np.full(self._n_labels, np.inf)
        np.minimum.at(per_label, self.stored.label_of, cost)
        if exclude >= 0:
            per_label[exclude] = np.inf
        return per_label

    def nearest(self, k: int, exclude: int = -1) -> Sequence[int]:
        """The k stored primitives whose beginnings are nearest, nearest first (ties: lower index)."""
        distances = self.prefix
        if exclude >= 0:
            distances = np.where(self.stored.label_of == exclude, np.inf, distances)
        order = np.argsort(distances, kind='stable')
        order = [int(i) for i in order if np.isfinite(distances[i])]
        return order[:k]


def travel(rows: np.ndarray, first_fingers: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """How far each feature row is from the start, in the per-sample distance's metres.

    Joint angles, fingers, tool position and orientation (not velocities),
    weighted as ``distance.py`` weighs them: the evidence that the arm has
    done something since the start.
    """
    joints = np.abs(rows[:, 0:6]).sum(axis=1)
    fingers = np.abs(rows[:, 6:8] - first_fingers).sum(axis=1)
    position = np.linalg.norm(rows[:, 16:19], axis=1)
    turn = 2.0 * np.arccos(np.clip(np.abs(rows[:, 22]), 0.0, 1.0))
    return weights[0] * joints + weights[1] * fingers + weights[3] * position + weights[4] * turn
