"""What the live recogniser compares with: the dataset files, read again when they grow.

The ``recognize_live`` node reads the same ``~dataset`` as the classifier
node; ``classify_action`` appends each confirmed demonstration to it. So the
file is watched (its size and modification time), and when it changed it is
read again and the classifier refitted: a node started on an empty or
missing dataset names parts once the first demonstration is confirmed.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

from ..classify.classifier import KNeighborsDTW
from ..dataset import DatasetError, Demonstration, read_dataset


@dataclass
class Loaded:
    """Labelled demonstrations read from the files, and what to tell about them."""

    demonstrations: List[Demonstration] = field(default_factory=list)
    problems: List[str] = field(default_factory=list)
    missing: bool = False

    def summary(self) -> str:
        counts: dict = {}
        for demo in self.demonstrations:
            counts[demo.label] = counts.get(demo.label, 0) + 1
        text = f'{len(self.demonstrations)} labelled demonstrations'
        if counts:
            text += ': ' + ', '.join(f'{label} {count}' for label, count in sorted(counts.items()))
        return text


def load(dataset: str, more: Sequence[str] = ()) -> Loaded:
    """The labelled demonstrations of ``dataset`` (which may not exist yet) and ``more``.

    Raises DatasetError for a file of ``more`` that cannot be read, or a
    dataset that exists but cannot be read.
    """
    loaded = Loaded()
    for index, path in enumerate([dataset] + list(more)):
        try:
            part = read_dataset(path)
        except DatasetError as error:
            if index == 0 and error.reason == 'no such file':
                loaded.missing = True
                continue
            raise
        loaded.demonstrations.extend(d for d in part if d.label)
        loaded.problems.extend(str(problem) for problem in part.problems)
    return loaded


def fitted(demonstrations: Sequence[Demonstration], k: Optional[int]) -> KNeighborsDTW:
    """A classifier of the live recogniser's kind (DTW, no band) storing ``demonstrations``;
    ``k`` None: chosen from what is stored, as the classifier's default."""
    return KNeighborsDTW(k=k).fit(list(demonstrations))


class FileWatch:
    """Whether a file changed since the last look (size, modification time; absent counts)."""

    def __init__(self, path: str):
        self.path = path
        self._seen = self._look()

    def _look(self) -> Optional[Tuple[int, int]]:
        try:
            status = os.stat(self.path)
        except OSError:
            return None
        return status.st_size, status.st_mtime_ns

    def changed(self) -> bool:
        now = self._look()
        if now == self._seen:
            return False
        self._seen = now
        return True
