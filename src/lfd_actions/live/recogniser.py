"""The primitive in progress named while it is demonstrated (no ROS here).

``LiveRecogniser`` is fed the stream's samples one at a time (``add``: the
32-number rows of the dataset format, as the recorder pairs them) and, at
each ``update``, says what the arm is doing (``LiveState``): the label of
the part in progress or ``idle``, its vote share, how far through its
nearest stored primitive it has come, when it began, where it seems to be
going, and the parts finished so far. ``finish`` gives the final partition
of everything since the stream (re)started: ``segment_and_classify``'s,
the very call ``classify_action -g`` makes, on the same samples.

How a part is found while it is going on (``online``): the segmentation's
motion proposals, looked for in the last ``context`` seconds only, are the
possible starts of the next part; each is aligned with the stored primitives
as samples come (``alignments``), so an update costs the same however long
the stream has run. At every update the part in progress as one stored
primitive's beginning is weighed against the same samples cut at a
proposal: a whole stored primitive before it and the beginning of one of
another label after it, in the raw DTW costs the segmentation's search uses.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional, Tuple

import numpy as np

from ..classify.features import stale_first_sample
from ..dataset import VALUES_PER_SAMPLE, Demonstration
from ..segment.options import SegmentationOptions
from ..segment.segmentation import Segmentation, segment_and_classify
from .alignments import StoredSet, carried_end
from .online import PartTracker
from .options import LiveOptions

IDLE = 'idle'
# A sample this soon after the last one kept, as a fraction of the stored
# primitives' interval, is left out: a 100 Hz driver's stream is compared
# with primitives recorded at 40 Hz (parts would otherwise be longer, in
# samples, than the search's stretch allows).
THIN = 0.9
EMPTY_DATASET = 'the dataset is empty: nothing to compare with'


@dataclass(frozen=True)
class LivePart:
    """A part finished while the stream went on: samples [start, end) since the (re)start."""

    label: str
    confidence: float
    start_time: float
    end_time: float
    start: int
    end: int


@dataclass(frozen=True)
class LiveState:
    """What the arm is doing at ``stamp`` (the latest sample's time)."""

    stamp: float
    label: str = IDLE
    confidence: float = 0.0
    progress: float = 0.0
    started: float = float('nan')
    predicted_position: Optional[Tuple[float, float, float]] = None
    predicted_orientation: Optional[Tuple[float, float, float, float]] = None
    tool_position: Optional[Tuple[float, float, float]] = None
    parts: Tuple[LivePart, ...] = ()
    reason: str = ''
    moving: bool = False
    samples: int = 0

    @property
    def idle(self) -> bool:
        return self.label == IDLE


class LiveRecogniser:
    """Streaming recognition of the primitives of one stream of samples.

    Parameters
    ----------
    classifier : KNeighborsDTW
        Its stored primitives and its vote name the parts (may be empty:
        every state is then idle, with the reason).
    options : SegmentationOptions
        The motion thresholds and part limits, as ``-g`` uses them.
    live : LiveOptions
        The live recogniser's own settings.
    """

    def __init__(self, classifier, options: SegmentationOptions = SegmentationOptions(),
                 live: LiveOptions = LiveOptions()):
        self.options = options
        self.live = live
        self.classifier = classifier
        self._stored: Optional[StoredSet] = None
        self.use(classifier)
        self.restart('no samples yet')

    # -- what is stored ---------------------------------------------------------------
    def use(self, classifier) -> None:
        """Compare with ``classifier``'s stored primitives from now on (say, after one was added)."""
        self.classifier = classifier
        self._stored = StoredSet.of(classifier, self.options.search_stride) if len(classifier) else None
        tracker = getattr(self, '_tracker', None)
        if tracker is not None:
            tracker.use(self._stored)

    # -- the stream ---------------------------------------------------------------------
    def restart(self, reason: str) -> None:
        """Forget the stream (the parts finished too) and start afresh; idle says ``reason``."""
        self._rows = np.empty((256, VALUES_PER_SAMPLE))
        self._count = 0
        self._base = 0
        self._stale_checked = False
        self._reason = reason
        self._shown: Optional[LiveState] = None    # the label on show, and since when its rival won
        self._rival = ('', float('nan'))
        self._tracker = PartTracker(self._stored, self.options, self.live, self.classifier)

    @property
    def samples(self) -> np.ndarray:
        """The stream's samples since the (re)start (a view; do not modify)."""
        return self._rows[:self._count]

    def add(self, row) -> str:
        """Take one sample; '' if taken (or thinned out), else why it was dropped.

        A gap of more than ``max_gap`` seconds before it ends the part in
        progress and starts afresh (the state says so until the next part).
        """
        row = np.asarray(row, dtype=np.float64).reshape(-1)
        if row.shape[0] != VALUES_PER_SAMPLE:
            return f'a sample has {VALUES_PER_SAMPLE} values, got {row.shape[0]}'
        if not np.all(np.isfinite(row)):
            return 'sample holds NaN or infinite values'
        if self._count:
            last = self._rows[self._count - 1, 0]
            if row[0] <= last:
                return (f'stamp {row[0]:.3f} s is not after the last one ({last:.3f} s): '
                        'out of order or repeated')
            # After a single sample the gap is a stale first sample's (the
            # recorder's leftover from before the motion): update() drops it.
            if row[0] - last > self.live.max_gap and self._count > 1:
                self.restart(f'a gap of {row[0] - last:.1f} s in the samples: started afresh')
        if self._count and self._stored is not None and \
                row[0] - self._rows[self._count - 1, 0] < THIN * self._stored.interval:
            return ''  # faster than the stored primitives were recorded: thinned to their rate
        if self._count >= self.live.max_samples:
            self.restart(f'{self._count} samples without a gap or a rest: started afresh')
        if self._count == self._rows.shape[0]:
            grown = np.empty((2 * self._rows.shape[0], VALUES_PER_SAMPLE))
            grown[:self._count] = self._rows[:self._count]
            self._rows = grown
        self._rows[self._count] = row
        self._count += 1
        return ''

    def update(self, now: Optional[float] = None) -> LiveState:
        """Process the samples taken since the last update; what the arm is doing now.

        With ``now`` (the stream's clock), a stream silent for more than
        ``max_gap`` seconds ends the part in progress and starts afresh, as a
        gap does.
        """
        count = self._count
        if now is not None and count and now - self._rows[count - 1, 0] > self.live.max_gap:
            self.restart(f'no samples for {now - self._rows[count - 1, 0]:.1f} s: started afresh')
            return LiveState(now, reason=self._reason)
        stamp = float(self._rows[count - 1, 0]) if count else float('nan')
        if self._stored is None:
            return LiveState(stamp, reason=EMPTY_DATASET, samples=count)
        if count - self._base < 3:
            return LiveState(stamp, reason=self._reason, samples=count)
        if not self._stale_checked:
            self._stale_checked = True
            if self.classifier.features.drop_stale_first and stale_first_sample(
                    self._rows[:count, 0], self._rows[:count, 25:28]):
                self._base = 1
        rows = self._rows[:count]
        decision = self._tracker.update(rows, self._base)
        if decision.label is None:
            self._shown = None
            reason = decision.reason or self._reason
            return LiveState(stamp, reason=reason, parts=self._parts(rows), moving=decision.moving,
                             samples=count, tool_position=tuple(rows[-1, 25:28]))
        self._reason = 'the arm is still'
        return self._steady(self._state(rows, decision, stamp))

    def _steady(self, state: LiveState) -> LiveState:
        """The label shown: a new one once it has been the verdict for ``confirm`` seconds."""
        shown = self._shown
        if shown is None or shown.label == state.label or state.idle or shown.idle:
            self._shown, self._rival = state, ('', float('nan'))
            return state
        rival, since = self._rival
        if rival != state.label:
            self._rival = rival, since = state.label, state.stamp
        if state.stamp - since >= self.live.confirm - 1e-9:
            self._shown, self._rival = state, ('', float('nan'))
            return state
        # Still the label on show, with what is known now of where things stand.
        return replace(shown, stamp=state.stamp, tool_position=state.tool_position,
                       parts=state.parts, moving=state.moving, samples=state.samples)

    def _parts(self, rows) -> Tuple[LivePart, ...]:
        return tuple(LivePart(label, confidence, float(rows[a, 0]), float(rows[b - 1, 0]), a, b)
                     for a, b, label, confidence in self._tracker.finished)

    def _state(self, rows, decision, stamp) -> LiveState:
        stored = self._stored
        start = decision.start
        nearest = decision.nearest
        position, orientation = carried_end(rows[start], stored.end_position[nearest],
                                            stored.end_rotation[nearest], self.classifier.features)
        return LiveState(stamp, decision.label, decision.confidence, decision.progress,
                         float(rows[start, 0]), tuple(float(v) for v in position),
                         tuple(float(v) for v in orientation), tuple(rows[-1, 25:28]),
                         self._parts(rows), decision.reason, decision.moving, self._count)

    def finish(self) -> Segmentation:
        """The final partition of the samples since the (re)start: what ``-g`` gives for them."""
        if self._stored is None:
            return Segmentation([], EMPTY_DATASET)
        demo = Demonstration(self._rows[:self._count].copy(), '', 'live')
        return segment_and_classify(self.classifier, demo, self.options)


def warm_up() -> float:
    """Load (or compile, the first time) the live kernel; returns the seconds it took."""
    import time

    from ..classify.classifier import KNeighborsDTW
    from ..classify.synthetic import make_dataset, make_demonstration
    started = time.perf_counter()
    rng = np.random.default_rng(0)
    recogniser = LiveRecogniser(KNeighborsDTW(k=1).fit(make_dataset(1, seed=0)))
    for row in make_demonstration('lift', rng).samples[::4]:
        recogniser.add(row)
        recogniser.update()
    return time.perf_counter() - started
