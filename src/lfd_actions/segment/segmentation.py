"""Partition a recording of several primitive actions into its parts, and name each.

Two stages:

1. **Candidate boundaries from the motion itself.** Tool speed, arm joint
   speed and finger speed are differences across ``speed_window`` (which
   averages out sensor noise). A sample is *moving* once any speed rises
   above its ``*_start`` threshold, and stays so until all fall below their
   ``*_stop`` thresholds (hysteresis: noise around one threshold does not
   flicker). Pauses shorter than ``min_pause`` and motions shorter than
   ``min_motion`` do not count. Candidates are both edges of every pause
   (and ``lead_in`` before the next motion), every start and end of a finger
   motion (gripper changes), every marked dip of the tool or joint speed
   (people ease off the stick between primitives even when they never
   stop), and every sharp turn of the tool's travel direction (change points
   of the direction: lift, push and sweep go different ways).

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
   and never share a label with their neighbour unless ``allow_repeats``
   (across a pause). A still span may lie between two parts and belong to
   neither. Open-ended DTW (``open_dtw``) scores every end of a part that
   starts at one candidate in one pass per stored primitive, on every
   ``search_stride``-th sample. Each chosen part is then classified by the
   classifier itself (k-NN vote, all samples): its label and confidence.

``method='motion'`` skips the search: it cuts at every pause and classifies
the pieces (the 2016 tool's idea, with hysteresis); it is kept for
comparison. The README (``Segmenting group recordings``) gives the
measurements behind the defaults.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..classify.classifier import MINIMUM_SAMPLES
from ..dataset import Demonstration, check_finite
from ..classify.features import FeatureOptions, clean_samples, features_from_samples
from .open_dtw import open_end_distances, stack_features
from ..parameters import Parameter

METHODS = ('joint', 'motion')
PART_COSTS = ('raw', 'per_sample')


_CHOICES = {'method': METHODS, 'part_cost': PART_COSTS}
_FLAGS = ('allow_repeats', 'slope_constraint')


@dataclass(frozen=True)
class SegmentationOptions:
    """How a recording is partitioned (SI units; see SEGMENTATION_PARAMETERS)."""

    tool_speed_start: float = 0.02     # m/s
    tool_speed_stop: float = 0.01      # m/s
    joint_speed_start: float = 0.1     # rad/s, norm over the 6 arm joints
    joint_speed_stop: float = 0.05     # rad/s
    finger_speed_start: float = 0.1    # rad/s, fastest finger
    finger_speed_stop: float = 0.05    # rad/s
    speed_window: float = 0.15         # s
    min_pause: float = 0.3             # s
    min_motion: float = 0.2            # s
    lead_in: float = 0.5               # s
    dip_ratio: float = 0.5
    turn_angle: float = 0.7854         # rad (45 degrees)
    proposal_window: float = 0.5       # s
    min_segment: float = 1.0           # s
    max_segment: float = 30.0          # s
    max_segments: int = 8
    max_stretch: float = 2.0
    search_stride: int = 2
    slope_constraint: bool = False
    segment_penalty: float = 0.0
    allow_repeats: bool = False
    part_cost: str = 'raw'
    method: str = 'joint'

    def __post_init__(self):
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name in _FLAGS:
                if not isinstance(value, bool):
                    raise ValueError(f'{item.name} must be true or false, got {value!r}')
                continue
            if item.name in _CHOICES:
                if value not in _CHOICES[item.name]:
                    raise ValueError(f'{item.name} must be one of {_CHOICES[item.name]}, got {value!r}')
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0:
                raise ValueError(f'{item.name} must be a finite number >= 0, got {value!r}')
        for name in ('tool_speed', 'joint_speed', 'finger_speed'):
            start, stop = getattr(self, name + '_start'), getattr(self, name + '_stop')
            if stop > start or start <= 0:
                raise ValueError(f'{name}_start must be > 0 and >= {name}_stop, '
                                 f'got {start!r} and {stop!r}')
        if not isinstance(self.search_stride, int) or self.search_stride < 1:
            raise ValueError(f'search_stride must be an integer >= 1, got {self.search_stride!r}')
        if not isinstance(self.max_segments, int) or self.max_segments < 1:
            raise ValueError(f'max_segments must be an integer >= 1, got {self.max_segments!r}')
        if self.max_stretch < 1:
            raise ValueError(f'max_stretch must be >= 1, got {self.max_stretch!r}')
        if self.speed_window <= 0:
            raise ValueError(f'speed_window must be > 0, got {self.speed_window!r}')
        if self.max_segment < self.min_segment:
            raise ValueError(f'max_segment ({self.max_segment!r}) must be >= min_segment '
                             f'({self.min_segment!r})')

    @classmethod
    def from_parameters(cls, values: Dict[str, object]) -> 'SegmentationOptions':
        """Options from resolved parameters (names as in SEGMENTATION_PARAMETERS)."""
        names = {item.name for item in fields(cls)}
        return cls(**{name: value for name, value in values.items() if name in names})


_DEFAULTS = SegmentationOptions()
_MEANINGS = {
    'tool_speed_start': ('m/s', 'tool speed above which the arm starts moving'),
    'tool_speed_stop': ('m/s', 'tool speed below which it may be still again (hysteresis)'),
    'joint_speed_start': ('rad/s', 'arm joint speed (norm over 6 joints) above which the arm moves'),
    'joint_speed_stop': ('rad/s', 'arm joint speed below which it may be still again'),
    'finger_speed_start': ('rad/s', 'finger speed above which the hand moves'),
    'finger_speed_stop': ('rad/s', 'finger speed below which the hand may be still again'),
    'speed_window': ('s', 'speeds are differences across this window (averages out noise)'),
    'min_pause': ('s', 'shorter still spans are not pauses'),
    'min_motion': ('s', 'shorter motions are noise'),
    'lead_in': ('s', 'rest kept before a motion, as the stored primitives have'),
    'dip_ratio': ('', 'a speed minimum below this fraction of the peaks on both sides is a '
                      'candidate (0: no dips)'),
    'turn_angle': ('rad', 'a turn of the tool\'s travel direction by more than this is a '
                          'candidate (pi or more: no turns)'),
    'proposal_window': ('s', 'a dip is measured against the peaks, a turn between the travels, '
                              'within this before and after a sample'),
    'min_segment': ('s', 'shortest part'),
    'max_segment': ('s', 'longest part'),
    'max_segments': ('', 'most parts in one recording'),
    'max_stretch': ('', 'a part is compared only with stored primitives at most this many times '
                        'longer or shorter'),
    'search_stride': ('', 'the search compares every n-th sample (1: all); the parts it chooses '
                          'are classified on all their samples'),
    'slope_constraint': ('', 'the search keeps warping paths\' slopes within 1/2 and 2 (Sakoe-Chiba P=1)'),
    'segment_penalty': ('m', 'added to a partition\'s cost for each part (0: none)'),
    'allow_repeats': ('', 'let neighbouring parts have the same label when a pause separates them'),
    'part_cost': ('', 'raw: a part costs its DTW cost to the stored primitive (both lengths); '
                      'per_sample: as if the stored one were as long as the part (no cost per part)'),
    'method': ('', 'joint: search partitions scored by the classifier; motion: cut at pauses'),
}
SEGMENTATION_PARAMETERS = [
    Parameter(name, getattr(_DEFAULTS, name), unit, meaning,
              choices=_CHOICES.get(name, ()),
              minimum=None if name in _CHOICES or name in _FLAGS
              else (1 if name in ('max_segments', 'search_stride') else 0.0))
    for name, (unit, meaning) in _MEANINGS.items()
]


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
class Motion:
    """What the motion analysis saw, in the recording's sample indices."""

    times: np.ndarray            # every sample's time (s)
    tool_speed: np.ndarray       # m/s
    joint_speed: np.ndarray      # rad/s
    finger_speed: np.ndarray     # rad/s
    moving: np.ndarray           # bool, after hysteresis and minimum durations
    first: int                   # first sample used (a stale first sample is skipped)
    pauses: List[Tuple[int, int]] = field(default_factory=list)   # still spans [a, b) between motions
    candidates: List[int] = field(default_factory=list)            # proposed boundaries
    pause_candidates: List[int] = field(default_factory=list)      # those lying in a pause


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


