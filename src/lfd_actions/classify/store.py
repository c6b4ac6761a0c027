"""The stored demonstrations of a classifier, laid out for the search.

``DemonstrationStore`` keeps the stored series column by column in one flat
array (the arena), with their envelopes beside them. It only ever appends,
and publishes what it holds as an immutable ``Snapshot``: a reader (a
classification running in another thread) keeps the snapshot it started
with, while ``append`` writes past the end of it and then replaces the
snapshot. Appending is amortised O(1): the arrays grow geometrically, and
only when they grow are the features copied.
"""
from __future__ import annotations

import threading
from typing import Dict, Iterable, List, NamedTuple, Sequence

import numpy as np

from .bounds import block_envelopes, envelope
from .features import N_FEATURES

# Samples of a stored series per block of the coarse bound.
BLOCK = 32


class Snapshot(NamedTuple):
    """What a store held at one moment; never changes once published."""

    count: int
    items: list                # the store's list; only items[:count] belong here
    arena: np.ndarray          # every stored series, (23, m) each, one after another
    starts: np.ndarray         # where each series starts in the arena
    lengths: np.ndarray
    lowers: np.ndarray         # 23 values per stored series: its envelope
    uppers: np.ndarray
    block_lowers: np.ndarray   # block envelopes, (23, blocks) each, one after another
    block_uppers: np.ndarray
    block_starts: np.ndarray   # where each series' block envelopes start
    block: int                 # samples per block
    by_key: Dict[str, List[int]]  # content key -> indices (may list some >= count)

    def indices_of(self, keys: Iterable[str]) -> List[int]:
        return [i for key in keys for i in self.by_key.get(key, ()) if i < self.count]


class StoredView(Sequence):
    """The prepared demonstrations of a snapshot, read-only, indexable."""

    def __init__(self, snapshot: Snapshot):
        self._snapshot = snapshot

    def __len__(self) -> int:
        return self._snapshot.count

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        count = self._snapshot.count
        if index < 0:
            index += count
        if not 0 <= index < count:
            raise IndexError(f'stored demonstration {index} of {count}')
        return self._snapshot.items[index]

    def __repr__(self) -> str:
        return f'StoredView({self._snapshot.count} demonstrations)'


class DemonstrationStore:
    """Append-only features and envelopes of prepared demonstrations.

    ``snapshot`` is safe to read from any thread at any time; ``append`` and
    ``extend`` serialise among themselves. Each stored item's ``features``
    becomes a view of the arena (an (m, 23) transpose of its columns: one
    copy of the features in memory).
    """

    def __init__(self, prepared: Iterable = (), block: int = BLOCK):
        self._lock = threading.Lock()
        self.block = block
        self._items: list = []
        self._by_key: Dict[str, List[int]] = {}
        self._used = 0
        self._blocks_used = 0
        self._arena = np.empty(0)
        self._block_lowers = np.empty(0)
        self._block_uppers = np.empty(0)
        self._starts = np.empty(0, dtype=np.int64)
        self._lengths = np.empty(0, dtype=np.int64)
        self._block_starts = np.empty(0, dtype=np.int64)
        self._lowers = np.empty(0)
        self._uppers = np.empty(0)
        self._snapshot = self._publish()
        self.extend(prepared)

    @property
    def snapshot(self) -> Snapshot:
        return self._snapshot

    def __len__(self) -> int:
        return self._snapshot.count

    def append(self, prepared) -> None:
        self.extend([prepared])

    def append_at(self, count: int, prepared):
        """Append if the store holds exactly ``count`` items; the new snapshot, else None."""
        with self._lock:
            if len(self._items) != count:
                return None
            self._extend([prepared])
            return self._snapshot

    def __getstate__(self) -> dict:
        state = dict(self.__dict__)
        del state['_lock']
        state['_snapshot'] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.Lock()
        self._snapshot = self._publish()

    def reserve(self, lengths: Sequence[int]) -> None:
        """Make room for more series of these lengths (so that adding them copies nothing)."""
        with self._lock:
            self._reserve(len(self._items) + len(lengths),
                          self._used + N_FEATURES * sum(lengths),
                          self._blocks_used + N_FEATURES * sum(self._blocks(n) for n in lengths))

    def extend(self, prepared: Iterable) -> None:
        with self._lock:
            self._extend(list(prepared))

    def _extend(self, new: list) -> None:
        if new:
            self._reserve(len(self._items) + len(new),
                          self._used + N_FEATURES * sum(len(p) for p in new),
                          self._blocks_used + N_FEATURES * sum(self._blocks(len(p)) for p in new))
            for item in new:
                rows = len(item)
                blocks = self._blocks(rows)
                index = len(self._items)
                columns = self._columns(self._used, rows)
                columns[:] = np.asarray(item.features, dtype=np.float64).T
                item.features = columns.T
                self._starts[index] = self._used
                self._lengths[index] = rows
                self._block_starts[index] = self._blocks_used
                span = slice(N_FEATURES * index, N_FEATURES * (index + 1))
                envelope(columns, self._lowers[span], self._uppers[span])
                span = slice(self._blocks_used, self._blocks_used + N_FEATURES * blocks)
                block_envelopes(columns, self.block, self._block_lowers[span].reshape(N_FEATURES, blocks),
                                self._block_uppers[span].reshape(N_FEATURES, blocks))
                self._used += N_FEATURES * rows
                self._blocks_used += N_FEATURES * blocks
                self._items.append(item)
                self._by_key.setdefault(item.key, []).append(index)
            self._snapshot = self._publish()

    def _blocks(self, rows: int) -> int:
        return (rows + self.block - 1) // self.block

    def _columns(self, start: int, rows: int) -> np.ndarray:
        return self._arena[start:start + N_FEATURES * rows].reshape(N_FEATURES, rows)

    def _publish(self) -> Snapshot:
        return Snapshot(len(self._items), self._items, self._arena, self._starts,
                        self._lengths, self._lowers, self._uppers, self._block_lowers,
                        self._block_uppers, self._block_starts, self.block, self._by_key)

    def _reserve(self, count: int, used: int, blocks_used: int) -> None:
        """Grow the arrays (into new ones: old snapshots keep the old) to hold this much."""
        if used > self._arena.shape[0]:
            self._arena = _grown(self._arena, max(used, self._arena.shape[0] * 3 // 2))
            for index, item in enumerate(self._items):
                item.features = self._columns(self._starts[index], self._lengths[index]).T
        if blocks_used > self._block_lowers.shape[0]:
            capacity = max(blocks_used, self._block_lowers.shape[0] * 3 // 2)
            self._block_lowers = _grown(self._block_lowers, capacity)
            self._block_uppers = _grown(self._block_uppers, capacity)
        if count > self._starts.shape[0]:
            capacity = max(count, 2 * self._starts.shape[0])
            self._starts = _grown(self._starts, capacity)
            self._lengths = _grown(self._lengths, capacity)
            self._block_starts = _grown(self._block_starts, capacity)
            self._lowers = _grown(self._lowers, N_FEATURES * capacity)
            self._uppers = _grown(self._uppers, N_FEATURES * capacity)


def _grown(array: np.ndarray, capacity: int) -> np.ndarray:
    """A copy of ``array`` with room for ``capacity`` entries along its first axis."""
    grown = np.empty((capacity,) + array.shape[1:], dtype=array.dtype)
    grown[:array.shape[0]] = array
    return grown
