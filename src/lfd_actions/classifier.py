"""k-nearest-neighbour classification of demonstrations under DTW.

The distance between two demonstrations is their DTW cost divided by the sum
of their lengths, so that a long demonstration is not far from everything
merely for being long. Votes follow the study's tie rule: when labels tie,
the farthest of the k neighbours is dropped until the tie breaks.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import List, Optional, Sequence

import numpy as np

from .bins import DEFAULT_BINS, bins_distance, temporal_bins
from .dataset import Demonstration, check_finite
from .distance import DistanceWeights
from .dtw import band_radius, dtw_kernel
from .features import FeatureOptions, clean_samples, features_from_samples

METHODS = ('dtw', 'bins')
MINIMUM_SAMPLES = 2


@dataclass(frozen=True)
class Neighbour:
    """One stored demonstration near a query."""

    index: int
    label: str
    distance: float
    source: str = ''


@dataclass(frozen=True)
class Classification:
    """The label voted for, its vote share, and the neighbours that voted."""

    label: str
    confidence: float
    neighbours: List[Neighbour] = field(default_factory=list)


def vote(neighbours: Sequence[Neighbour]) -> Classification:
    """Majority vote of neighbours sorted nearest first, with the study's tie rule."""
    if not neighbours:
        raise ValueError('no neighbours to vote')
    voters = list(neighbours)
    while True:
        counts: dict = {}
        for neighbour in voters:
            counts[neighbour.label] = counts.get(neighbour.label, 0) + 1
        top = max(counts.values())
        leaders = [label for label, count in counts.items() if count == top]
        if len(leaders) == 1:
            return Classification(leaders[0], top / len(voters), voters)
        voters = voters[:-1]


def content_key(demo: Demonstration) -> str:
    """A hash of the samples: equal for exact copies of a demonstration."""
    return hashlib.sha1(np.ascontiguousarray(demo.samples).tobytes()).hexdigest()


class PreparedDemonstration:
    """A demonstration with what every comparison needs, computed once."""

    __slots__ = ('demo', 'features', 'times', 'bins', 'key')

    def __init__(self, demo: Demonstration, options: FeatureOptions, n_bins: int):
        check_finite(demo)
        samples = clean_samples(demo.samples, options)
        if samples.shape[0] < MINIMUM_SAMPLES:
            raise ValueError(
                f'demonstration {demo.source} has {len(demo)} samples; at least '
                f'{MINIMUM_SAMPLES} are needed'.replace('  ', ' '))
        self.demo = demo
        self.features = features_from_samples(demo.samples, options)
        self.times = samples[:, 0].copy()
        self.bins = temporal_bins(self.features, self.times, n_bins)
        self.key = content_key(demo)

    def __len__(self) -> int:
        return self.features.shape[0]


class KNeighborsDTW:
    """k-NN classifier of demonstrations.

    Parameters
    ----------
    k : int
        Neighbours that vote (default 3).
    method : {'dtw', 'bins'}
        DTW (default) or the study's temporal-bins baseline.
    band : float or None
        Sakoe-Chiba band as a fraction of the longer length; None: no band.
    weights : DistanceWeights
        Weights of the per-sample distance.
    features : FeatureOptions
        How samples become features.
    n_bins : int
        Bins of the temporal-bins baseline.
    """

    def __init__(self, k: int = 3, method: str = 'dtw', band: Optional[float] = None,
                 weights: DistanceWeights = DistanceWeights(),
                 features: FeatureOptions = FeatureOptions(), n_bins: int = DEFAULT_BINS):
        self.k = k
        self.method = method
        self.band = band
        self.weights = weights
        self.features = features
        self.n_bins = n_bins
        self._validate()
        self.stored_: List[PreparedDemonstration] = []
        self._weights_array = weights.as_array()

    def _validate(self) -> None:
        if not isinstance(self.k, (int, np.integer)) or self.k < 1:
            raise ValueError(f'k must be an integer >= 1, got {self.k!r}')
        if self.method not in METHODS:
            raise ValueError(f'method must be one of {METHODS}, got {self.method!r}')
        band_radius(10, 10, self.band)  # raises on a bad band

    def prepare(self, demo: Demonstration) -> PreparedDemonstration:
        """Features of a demonstration; raises ValueError if it cannot be classified."""
        return PreparedDemonstration(demo, self.features, self.n_bins)

    def fit(self, demonstrations: Sequence[Demonstration]) -> 'KNeighborsDTW':
        """Store labelled demonstrations (replacing any stored before)."""
        prepared = []
        for demo in demonstrations:
            if not demo.label:
                raise ValueError(f'demonstration {demo.source} has no label')
            prepared.append(self.prepare(demo))
        self.stored_ = prepared
        return self

    def add(self, demo: Demonstration) -> None:
        """Store one more labelled demonstration: a neighbour from now on."""
        if not demo.label:
            raise ValueError('cannot learn from a demonstration without a label')
        self.stored_ = self.stored_ + [self.prepare(demo)]

    @property
    def labels_(self) -> List[str]:
        return sorted({p.demo.label for p in self.stored_})

    def __len__(self) -> int:
        return len(self.stored_)

    def distance(self, query: PreparedDemonstration, stored: PreparedDemonstration,
                 cutoff: float = np.inf) -> float:
        """Distance between two prepared demonstrations (inf if above ``cutoff``)."""
        if self.method == 'bins':
            return bins_distance(query.bins, stored.bins, self.weights)
        length = len(query) + len(stored)
        radius = band_radius(len(query), len(stored), self.band)
        cost = dtw_kernel(query.features, stored.features, self._weights_array, radius,
                          cutoff * length)
        return float(cost) / length

    def kneighbors(self, demo, k: Optional[int] = None,
                   exclude_keys: Sequence[str] = ()) -> List[Neighbour]:
        """The k nearest stored demonstrations, nearest first.

        ``exclude_keys`` leaves out stored demonstrations with those content
        keys (leave-one-out uses it to hold a demonstration and its copies out).
        """
        if not self.stored_:
            raise ValueError('the dataset is empty: nothing to compare with')
        k = self.k if not k else k
        if k < 1:
            raise ValueError(f'k must be >= 1, got {k!r}')
        query = demo if isinstance(demo, PreparedDemonstration) else self.prepare(demo)
        excluded = set(exclude_keys)
        candidates = [(i, s) for i, s in enumerate(self.stored_) if s.key not in excluded]
        if not candidates:
            raise ValueError('no stored demonstration left to compare with')
        distances = np.array([self.distance(query, stored) for _, stored in candidates])
        order = np.argsort(distances, kind='stable')[:k]
        return [Neighbour(candidates[o][0], candidates[o][1].demo.label, float(distances[o]),
                          candidates[o][1].demo.source) for o in order]

    def classify(self, demo, k: Optional[int] = None,
                 exclude_keys: Sequence[str] = ()) -> Classification:
        """Label, confidence and neighbours of one demonstration."""
        return vote(self.kneighbors(demo, k, exclude_keys))

    def predict(self, demonstrations: Sequence[Demonstration]) -> List[str]:
        return [self.classify(demo).label for demo in demonstrations]