# ---------------------------------------------------------------------------
# Stage 1: motion and boundary proposals


def window_speed(values: np.ndarray, times: np.ndarray, half: int) -> np.ndarray:
    """Rate of change |v[i+h] - v[i-h]| / (t[i+h] - t[i-h]) (rows of values; ends clamped).

    ``values`` is (n,) or (n, d); a 2-D row change is measured by its norm.
    """
    n = times.shape[0]
    if n < 2:
        return np.zeros(n)
    index = np.arange(n)
    ahead = np.minimum(index + half, n - 1)
    behind = np.maximum(index - half, 0)
    change = values[ahead] - values[behind]
    if change.ndim == 2:
        change = np.linalg.norm(change, axis=1)
    else:
        change = np.abs(change)
    elapsed = times[ahead] - times[behind]
    with np.errstate(divide='ignore', invalid='ignore'):
        speed = np.where(elapsed > 0, change / np.where(elapsed > 0, elapsed, 1.0), 0.0)
    return speed


def hysteresis(high: np.ndarray, low: np.ndarray) -> np.ndarray:
    """Moving from where ``high`` holds until neither ``high`` nor ``low`` holds.

    ``high``: some speed above its start threshold; ``low``: some speed
    above its stop threshold.
    """
    moving = np.zeros(high.shape[0], dtype=bool)
    state = False
    for i in range(high.shape[0]):
        if state:
            state = bool(low[i])
        else:
            state = bool(high[i])
        moving[i] = state
    return moving


