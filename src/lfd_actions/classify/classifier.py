"""k-nearest-neighbour classification of demonstrations under DTW.

The distance between two demonstrations is their DTW cost divided by the sum
of their lengths, so that a long demonstration is not far from everything
merely for being long. Votes follow the study's tie rule: when labels tie,
the farthest of the k neighbours is dropped until the tie breaks.

By default k follows what is stored (``automatic_k``): at most 3, and never
more than the smallest label's count, so that a label taught once is not
outvoted by two stray neighbours of another. With travel features the query
is compared as it is and reflected left for right (``mirror.py``).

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
from dataclasses import replace
from typing import List, Optional, Sequence

import numpy as np

from ..dataset import Demonstration, check_finite
from .bins import DEFAULT_BINS, bins_distance, temporal_bins
from .distance import DistanceWeights
from .dtw import band_radius, dtw_kernel
from .features import FeatureOptions, clean_samples, features_from_samples, mirror_features
from .mirror import MIRRORS, merge, never_reflected
from .search import search as search_snapshot
from .store import DemonstrationStore, Snapshot, StoredView
from .voting import Classification, Neighbour, vote

METHODS = ('dtw', 'bins')
SEARCHES = ('pruned', 'brute')
MINIMUM_SAMPLES = 2
# The automatic k's ceiling: the study's k.
DEFAULT_K = 3


def automatic_k(label_counts) -> int:
    """k for stored labels with these counts: DEFAULT_K, at most the smallest count."""
    counts = [count for count in label_counts if count > 0]
    return max(1, min([DEFAULT_K] + counts))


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


class _Facts:
    """What a snapshot's classification needs beyond the series, computed once."""

    __slots__ = ('snapshot', 'label_counts', 'mirror_excluded', 'mirror_pairs')

    def __init__(self, snapshot: Snapshot):
        self.snapshot = snapshot
        counts: dict = {}
        for item in snapshot.items[:snapshot.count]:
            counts[item.demo.label] = counts.get(item.demo.label, 0) + 1
        self.label_counts = counts
        self.mirror_excluded: Optional[List[int]] = None
        self.mirror_pairs: frozenset = frozenset()


