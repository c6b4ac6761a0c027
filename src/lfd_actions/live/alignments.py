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
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..classify.features import (FINGER_ANGLES, FINGER_OPENING, MINIMUM_STEP, N_FEATURES,
                                 ORIENTATION, POSITION, TOOL_VELOCITY, TRAVEL_VELOCITY_SECONDS,
                                 start_frame_angle)
from ..rotations import normalise_quaternions, quaternion_conjugate, quaternion_multiply, rot_z, z_turn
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
    interval: float               # the stored primitives' typical time between samples (s)
    _order: np.ndarray = None     # primitives sorted by label, and where each label begins
    _firsts: np.ndarray = None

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
                   classifier.weights.as_array(), stride, _typical_interval(stored))

    def __len__(self) -> int:
        return int(self.lengths.shape[0])

    def per_label(self, values: np.ndarray) -> np.ndarray:
        """The smallest of ``values`` (one per primitive) for each label."""
        if self._order is None:
            self._order = np.argsort(self.label_of, kind='stable')
            self._firsts = np.searchsorted(self.label_of[self._order], np.arange(len(self.labels)))
        return np.minimum.reduceat(values[self._order], self._firsts)


def _typical_interval(stored) -> float:
    gaps = [float(np.median(np.diff(p.times))) for p in stored if p.times.shape[0] > 1]
    return float(np.median(gaps)) if gaps else 0.025


def start_features(first: np.ndarray, options) -> 'StartFeatures':
    """Incremental feature rows from ``first`` on, in the representation ``options`` names."""
    if options.kind == 'travel':
        return StartTravel(first)
    return StartFeatures(first, options)


def carried_end(start: np.ndarray, end_position: np.ndarray, end_rotation: np.ndarray,
                options) -> Tuple[np.ndarray, np.ndarray]:
    """Where a stored primitive's end lies when its motion starts at sample ``start``.

    ``end_position`` and ``end_rotation`` are the primitive's last feature
    row's travel and turn (relative to its own start); the result is the
    tool position (m) and orientation (x, y, z, w) in the base frame. Travel
    features are in the start's frame (x away from the base): they are
    turned into this start's frame, so a push carried elsewhere still goes
    where the arm points.
    """
    position = start[25:28]
    orientation = normalise_quaternions(start[28:32][None, :].copy())[0]
    if options.kind != 'travel':
        return position + end_position, quaternion_multiply(orientation, end_rotation)
    angle = start_frame_angle(position)
    turn, frame = rot_z(angle), z_turn(angle)
    rotation = quaternion_multiply(quaternion_multiply(frame, end_rotation), quaternion_conjugate(frame))
    return position + turn @ end_position, quaternion_multiply(rotation, orientation)


class StartFeatures:
    """Feature rows relative to one start sample, computed as samples come.

    What ``features.features_from_samples`` gives for the samples from the
    start on (arm angles unwrapped along time, then taken relative to the
    start, as are the tool position and orientation), without computing the
    earlier rows again. The ``joints`` representation and the absolute one.
    """

    def __init__(self, first: np.ndarray, options):
        self.relative = options.relative_to_start
        self.arm0 = first[1:19:3].copy()
        self.unwrapped = self.arm0.copy()
        self.position0 = first[25:28].copy()
        self.fingers0 = first[19:25:3].copy()
        self.turn0 = quaternion_conjugate(normalise_quaternions(first[28:32][None, :].copy())[0])

    def rest(self) -> np.ndarray:
        """The row of the arm standing at the start (a lead-in row)."""
        row = np.zeros(N_FEATURES)
        row[6:8] = self.fingers0
        row[22] = 1.0
        return row

    def finger_change(self, rows: np.ndarray) -> np.ndarray:
        """How far the fingers of each row are from the start's (rad, both summed)."""
        return np.abs(rows[:, 6:8] - self.fingers0).sum(axis=1)

    def rows(self, samples: np.ndarray, after: Optional[np.ndarray] = None) -> np.ndarray:
        """Feature rows (k, 23) of the next k samples (``after``: unused here)."""
        arm = np.unwrap(np.vstack([self.unwrapped[None, :], samples[:, 1:19:3]]), axis=0)[1:]
        self.unwrapped = arm[-1].copy()
        out = np.empty((samples.shape[0], N_FEATURES))
        position = samples[:, 25:28]
        orientation = normalise_quaternions(samples[:, 28:32].copy())
        if self.relative:
            arm = arm - self.arm0
            position = position - self.position0
            orientation = quaternion_multiply(self.turn0[None, :], orientation)
        out[:, 0:6] = arm
        out[:, 6:8] = samples[:, 19:25:3]
        out[:, 8:16] = samples[:, 2:26:3]
        out[:, 16:19] = position
        out[:, 19:23] = orientation
        return out