def runs(mask: np.ndarray) -> List[Tuple[int, int, bool]]:
    """Maximal runs [a, b) of equal values: (a, b, value)."""
    n = mask.shape[0]
    if n == 0:
        return []
    edges = np.flatnonzero(mask[1:] != mask[:-1]) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [n]])
    return [(int(a), int(b), bool(mask[a])) for a, b in zip(starts, stops)]


def _drop_short(mask: np.ndarray, times: np.ndarray, value: bool, shortest: float,
                keep_ends: bool) -> np.ndarray:
    """Flip runs of ``value`` lasting less than ``shortest`` seconds.

    With ``keep_ends`` a run touching either end of the recording is kept
    (a short rest before the first motion is still a rest).
    """
    mask = mask.copy()
    n = mask.shape[0]
    for a, b, v in runs(mask):
        if v != value:
            continue
        if keep_ends and (a == 0 or b == n):
            continue
        duration = times[b - 1] - times[a] if b - a > 1 else 0.0
        if b < n:
            duration = times[b] - times[a]
        if duration < shortest:
            mask[a:b] = not value
    return mask


def _median_interval(times: np.ndarray) -> float:
    if times.shape[0] < 2:
        return 0.025
    gaps = np.diff(times)
    gaps = gaps[gaps > 0]
    return float(np.median(gaps)) if gaps.size else 0.025