class KNeighborsDTW:
    """k-NN classifier of demonstrations.

    Parameters
    ----------
    k : int or None
        Neighbours that vote; None (default): ``automatic_k`` of what is
        stored, so it follows the store as it grows.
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
    mirror : {'auto', 'on', 'off'}
        Compare with the query reflected left for right too (travel
        features only): 'auto' (default) but for labels taught as mirror
        images of each other, 'on' always, 'off' never (``mirror.py``).

    Attributes
    ----------
    stored_ : sequence of PreparedDemonstration
        What is stored, read-only (``fit``, ``add`` change it).
    last_counters_ : dict
        How the last pruned search went (``search.COUNTERS``: candidates,
        how many each bound pruned, alignments abandoned and completed).
    last_reflected_counters_ : dict
        The same for the last query's reflected search (empty: none).
    """

    def __init__(self, k: Optional[int] = None, method: str = 'dtw', band: Optional[float] = None,
                 weights: DistanceWeights = DistanceWeights(),
                 features: FeatureOptions = FeatureOptions(), n_bins: int = DEFAULT_BINS,
                 search: str = 'pruned', mirror: str = 'auto'):
        self.k = k
        self.method = method
        self.band = band
        self.weights = weights
        self.features = features
        self.n_bins = n_bins
        self.search = search
        self.mirror = mirror
        self._facts: Optional[_Facts] = None
        self._validate()
        self._use(DemonstrationStore())
        self._add_lock = threading.Lock()
        self._weights_array = weights.as_array()
        self.last_counters_: dict = {}
        self.last_reflected_counters_: dict = {}

    def _validate(self) -> None:
        if self.k is not None and (not isinstance(self.k, (int, np.integer)) or self.k < 1):
            raise ValueError(f'k must be an integer >= 1 (or None: automatic), got {self.k!r}')
        if self.mirror not in MIRRORS:
            raise ValueError(f'mirror must be one of {MIRRORS}, got {self.mirror!r}')
        if self.mirror == 'on' and not self.features.mirrorable:
            raise ValueError(f'mirror needs the travel features, not {self.features.kind}')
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
        state['_facts'] = None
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

    def _facts_of(self, snapshot: Snapshot) -> _Facts:
        facts = self._facts
        if facts is None or facts.snapshot is not snapshot:
            facts = _Facts(snapshot)
            self._facts = facts  # one rebinding: a copy or another thread recomputes its own
        return facts

    @property
    def label_counts_(self) -> dict:
        """label -> how many demonstrations of it are stored."""
        return dict(self._facts_of(self._snapshot).label_counts)

    @property
    def k_(self) -> int:
        """The k used now: ``k``, or ``automatic_k`` of what is stored."""
        return self._k_for(self._snapshot)

    def _k_for(self, snapshot: Snapshot) -> int:
        if self.k is not None:
            return int(self.k)
        return automatic_k(self._facts_of(snapshot).label_counts.values())

    @property
    def mirroring_(self) -> bool:
        """Whether queries are also compared reflected left for right."""
        return self.mirror != 'off' and self.features.mirrorable

    def precompute(self) -> None:
        """Work out now what the next classification of this store needs (the label
        counts, the mirror pairs: a few searches), so that no query waits for it."""
        self.mirror_pairs_

    @property
    def mirror_pairs_(self) -> frozenset:
        """Pairs of labels found to be mirror images of each other (mirror 'auto')."""
        if self.mirroring_:
            never_reflected(self, self._snapshot)
        return self._facts_of(self._snapshot).mirror_pairs

    def __len__(self) -> int:
        return self._snapshot.count

    def distance(self, query: PreparedDemonstration, stored: PreparedDemonstration,
                 cutoff: float = np.inf, reflected: bool = False) -> float:
        """Distance between two prepared demonstrations (inf if above ``cutoff``).

        ``reflected``: between the query reflected left for right and ``stored``.
        """
        if self.method == 'bins':
            bins = mirror_features(query.bins) if reflected else query.bins
            return bins_distance(bins, stored.bins, self.weights)
        length = len(query) + len(stored)
        radius = band_radius(len(query), len(stored), self.band)
        features = mirror_features(query.features) if reflected else query.features
        cost = dtw_kernel(features, stored.features, self._weights_array, radius,
                          cutoff * length)
        return float(cost) / length

    def kneighbors(self, demo, k: Optional[int] = None,
                   exclude_keys: Sequence[str] = ()) -> List[Neighbour]:
        """The k nearest stored demonstrations, nearest first (ties: lower index first).

        ``exclude_keys`` leaves out stored demonstrations with those content
        keys (leave-one-out uses it to hold a demonstration and its copies out).
        With mirroring, each stored demonstration is as near as the nearer of
        the query and its reflection (``Neighbour.mirrored`` says which).
        """
        snapshot = self._snapshot
        if not snapshot.count:
            raise ValueError('the dataset is empty: nothing to compare with')
        k = self._k_for(snapshot) if not k else k
        if k < 1:
            raise ValueError(f'k must be >= 1, got {k!r}')
        query = demo if isinstance(demo, PreparedDemonstration) else self.prepare(demo)
        excluded = snapshot.indices_of(exclude_keys)
        if len(set(excluded)) == snapshot.count:
            raise ValueError('no stored demonstration left to compare with')
        unreflected = never_reflected(self, snapshot) if self.mirroring_ else None
        found = [(i, d, False) for i, d in self._nearest(snapshot, query, False, k, excluded)]
        counters, reflected_counters = self.last_counters_, {}
        if unreflected is not None:
            left_out = set(excluded) | set(unreflected)
            if len(left_out) < snapshot.count:
                # Nothing reflected farther than the k-th found unreflected can
                # enter the k nearest of the two.
                beyond = found[k - 1][1] if len(found) == k else np.inf
                reflected = self._nearest(snapshot, query, True, k, sorted(left_out), beyond)
                reflected_counters = self.last_counters_
                found = merge([f[:2] for f in found], reflected, k)
        self.last_counters_, self.last_reflected_counters_ = counters, reflected_counters
        items = snapshot.items
        return [Neighbour(int(i), items[i].demo.label, float(d), items[i].demo.source, bool(m))
                for i, d, m in found]

    def _nearest(self, snapshot, query, reflected: bool, k: int, excluded, beyond=np.inf):
        """(index, distance) of the k nearest to the query (or its reflection);
        the pruned search may leave out those farther than ``beyond``."""
        if self.method == 'dtw' and self.search == 'pruned':
            features = mirror_features(query.features) if reflected else query.features
            indices, distances, self.last_counters_ = search_snapshot(
                snapshot, features, k, self._weights_array, self.band, excluded, beyond)
        else:
            indices, distances = self._brute_force(snapshot, query, k, excluded, reflected)
            self.last_counters_ = {}
        return [(int(i), float(d)) for i, d in zip(indices, distances)]

    def _brute_force(self, snapshot, query, k, excluded, reflected=False):
        """Every distance, sorted (stable, so ties go to the lower index)."""
        left_out = set(excluded)
        candidates = [i for i in range(snapshot.count) if i not in left_out]
        distances = np.array([self.distance(query, snapshot.items[i], reflected=reflected)
                              for i in candidates])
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
            classifier.precompute()  # the reflected search, and the mirror pairs
            classifier.add(Demonstration(other.copy(), 'c'))
            for demo in demos:
                classifier.kneighbors(demo)
                classifier.kneighbors(demo, exclude_keys=[content_key(demo)])
    return time.perf_counter() - started
