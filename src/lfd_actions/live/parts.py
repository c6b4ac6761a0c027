"""What the live tracker (``online.PartTracker``) works with and concludes, one record each.

``View`` is what one update sees of the stream, ``Cut`` a way of cutting the
part in progress and ``Weighing`` the latest weighing of it, ``Decision`` what
an update concludes (the label shown), ``FinishedPart`` a part the tracker
ended.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Optional

import numpy as np

from ..segment.motion import Motion


class FinishedPart(NamedTuple):
    """A part the tracker ended: samples [start, end), its label and vote share."""

    start: int
    end: int
    label: str
    confidence: float


class View(NamedTuple):
    """What one update sees (``_look``): samples so far and their times, the first of the
    latest ``context`` seconds (``tail``), their motion analysis and ``raw_moving``, and
    the current rest: its first sample (n while moving) and its seconds."""

    n: int
    times: np.ndarray
    tail: int
    motion: Motion
    raw: np.ndarray
    moving_now: bool
    still_from: int
    still_for: float


class Cut(NamedTuple):
    """The part in progress cut at ``start``: what the two sides cost and may be called."""

    cost: float             # raw DTW cost: a whole stored primitive before, a beginning after
    start: int              # where the new part begins
    end: int                # where the part before it ends (at ``start``, or where the rest before it began)
    before: int             # label index of the part before
    touching: bool          # no rest between them: the new part may not take ``before``

    @property
    def barred(self) -> int:
        """The label index the new part may not have (-1: none)."""
        return self.before if self.touching else -1


class Weighing(NamedTuple):
    """The latest update's weighing: the part as one primitive's beginning, and the cheapest cut."""
    one_part: float
    cut: Optional[Cut]


@dataclass
class Decision:
    """What the tracker concluded at one update; ``label`` None: idle."""

    label: Optional[str] = None
    confidence: float = 0.0
    progress: float = 0.0
    start: int = 0
    nearest: int = 0
    reason: str = ''
    moving: bool = False