def analyse_motion(demo: Demonstration, options: SegmentationOptions = SegmentationOptions(),
                   features: FeatureOptions = FeatureOptions()) -> Motion:
    """Speeds, moving/still spans and candidate boundaries of a recording."""
    samples = np.asarray(demo.samples, dtype=np.float64)
    first = samples.shape[0] - clean_samples(samples, features).shape[0]
    used = samples[first:]
    times = used[:, 0]
    n = used.shape[0]
    interval = _median_interval(times)
    half = max(1, int(round(options.speed_window / (2.0 * interval))))
    joint_positions = used[:, 1:25:3]
    arm = np.unwrap(joint_positions[:, :6], axis=0) if n else joint_positions[:, :6]
    tool_speed = window_speed(used[:, 25:28], times, half)
    joint_speed = window_speed(arm, times, half)
    finger_speed = np.maximum(window_speed(joint_positions[:, 6], times, half),
                              window_speed(joint_positions[:, 7], times, half)) if n else np.zeros(0)
    high = ((tool_speed > options.tool_speed_start) | (joint_speed > options.joint_speed_start)
            | (finger_speed > options.finger_speed_start))
    low = ((tool_speed > options.tool_speed_stop) | (joint_speed > options.joint_speed_stop)
           | (finger_speed > options.finger_speed_stop))
    moving = hysteresis(high, low)
    # A window difference widens a motion by the window and narrows a pause
    # by as much: compare true durations.
    widening = 2 * half * interval
    moving = _drop_short(moving, times, True, options.min_motion + widening, keep_ends=False)
    moving = _drop_short(moving, times, False, max(0.0, options.min_pause - widening),
                         keep_ends=True)

    pad = np.zeros(first)
    motion = Motion(times=samples[:, 0].copy(),
                    tool_speed=np.concatenate([pad, tool_speed]),
                    joint_speed=np.concatenate([pad, joint_speed]),
                    finger_speed=np.concatenate([pad, finger_speed]),
                    moving=np.concatenate([np.zeros(first, dtype=bool), moving]),
                    first=first)
    if not moving.any():
        return motion

    lead = int(round(options.lead_in / interval))
    candidates = set()
    pause_candidates = set()
    for a, b, value in runs(moving):
        if value or a == 0 or b == n:
            continue
        motion.pauses.append((a + first, b + first))
        for c in (a, b, max(a, b - lead)):
            pause_candidates.add(c)
    candidates |= pause_candidates

    # Gripper state changes: where the fingers start or stop moving.
    fingers = hysteresis(finger_speed > options.finger_speed_start,
                         finger_speed > options.finger_speed_stop)
    fingers = _drop_short(fingers, times, True, options.min_motion + widening, keep_ends=False)
    for a, b, value in runs(fingers):
        if value:
            candidates.update(c for c in (a, b) if 0 < c < n)

    window = max(1, int(round(options.proposal_window / interval)))
    for signal in (tool_speed, joint_speed):
        candidates.update(_dips(signal, moving, window, options.dip_ratio))
    candidates.update(_turns(used[:, 25:28], moving, window, options.turn_angle))

    motion.candidates = sorted(c + first for c in candidates if 0 < c < n)
    motion.pause_candidates = sorted(c + first for c in pause_candidates if 0 < c < n)
    return motion


