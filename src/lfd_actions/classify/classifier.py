"""k-nearest-neighbour classification of demonstrations under DTW.

The distance between two demonstrations is their DTW cost divided by the sum
of their lengths, so that a long demonstration is not far from everything
merely for being long. Votes follow the study's tie rule: when labels tie,
the farthest of the k neighbours is dropped until the tie breaks.

The neighbours are found by the exact pruned search of ``search.py``
(``search='pruned'``, the default), which returns what comparing with every
stored demonstration (``search='brute'``) returns, only faster.

Threads: ``add`` may run while other threads classify. A classification
uses the stored demonstrations as they were when it started (an immutable
snapshot); one started after ``add`` returned sees the new demonstration.
A shallow copy of a classifier shares what is stored, never what either
adds afterwards.
"""
from __future__ import annotations

import hashlib
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import List, Optional, Sequence

import numpy as np

from ..dataset import Demonstration, check_finite
from .bins import DEFAULT_BINS, bins_distance, temporal_bins
from .distance import DistanceWeights
from .dtw import band_radius, dtw_kernel
from .features import FeatureOptions, clean_samples, features_from_samples
from .search import search as search_snapshot
from .store import DemonstrationStore, StoredView

METHODS = ('dtw', 'bins')
SEARCHES = ('pruned', 'brute')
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
    """A hash of the recording's time stamps and joint positions.

    Equal for copies of one recording, even when other columns of a copy
    differ: ``extra_set.csv`` repeats five grasps of ``test_set_1.csv`` with
    their tool pose shifted by one column. Leave-one-out holds copies out
    together, so a recording never votes for itself.
    """
    identity = np.ascontiguousarray(np.column_stack([demo.times, demo.joint_positions]))
    return hashlib.sha1(identity.tobytes()).hexdigest()