class StartTravel:
    """``features.travel_features`` of the samples from one start on, computed as they come.

    Every travel row depends on its sample and the ones before it, except
    the first row's velocity, which is the second row's: the first call
    passes the sample after the start as ``after`` when it has only one.
    """

    def __init__(self, first: np.ndarray):
        self.position0 = first[25:28].copy()
        angle = start_frame_angle(self.position0)
        self.turn, self.frame = rot_z(angle), z_turn(angle)
        self.conjugate0 = quaternion_conjugate(normalise_quaternions(first[28:32][None, :].copy())[0])
        self.most_closed = None
        self.most_open = None
        self.last = None                   # (time, travel) of the latest sample

    def rest(self) -> np.ndarray:
        row = np.zeros(N_FEATURES)
        row[22] = 1.0
        return row

    def finger_change(self, rows: np.ndarray) -> np.ndarray:
        return (rows[:, FINGER_ANGLES] + rows[:, FINGER_OPENING]).sum(axis=1)

    def _travel(self, samples: np.ndarray) -> np.ndarray:
        return (samples[:, 25:28] - self.position0) @ self.turn

    def rows(self, samples: np.ndarray, after: Optional[np.ndarray] = None) -> np.ndarray:
        k = samples.shape[0]
        out = np.zeros((k, N_FEATURES))
        fingers = samples[:, 19:25:3]
        if self.most_open is None:
            self.most_open, self.most_closed = fingers[0].copy(), fingers[0].copy()
        low = np.minimum.accumulate(np.vstack([self.most_open[None, :], fingers]), axis=0)[1:]
        high = np.maximum.accumulate(np.vstack([self.most_closed[None, :], fingers]), axis=0)[1:]
        self.most_open, self.most_closed = low[-1].copy(), high[-1].copy()
        out[:, FINGER_ANGLES] = fingers - low
        out[:, FINGER_OPENING] = high - fingers
        travel = self._travel(samples)
        times = samples[:, 0]
        if self.last is None:
            # The first row's rate is the second's (as time_derivative gives it).
            if k > 1:
                ahead_time, ahead = times[1], travel[1]
            elif after is not None:
                ahead_time, ahead = after[0], self._travel(after[None, :])[0]
            else:
                ahead_time, ahead = times[0], travel[0]
            rates = np.empty((k, 3))
            rates[0] = (ahead - travel[0]) / max(ahead_time - times[0], MINIMUM_STEP)
            rates[1:] = np.diff(travel, axis=0) / np.maximum(np.diff(times), MINIMUM_STEP)[:, None]
        else:
            previous_time, previous = self.last
            before_times = np.concatenate([[previous_time], times[:-1]])
            before = np.vstack([previous[None, :], travel[:-1]])
            rates = (travel - before) / np.maximum(times - before_times, MINIMUM_STEP)[:, None]
        self.last = (times[-1], travel[-1])
        out[:, TOOL_VELOCITY] = TRAVEL_VELOCITY_SECONDS * rates
        out[:, POSITION] = travel
        rotation = quaternion_multiply(normalise_quaternions(samples[:, 28:32].copy()),
                                       self.conjugate0[None, :])
        out[:, ORIENTATION] = normalise_quaternions(quaternion_multiply(
            quaternion_multiply(quaternion_conjugate(self.frame)[None, :], rotation),
            self.frame[None, :]))
        return out