def _dips(signal: np.ndarray, moving: np.ndarray, window: int, ratio: float) -> List[int]:
    """Local minima of a speed, while moving, well below the peaks on both sides."""
    n = signal.shape[0]
    found = []
    for i in range(1, n - 1):
        if not moving[i] or signal[i] > signal[i - 1] or signal[i] > signal[i + 1]:
            continue
        left = signal[max(0, i - window):i].max()
        right = signal[i + 1:min(n, i + 1 + window)].max()
        if signal[i] < ratio * min(left, right):
            found.append(i)
    return _thin(found, signal, window // 2)


def _turns(positions: np.ndarray, moving: np.ndarray, window: int, angle: float) -> List[int]:
    """Samples where the tool's direction of travel turns by more than ``angle``.

    The travel over the ``window`` samples before is compared with the travel
    over the ``window`` after; only travels of at least 1 cm count, so a
    still or jittering tool has no direction.
    """
    n = positions.shape[0]
    scores = np.zeros(n)
    for i in range(window, n - window):
        if not moving[i]:
            continue
        before = positions[i] - positions[i - window]
        after = positions[i + window] - positions[i]
        nb, na = np.linalg.norm(before), np.linalg.norm(after)
        if nb < 0.01 or na < 0.01:
            continue
        cosine = float(np.clip(before @ after / (nb * na), -1.0, 1.0))
        scores[i] = math.acos(cosine)
    found = [i for i in range(1, n - 1)
             if scores[i] > angle and scores[i] >= scores[i - 1] and scores[i] >= scores[i + 1]]
    return _thin(found, -scores, window // 2)


def _thin(found: List[int], signal: np.ndarray, spacing: int) -> List[int]:
    """Keep the lowest of candidates closer than ``spacing`` samples (deterministic)."""
    kept: List[int] = []
    for i in sorted(found, key=lambda k: (signal[k], k)):
        if all(abs(i - j) > spacing for j in kept):
            kept.append(i)
    return sorted(kept)


# ---------------------------------------------------------------------------
# Stage 2: the partition the classifier explains best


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
        parts = list(zip(cuts[:-1], cuts[1:]))
    else:
        parts = _best_partition(classifier, demo, motion, first, last, options)
    segments = [_classified(classifier, demo, a, b, k) for a, b in parts]
    return Segmentation(segments, '', motion)


def _active_range(motion: Motion, options: SegmentationOptions) -> Tuple[int, int]:
    """From ``lead_in`` before the first motion to the end of the last one."""
    moving = np.flatnonzero(motion.moving)
    onset, finish = int(moving[0]), int(moving[-1]) + 1
    times = motion.times
    first = onset
    while first > motion.first and times[onset] - times[first - 1] <= options.lead_in + 1e-9:
        first -= 1
    return first, finish


def _classified(classifier, demo: Demonstration, start: int, end: int,
                k: Optional[int] = None) -> Segment:
    part = demo.sliced(start, end)
    result = classifier.classify(classifier.prepare(part), k)
    nearest = min(n.distance for n in result.neighbours)
    times = demo.times
    return Segment(int(start), int(end), float(times[start]), float(times[end - 1]),
                   result.label, float(result.confidence), float(nearest))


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
                    options: SegmentationOptions) -> List[Tuple[int, int]]:
    """Parts [(start, end), ...] of the cheapest partition at the candidates.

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
        parts = _cheapest(nodes, labels, table, gap_from, set(motion.pause_candidates), options)
        if parts:
            return parts
    return [(first, last)]


def _cheapest(nodes, labels, table, gap_from, at_pause, options) -> List[Tuple[int, int]]:
    """Dynamic programming over parts; [] when no partition is possible.

    With ``allow_repeats`` two neighbouring parts may share a label when a
    pause separates them (a rest between them, or a cut at a pause's edge).
    """
    count = len(nodes)
    n_labels = len(labels)
    limit = options.max_segments
    # ending[e, k, l]: cheapest k+1 parts covering up to node e, the last labelled l.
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
                for l in np.flatnonzero(better):
                    back[(e, 0, int(l))] = (-1, s, -1)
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
                    for l in range(n_labels):
                        if not np.isfinite(cost[l]):
                            continue
                        allowed = previous.copy()
                        if not repeat:
                            allowed[l] = np.inf
                        p = int(np.argmin(allowed))
                        total = allowed[p] + cost[l]
                        if total < ending[e, k, l]:
                            ending[e, k, l] = total
                            back[(e, k, l)] = (a, s, p)
    final = ending[count - 1]
    if not np.isfinite(final).any():
        return []
    k, l = (int(v) for v in np.unravel_index(int(np.argmin(final)), final.shape))
    parts = []
    e = count - 1
    while True:
        a, s, p = back[(e, k, l)]
        parts.append((nodes[s], nodes[e]))
        if a < 0:
            break
        e, k, l = a, k - 1, p
    return parts[::-1]