class PreparedDemonstration:
    """A demonstration with what every comparison needs, computed once.

    ``features`` (n, 23); for a stored demonstration, a view of the store's
    arena. The temporal bins are computed when first asked for.
    """

    __slots__ = ('demo', 'features', 'times', '_bins', '_n_bins', 'key')

    def __init__(self, demo: Demonstration, options: FeatureOptions, n_bins: int):
        check_finite(demo)
        samples = clean_samples(demo.samples, options)
        if samples.shape[0] < MINIMUM_SAMPLES:
            raise ValueError(
                f'demonstration {demo.source} has {len(demo)} samples; at least '
                f'{MINIMUM_SAMPLES} are needed'.replace('  ', ' '))
        self.demo = demo
        # The samples are clean already: the same features, without a second look.
        self.features = features_from_samples(samples, replace(options, drop_stale_first=False))
        self.times = samples[:, 0].copy()
        self._n_bins = n_bins
        self._bins = None
        self.key = content_key(demo)

    @property
    def bins(self) -> np.ndarray:
        if self._bins is None:
            self._bins = temporal_bins(self.features, self.times, self._n_bins)
        return self._bins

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
    search : {'pruned', 'brute'}
        How DTW neighbours are found: the exact pruned search (default) or
        by comparing with every stored demonstration. Both give the same
        neighbours.

    Attributes
    ----------
    stored_ : sequence of PreparedDemonstration
        What is stored, read-only (``fit``, ``add`` change it).
    last_counters_ : dict
        How the last pruned search went (``search.COUNTERS``: candidates,
        how many each bound pruned, alignments abandoned and completed).
    """

    def __init__(self, k: int = 3, method: str = 'dtw', band: Optional[float] = None,
                 weights: DistanceWeights = DistanceWeights(),
                 features: FeatureOptions = FeatureOptions(), n_bins: int = DEFAULT_BINS,
                 search: str = 'pruned'):
        self.k = k
        self.method = method
        self.band = band
        self.weights = weights
        self.features = features
        self.n_bins = n_bins
        self.search = search
        self._validate()
        self._use(DemonstrationStore())
        self._add_lock = threading.Lock()
        self._weights_array = weights.as_array()
        self.last_counters_: dict = {}

    def _validate(self) -> None:
        if not isinstance(self.k, (int, np.integer)) or self.k < 1:
            raise ValueError(f'k must be an integer >= 1, got {self.k!r}')
        if self.method not in METHODS:
            raise ValueError(f'method must be one of {METHODS}, got {self.method!r}')
        if self.search not in SEARCHES:
            raise ValueError(f'search must be one of {SEARCHES}, got {self.search!r}')
        if not isinstance(self.n_bins, (int, np.integer)) or self.n_bins < 1:
            raise ValueError(f'n_bins must be an integer >= 1, got {self.n_bins!r}')
        band_radius(10, 10, self.band)  # raises on a bad band

    @property
    def stored_(self) -> StoredView:
        """The stored demonstrations (prepared), read-only, in the order added."""
        return StoredView(self._snapshot)

    @stored_.setter
    def stored_(self, prepared: Sequence[PreparedDemonstration]) -> None:
        self._use(DemonstrationStore(prepared))

    def _use(self, store: DemonstrationStore) -> None:
        self._store = store
        self._snapshot = store.snapshot

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        del state['_add_lock']
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._add_lock = threading.Lock()

    def prepare(self, demo: Demonstration) -> PreparedDemonstration:
        """Features of a demonstration; raises ValueError if it cannot be classified."""
        return PreparedDemonstration(demo, self.features, self.n_bins)

    def fit(self, demonstrations: Sequence[Demonstration]) -> 'KNeighborsDTW':
        """Store labelled demonstrations (replacing any stored before)."""
        for demo in demonstrations:
            if not demo.label:
                raise ValueError(f'demonstration {demo.source} has no label')
        # Room for all first, then one at a time: no second copy of every
        # demonstration's features is ever held.
        store = DemonstrationStore()
        store.reserve([clean_samples(demo.samples, self.features).shape[0]
                       for demo in demonstrations])
        for demo in demonstrations:
            store.append(self.prepare(demo))
        self._use(store)
        return self

    def add(self, demo: Demonstration) -> None:
        """Store one more labelled demonstration: a neighbour from now on.

        Amortised O(1) in the number stored; safe while other threads classify
        (they go on with what was stored when they started). A shallow copy
        (``copy.copy``) shares the stored demonstrations but not what is
        added to it later: the copy's additions never show in the original,
        nor the original's in the copy.
        """
        if not demo.label:
            raise ValueError('cannot learn from a demonstration without a label')
        prepared = self.prepare(demo)
        with self._add_lock:
            snapshot = self._store.append_at(self._snapshot.count, prepared)
            if snapshot is None:
                # The store has grown past this classifier's view (a copy of
                # it added to it): go on in a store of our own.
                store = DemonstrationStore(list(StoredView(self._snapshot)))
                snapshot = store.append_at(self._snapshot.count, prepared)
                self._store = store
            self._snapshot = snapshot

    @property
    def labels_(self) -> List[str]:
        return sorted({p.demo.label for p in self.stored_})

    def __len__(self) -> int:
        return self._snapshot.count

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
        """The k nearest stored demonstrations, nearest first (ties: lower index first).

        ``exclude_keys`` leaves out stored demonstrations with those content
        keys (leave-one-out uses it to hold a demonstration and its copies out).
        """
        snapshot = self._snapshot
        if not snapshot.count:
            raise ValueError('the dataset is empty: nothing to compare with')
        k = self.k if not k else k
        if k < 1:
            raise ValueError(f'k must be >= 1, got {k!r}')
        query = demo if isinstance(demo, PreparedDemonstration) else self.prepare(demo)
        excluded = snapshot.indices_of(exclude_keys)
        if len(set(excluded)) == snapshot.count:
            raise ValueError('no stored demonstration left to compare with')
        if self.method == 'dtw' and self.search == 'pruned':
            indices, distances, self.last_counters_ = search_snapshot(
                snapshot, query.features, k, self._weights_array, self.band, excluded)
        else:
            indices, distances = self._brute_force(snapshot, query, k, excluded)
        items = snapshot.items
        return [Neighbour(int(i), items[i].demo.label, float(d), items[i].demo.source)
                for i, d in zip(indices, distances)]

    def _brute_force(self, snapshot, query, k, excluded):
        """Every distance, sorted (stable, so ties go to the lower index)."""
        left_out = set(excluded)
        candidates = [i for i in range(snapshot.count) if i not in left_out]
        distances = np.array([self.distance(query, snapshot.items[i]) for i in candidates])
        order = np.argsort(distances, kind='stable')[:k]
        return [candidates[o] for o in order], distances[order]

    def classify(self, demo, k: Optional[int] = None,
                 exclude_keys: Sequence[str] = ()) -> Classification:
        """Label, confidence and neighbours of one demonstration."""
        return vote(self.kneighbors(demo, k, exclude_keys))

    def classify_many(self, demonstrations: Sequence, k: Optional[int] = None,
                      exclude_keys: Optional[Sequence[Sequence[str]]] = None,
                      jobs: int = 1):
        """Classify each demonstration, ``jobs`` at a time; yields results in order.

        The compiled kernels release the GIL, so threads use several cores;
        each result is what ``classify`` gives alone.
        """
        if exclude_keys is None:
            exclude_keys = [()] * len(demonstrations)
        work = list(zip(demonstrations, exclude_keys))
        if jobs <= 1 or len(work) < 2:
            for demo, keys in work:
                yield self.classify(demo, k, keys)
            return
        with ThreadPoolExecutor(max_workers=jobs) as pool:
            yield from pool.map(lambda item: self.classify(item[0], k, item[1]), work)

    def predict(self, demonstrations: Sequence[Demonstration], jobs: int = 1) -> List[str]:
        return [result.label for result in self.classify_many(demonstrations, jobs=jobs)]


def warm_up() -> float:
    """Load (or compile, the first time) every compiled kernel; returns seconds taken.

    A node calls it at start so that its first request is not slow. The
    kernels are cached on disk (see ``_numba.py``), so this is quick from the
    second process on.
    """
    started = time.perf_counter()
    samples = np.zeros((6, 32))
    samples[:, 0] = np.arange(6) / 40.0
    samples[:, 31] = 1.0
    samples[:, 1] = np.linspace(0.0, 0.5, 6)
    other = samples.copy()
    other[:, 26] = np.linspace(0.0, 0.2, 6)
    other[:, 4] = np.linspace(0.0, 0.3, 6)  # another recording: its joints differ too
    demos = [Demonstration(samples, 'a'), Demonstration(other, 'b')]
    for band in (None, 0.5):
        for searching in SEARCHES:
            classifier = KNeighborsDTW(k=1, band=band, search=searching).fit(demos)
            classifier.add(Demonstration(other.copy(), 'c'))
            for demo in demos:
                classifier.kneighbors(demo)
                classifier.kneighbors(demo, exclude_keys=[content_key(demo)])
    return time.perf_counter() - started