class Alignment:
    """The stored primitives aligned with the samples from ``start`` on (absolute index).

    ``lead`` rows of rest (the first sample, standing) go before them: a part
    cut in mid-motion then begins as the stored primitives do, with the rest
    they were recorded from. Row v of the aligned series is rest for v <
    ``lead``, else sample ``start + v - lead``; every ``stride``-th row is
    compared.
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
        self._features: Optional[StartFeatures] = None
        self._real = 0                 # samples featurised so far
        self._distance: List[np.ndarray] = []   # per strided row: each primitive's distance, whole
        self.prefix = np.full(len(stored), np.inf)   # latest: each primitive's best prefix distance
        self.where = np.zeros(len(stored), dtype=np.int64)
        self._prefix_raw = np.full(len(stored), np.inf)
        self.samples = 0               # samples covered by the latest row (rest rows included)
        self.travel = 0.0              # farthest the motion has gone from its start (m, see travel)

    def _rows(self, samples: np.ndarray, first: int, stop: int) -> np.ndarray:
        """Strided rows ``first`` .. ``stop - 1`` of the aligned series."""
        stride, lead = self.stored.stride, self.lead
        if self._features is None:
            self._features = start_features(samples[self.start], self.options)
        wanted = [j * stride for j in range(first, stop)]
        last_real = wanted[-1] - lead
        rows = np.empty((len(wanted), N_FEATURES))
        fresh = None
        if last_real >= self._real:
            after = samples[self.start + 1] if samples.shape[0] > self.start + 1 else None
            fresh = self._features.rows(samples[self.start + self._real:self.start + last_real + 1],
                                        after)
        for index, v in enumerate(wanted):
            if v < lead:
                rows[index] = self._features.rest()   # standing at the start
            else:
                rows[index] = fresh[v - lead - self._real]
        if fresh is not None:
            self._real = last_real + 1
        return rows

    def extend(self, samples: np.ndarray) -> None:
        """Align the samples ``samples[start:]`` not aligned yet (``samples``: the stream's rows)."""
        stride = self.stored.stride
        available = samples.shape[0] - self.start
        wanted = (self.lead + available - 1) // stride + 1 if available > 0 else 0
        if wanted <= self.rows or len(self.stored) == 0:
            return
        rows = self._rows(samples, self.rows, wanted)
        self.travel = max(self.travel, float(travel(rows, self._features.finger_change(rows),
                                                    self.stored.weights).max()))
        count = rows.shape[0]
        whole = np.empty((count, len(self.stored)))
        prefix = np.empty((count, len(self.stored)))
        where = np.empty((count, len(self.stored)), dtype=np.int64)
        extend_columns(self.stored.features, self.stored.lengths, self.columns, self.rows, rows,
                       self.stored.weights, self.stretch, whole, prefix, where)
        strided = self.stored.lengths
        for q in range(count):
            # The classifier's distance, on these rows (as the search's open_end_distances).
            self._distance.append(whole[q] / (strided + self.rows + q + 1))
        self.rows = wanted
        # A distance per recording sample (see extend_columns: not per path).
        self.prefix = prefix[-1] / (2.0 * wanted)
        self.where = where[-1]
        self._prefix_raw = prefix[-1]
        self.samples = (wanted - 1) * stride + 1

    def _row_of(self, end: int) -> Optional[int]:
        n = end - self.start + self.lead
        if end - self.start < 1:
            return None
        row = (n - 1) // self.stored.stride
        return row if row < len(self._distance) else None

    def whole_cost(self, end: int) -> Optional[np.ndarray]:
        """Per-label cost of samples [start, end) as one whole stored primitive (None: not aligned).

        As the search charges a part of n samples: its distance (at the
        part's last compared row) times the two lengths, for stored
        primitives within the stretch limit of it.
        """
        row = self._row_of(end)
        if row is None:
            return None
        n = end - self.start + self.lead
        m = self.stored.samples
        comparable = (m <= self.stretch * n) & (n <= self.stretch * m)
        return self.stored.per_label(np.where(comparable, self._distance[row] * (n + m), np.inf))

    def whole_distances(self, end: int) -> Optional[np.ndarray]:
        """Each stored primitive's distance to samples [start, end) as a whole (None: not aligned)."""
        row = self._row_of(end)
        return self._distance[row] if row is not None else None

    def prefix_costs(self, exclude: int = -1) -> np.ndarray:
        """Per-label cost of the samples so far as the beginning of a stored primitive.

        The raw cost of the best prefix (its distance times the two lengths),
        comparable with ``whole_cost``; label ``exclude`` gets infinity.
        """
        # As whole_cost scales a whole primitive's: the distance over the
        # strided path times the unstrided lengths.
        strided = self.rows + self.where + 1
        cost = self._prefix_raw / strided * (self.samples + self.stored.stride * (self.where + 1))
        per_label = self.stored.per_label(cost)
        if exclude >= 0:
            per_label[exclude] = np.inf
        return per_label

    def nearest(self, k: int, exclude: int = -1) -> Sequence[int]:
        """The k stored primitives whose beginnings are nearest, nearest first (ties: lower index)."""
        return nearest(self.prefix, k, self.stored.label_of, exclude)


def nearest(distances: np.ndarray, k: int, label_of: np.ndarray, exclude: int = -1) -> List[int]:
    """Indices of the k smallest finite distances, nearest first (ties: lower index)."""
    if exclude >= 0:
        distances = np.where(label_of == exclude, np.inf, distances)
    order = np.argsort(distances, kind='stable')
    return [int(i) for i in order if np.isfinite(distances[i])][:k]


def travel(rows: np.ndarray, fingers: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """How far each feature row is from the start, in the per-sample distance's metres.

    Joint angles, fingers, tool position and orientation (not velocities),
    weighted as ``distance.py`` weighs them: the evidence that the arm has
    done something since the start.
    """
    joints = np.abs(rows[:, 0:6]).sum(axis=1)
    position = np.linalg.norm(rows[:, 16:19], axis=1)
    turn = 2.0 * np.arccos(np.clip(np.abs(rows[:, 22]), 0.0, 1.0))
    return weights[0] * joints + weights[1] * fingers + weights[3] * position + weights[4] * turn
