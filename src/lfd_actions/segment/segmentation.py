"""Partition a recording of several primitive actions into its parts, and name each.

Two stages:

1. **Candidate boundaries from the motion itself** (``motion``): both
   edges of every pause, gripper changes, marked dips of the tool or joint
   speed and sharp turns of the tool's travel direction.

2. **Segment and label jointly.** Dynamic programming over the candidates
   picks the partition that the stored primitives explain best. A part
   costs the raw DTW cost (the classifier's normalised distance times the
   two lengths) to the nearest stored primitive of some label, with the
   part featurised from its own first sample; summed, that is the cost of
   laying stored primitives end to end along the recording (``part_cost``
   ``per_sample`` counts each stored primitive as long as the part instead:
   then a part costs nothing for being one). Parts are at
   least ``min_segment`` long, at most ``max_segments`` many, compared only
   with stored primitives at most ``max_stretch`` times longer or shorter,
   and share a label with their neighbour only where the arm rests between
   them (``allow_repeats``: a pause, a stop, or a grasp's start or end). A
   still span may lie between two parts and belong to neither. Open-ended
   DTW (``open_dtw``) scores every end of a part that starts at one
   candidate in one pass per stored primitive, on every
   ``search_stride``-th sample. Each chosen part is then classified by the
   classifier itself (k-NN vote, all samples): its label and confidence.

``method='motion'`` skips the search: it cuts at every pause and classifies
the pieces (the 2016 tool's idea, with hysteresis); it is kept for
comparison. The README (``Segmenting group recordings``) gives the
measurements behind the defaults.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..classify.classifier import MINIMUM_SAMPLES
from ..classify.features import features_from_samples
from ..dataset import Demonstration, check_finite
from .motion import Motion, analyse_motion
from .open_dtw import open_end_distances, stack_features
from .options import SegmentationOptions


@dataclass(frozen=True)
class Segment:
    """One part of a recording: samples [start, end) of it, and what it shows.

    ``start_time`` and ``end_time`` are the times of its first and last
    samples (the recording's clock); ``confidence`` is the k-NN vote share;
    ``distance`` the classifier's distance to the nearest stored primitive.
    """

    start: int
    end: int
    start_time: float
    end_time: float
    label: str
    confidence: float
    distance: float = float('nan')

    def as_json(self) -> dict:
        return asdict(self)


@dataclass
class Segmentation:
    """The parts of one recording, nearest first in time; behaves as a list of Segment.

    ``note`` says why there are none, or is empty.
    """

    segments: List[Segment]
    note: str = ''
    motion: Optional[Motion] = None

    def __iter__(self):
        return iter(self.segments)

    def __len__(self) -> int:
        return len(self.segments)

    def __getitem__(self, index):
        return self.segments[index]

    @property
    def labels(self) -> List[str]:
        return [s.label for s in self.segments]

    @property
    def boundaries(self) -> List[Tuple[float, float]]:
        """Between each two parts: (last time of the one, first time of the next)."""
        return [(a.end_time, b.start_time) for a, b in zip(self.segments[:-1], self.segments[1:])]


def segment_and_classify(classifier, demo: Demonstration,
                         options: SegmentationOptions = SegmentationOptions(),
                         k: Optional[int] = None) -> Segmentation:
    """Partition ``demo`` into primitives and classify each.

    Parameters
    ----------
    classifier : KNeighborsDTW
        A fitted classifier: its stored primitives score the parts and its
        k-NN vote names them.
    demo : Demonstration
        One recording of several primitives in a row.
    options : SegmentationOptions
        Thresholds and limits.
    k : int, optional
        Neighbours that vote on each part (default: the classifier's k).

    Returns
    -------
    Segmentation
        The parts in time order (a list of Segment); none, with ``note``
        saying why, when the recording shows no movement.

    Raises
    ------
    ValueError
        If the classifier stores nothing or the recording holds NaN values.
    """
    if len(classifier) == 0:
        raise ValueError('the dataset is empty: nothing to compare with')
    check_finite(demo)
    if len(demo) < 2:
        return Segmentation([], f'{len(demo)} samples: too short to segment')
    motion = analyse_motion(demo, options, classifier.features)
    if not motion.moving.any():
        return Segmentation([], 'no movement above the thresholds: zero segments', motion)
    first, last = _active_range(motion, options)
    if last - first < MINIMUM_SAMPLES:
        return Segmentation([], 'the movement is too short to classify: zero segments', motion)
    if options.method == 'motion':
        cuts = [first] + [a for a, _ in motion.pauses
                          if first + MINIMUM_SAMPLES <= a <= last - MINIMUM_SAMPLES] + [last]
        parts = [(a, b, None) for a, b in zip(cuts[:-1], cuts[1:])]
    else:
        parts = _best_partition(classifier, demo, motion, first, last, options)
    votes = [classifier.classify(classifier.prepare(demo.sliced(a, b)), k) for a, b, _ in parts]
    names = _without_repeats([v.label for v in votes], parts, motion, options)
    segments = [_classified(demo, a, b, vote_, name)
                for (a, b, _), vote_, name in zip(parts, votes, names)]
    return Segmentation(segments, '', motion)


def _without_repeats(voted: List[str], parts, motion: Motion, options: SegmentationOptions) -> List[str]:
    """The parts' names: their votes, unless two neighbours' votes agree where the search forbade it.

    The search keeps neighbouring parts' labels apart (``allow_repeats``
    aside); a vote that names both the same contradicts the partition it
    chose. Then the part whose vote differs from the search's label takes the
    search's label (of the two, the one the search named otherwise).
    """
    names = list(voted)
    at_pause = set(motion.rest_candidates)
    for i in range(1, len(parts)):
        if names[i] != names[i - 1]:
            continue
        (_, end, before), (start, _, after) = parts[i - 1], parts[i]
        if options.allow_repeats and (start > end or start in at_pause):
            continue
        if after is not None and after != names[i]:
            names[i] = after
        elif before is not None and before != names[i - 1]:
            names[i - 1] = before
    return names


def _active_range(motion: Motion, options: SegmentationOptions) -> Tuple[int, int]:
    """From ``lead_in`` before the first motion to the end of the last one."""
    moving = np.flatnonzero(motion.moving)
    onset, finish = int(moving[0]), int(moving[-1]) + 1
    times = motion.times
    first = onset
    while first > motion.first and times[onset] - times[first - 1] <= options.lead_in + 1e-9:
        first -= 1
    return first, finish


def _classified(demo: Demonstration, start: int, end: int, result, label: str) -> Segment:
    """Part [start, end) named ``label``: its share of the vote ``result``, its nearest distance."""
    voters = [n for n in result.neighbours if n.label == label]
    confidence = float(result.confidence) if label == result.label else \
        len(voters) / max(1, len(result.neighbours))
    nearest = min(n.distance for n in (voters or result.neighbours))
    times = demo.times
    return Segment(int(start), int(end), float(times[start]), float(times[end - 1]),
                   label, confidence, float(nearest))


def _segment_features(classifier, demo: Demonstration, start: int, stop: int) -> np.ndarray:
    """Feature rows of samples [start, stop) as a demonstration of their own."""
    options = replace(classifier.features, drop_stale_first=False)
    return features_from_samples(demo.samples[start:stop], options)


def _label_costs(classifier, demo: Demonstration, nodes: List[int], options: SegmentationOptions,
                 stretch: float):
    """cost[(a, b)]: per label, the cheapest stored primitive's DTW cost for part nodes[a]..nodes[b].

    The cost is the raw cumulative DTW cost (the classifier's distance times
    the two lengths): summed over parts, it is the cost of explaining the
    whole recording by stored primitives laid end to end. A stored primitive
    more than ``stretch`` times longer or shorter than the part is not
    compared with it. With ``part_cost`` ``per_sample`` the stored primitive
    counts as long as the part (the distance times twice the part's length):
    the total is then the recording's mean distance per sample, and a part
    costs nothing for being a part.
    """
    # One view of the store throughout: a primitive added meanwhile (the
    # service learns online) must not shift the arrays against each other.
    stored = list(classifier.stored_)
    labels = sorted({p.demo.label for p in stored})
    label_index = {label: i for i, label in enumerate(labels)}
    stored_labels = np.array([label_index[p.demo.label] for p in stored])
    stored_lengths = np.array([len(p) for p in stored], dtype=np.float64)
    times = demo.times
    fast = classifier.method == 'dtw' and classifier.band is None
    stride = options.search_stride
    raw = options.part_cost == 'raw'
    if fast:
        stacked, lengths = stack_features([p.features[::stride] for p in stored])
        weights = classifier.weights.as_array()
    table: Dict[Tuple[int, int], np.ndarray] = {}
    for a in range(len(nodes) - 1):
        start = nodes[a]
        ends = [b for b in range(a + 1, len(nodes))
                if nodes[b] - start >= MINIMUM_SAMPLES
                and options.min_segment - 1e-9 <= times[nodes[b] - 1] - times[start]
                <= options.max_segment + 1e-9]
        if not ends:
            continue
        if fast:
            length = nodes[ends[-1]] - start
            rows = _segment_features(classifier, demo, start, start + length)[::stride]
            distances = open_end_distances(stacked, lengths, np.ascontiguousarray(rows), weights,
                                           rows.shape[0], stretch, options.slope_constraint)
        for b in ends:
            n = nodes[b] - start
            comparable = (stored_lengths <= stretch * n) & (n <= stretch * stored_lengths)
            if not comparable.any():
                continue
            if fast:
                column = distances[:, (n - 1) // stride]
            else:
                part = classifier.prepare(demo.sliced(start, nodes[b]))
                column = np.array([classifier.distance(part, s) if ok else np.inf
                                   for s, ok in zip(stored, comparable)])
            costs = np.where(comparable, column * (n + (stored_lengths if raw else n)), np.inf)
            per_label = np.full(len(labels), np.inf)
            np.minimum.at(per_label, stored_labels, costs)
            table[(a, b)] = per_label
    return labels, table


def _best_partition(classifier, demo: Demonstration, motion: Motion, first: int, last: int,
                    options: SegmentationOptions) -> List[Tuple[int, int, Optional[str]]]:
    """Parts [(start, end, label), ...] of the cheapest partition at the candidates.

    Parts follow one another at a candidate, or with a rest between them:
    a still span between two candidates belongs to no part.
    """
    inner = [c for c in motion.candidates if first < c < last]
    nodes = [first] + inner + [last]
    still = ~motion.moving
    # gap_from[s]: nodes a < s such that samples [a, s) are all still.
    gap_from = {s: [a for a in range(s) if still[nodes[a]:nodes[s]].all()] for s in range(len(nodes))}
    for stretch in (options.max_stretch, np.inf):
        labels, table = _label_costs(classifier, demo, nodes, options, stretch)
        parts = _cheapest(nodes, labels, table, gap_from, set(motion.rest_candidates), options)
        if parts:
            return [(a, b, labels[label]) for a, b, label in parts]
    return [(first, last, None)]


def _cheapest(nodes, labels, table, gap_from, at_pause, options) -> List[Tuple[int, int, int]]:
    """Dynamic programming over parts: (start, end, label index) each; [] when none is possible.

    With ``allow_repeats`` two neighbouring parts may share a label where the
    arm rests between them (a rest between them, or a cut at a pause's edge,
    at a stop, or at a grasp's start or end: ``Motion.rest_candidates``).
    """
    count = len(nodes)
    n_labels = len(labels)
    limit = options.max_segments
    # ending[e, k, label]: cheapest k+1 parts covering up to node e, the last labelled labels[label].
    ending = np.full((count, limit, n_labels), np.inf)
    back: Dict[Tuple[int, int, int], Tuple[int, int, int]] = {}
    for e in range(1, count):
        for s in range(e):
            scores = table.get((s, e))
            if scores is None:
                continue
            cost = scores + options.segment_penalty
            if s == 0:
                better = cost < ending[e, 0]
                ending[e, 0] = np.where(better, cost, ending[e, 0])
                for label in np.flatnonzero(better):
                    back[(e, 0, int(label))] = (-1, s, -1)
                continue
            # The previous part ends at s, or at a node before s with rest in between.
            for a in [s] + gap_from[s]:
                if a == 0:
                    continue
                repeat = options.allow_repeats and (a != s or nodes[s] in at_pause)
                for k in range(1, limit):
                    previous = ending[a, k - 1]
                    if not np.isfinite(previous).any():
                        continue
                    for label in range(n_labels):
                        if not np.isfinite(cost[label]):
                            continue
                        allowed = previous.copy()
                        if not repeat:
                            allowed[label] = np.inf
                        p = int(np.argmin(allowed))
                        total = allowed[p] + cost[label]
                        if total < ending[e, k, label]:
                            ending[e, k, label] = total
                            back[(e, k, label)] = (a, s, p)
    final = ending[count - 1]
    if not np.isfinite(final).any():
        return []
    k, label = (int(v) for v in np.unravel_index(int(np.argmin(final)), final.shape))
    parts = []
    e = count - 1
    while True:
        a, s, p = back[(e, k, label)]
        parts.append((nodes[s], nodes[e], label))
        if a < 0:
            break
        e, k, label = a, k - 1, p
    return parts[::-1]
