"""Where the part in progress began, and what it is, decided as samples come.

``PartTracker.update`` looks at the latest ``context`` seconds with the
segmentation's motion analysis (``segment.motion.analyse_motion``, the
proposals ``-g`` cuts at: pauses, dips, turns, gripper changes) and keeps an
``Alignment`` for the part in progress and for each proposal after its
start. It then weighs, in the search's raw DTW costs,

* the part in progress as the beginning of one stored primitive, against
* the same samples cut at a proposal: a whole stored primitive up to it
  (or up to the still span before it), then the beginning of one of another
  label.

When a cut is cheaper the new part's label is shown at once; the cut is
made (the part before it finished) once the new part has led for
``commit_after`` seconds. A part that comes to rest is over when it is
``done_progress`` through its match, or after ``hold`` seconds of rest.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..classify.voting import Neighbour, vote
from ..dataset import Demonstration
from ..segment.motion import analyse_motion, hysteresis
from ..segment.options import SegmentationOptions
from .alignments import Alignment, StoredSet, nearest
from .options import LiveOptions

STILL = 'the arm is still'
UNLIKE = 'the motion is unlike any stored primitive (longer than all)'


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


def _interval(times: np.ndarray) -> float:
    """The typical time between samples, of the latest 40."""
    gaps = np.diff(times[-41:])
    gaps = np.sort(gaps[gaps > 0])
    return float(gaps[gaps.size // 2]) if gaps.size else 0.025


def raw_moving(motion, options: SegmentationOptions) -> np.ndarray:
    """Moving by the speeds' hysteresis alone (no minimum durations): the latest guess."""
    high = ((motion.tool_speed > options.tool_speed_start)
            | (motion.joint_speed > options.joint_speed_start)
            | (motion.finger_speed > options.finger_speed_start))
    low = ((motion.tool_speed > options.tool_speed_stop)
           | (motion.joint_speed > options.joint_speed_stop)
           | (motion.finger_speed > options.finger_speed_stop))
    return hysteresis(high, low)


class PartTracker:
    """The online partition of one stream (see the module docstring)."""

    def __init__(self, stored: Optional[StoredSet], options: SegmentationOptions,
                 live: LiveOptions, classifier):
        self.stored = stored
        self.options = options
        self.live = live
        self.classifier = classifier
        self.features = replace(classifier.features, drop_stale_first=False)
        self.finished: List[Tuple[int, int, str, float]] = []
        self._moving = np.zeros(0, dtype=bool)
        self._start: Optional[int] = None
        self._starts: Dict[int, Alignment] = {}
        self._previous = -1          # label index of the part before, when it touches this one
        self._lead = 0               # samples of rest before a part cut in mid-motion
        self._named_starts = set()   # starts of parts whose label has been shown
        self._shown: Dict[int, str] = {}   # the label shown for each part (by start)

    def use(self, stored: Optional[StoredSet]) -> None:
        """Other stored primitives: align afresh from the same starts."""
        self.stored = stored
        self._starts = {}
        self._previous = -1
        if stored is None:
            self._start = None

    def _alignment(self, start: int) -> Alignment:
        found = self._starts.get(start)
        if found is None:
            # A start in mid-motion gets the rest the stored primitives begin with.
            lead = self._lead if self._moving[start] else 0
            found = Alignment(self.stored, start, self.options.max_stretch, self.features, lead)
            self._starts[start] = found
        return found

    # -- one update ------------------------------------------------------------------
    def update(self, rows: np.ndarray, base: int) -> Decision:
        n = rows.shape[0]
        if self._moving.shape[0] < n:
            grown = np.zeros(max(n, 2 * self._moving.shape[0]), dtype=bool)
            grown[:self._moving.shape[0]] = self._moving
            self._moving = grown
        times = rows[:, 0]
        interval = _interval(times)
        self._lead = int(round(self.options.lead_in / interval))
        tail = max(base, n - int(round(self.live.context / interval)))
        motion = analyse_motion(Demonstration(rows[tail:n]), self.options, self.features)
        self._moving[tail:n] = motion.moving
        raw = raw_moving(motion, self.options)
        moving_now = bool(raw[-1])
        if moving_now:
            still_from = n
        else:
            moving_at = np.flatnonzero(raw)
            still_from = tail + int(moving_at[-1]) + 1 if moving_at.size else tail
        still_for = float(times[n - 1] - times[still_from]) if still_from < n else 0.0

        if self._start is None:
            if not moving_now:
                return Decision(reason=STILL)
            onset = tail + _last_run_start(raw)
            earliest = max(base, self.finished[-1][1] if self.finished else 0)
            start = onset
            while start > earliest and times[onset] - times[start - 1] <= self.options.lead_in + 1e-9:
                start -= 1
            self._start = start
            self._starts = {}
            self._previous = -1
        start = self._start
        if times[n - 1] - times[start] > self.options.max_segment:
            self._finish_part(rows, start, n, -1)
            return Decision(reason=STILL, moving=moving_now)

        proposals = self._proposals(motion, raw, tail, start, times, n)
        self._keep(start, proposals, tail)
        for alignment in self._starts.values():
            alignment.extend(rows)

        current = self._starts[start]
        one_part = current.prefix_costs(self._previous).min()
        best = (one_part, None, None, -1, True)
        for c, alignment in self._starts.items():
            if c == start or alignment.rows == 0:
                continue
            for end in self._ends(start, c, times):
                whole = current.whole_cost(end)
                if whole is None:
                    continue
                whole = whole.copy()
                if self._previous >= 0:
                    whole[self._previous] = np.inf
                touching = self._touching(end, c)
                cost, before = _cut_cost(whole, alignment.prefix_costs(), touching)
                if cost < best[0]:
                    best = (cost, c, end, before, touching)
        self.last_weighing = (one_part, best)
        _, cut, end, before, touching = best
        exclude = before if touching else -1   # the label the new part may not have
        if cut is not None and not self._nameable(self._starts[cut], exclude):
            cut = None  # too little evidence since the cut to tell what it is
        if cut is not None and times[n - 1] - times[cut] >= self.live.commit_after:
            self._finish_part(rows, start, end, before)
            self._start = start = cut
            self._previous = exclude
            self._starts = {c: a for c, a in self._starts.items() if c >= cut}
            current = self._starts[cut]
            cut = None
        shown_as, barred = (self._starts[cut], exclude) if cut is not None else (current, self._previous)
        decision = self._named(shown_as, barred)
        decision.moving = moving_now
        if decision.label is not None and decision.start not in self._named_starts:
            if not self._first_name(shown_as, decision, barred):
                decision = Decision(reason='starting to move', moving=moving_now)
            else:
                self._named_starts.add(decision.start)
        if decision.label is not None:
            self._shown[decision.start] = decision.label
        if not moving_now and still_for >= self.options.min_pause:
            if decision.progress >= self.live.done_progress or still_for >= self.live.hold:
                self._finish_part(rows, start, max(start + 1, still_from), -1)
                self._start = None
                self._starts = {}
                return Decision(reason=STILL)
            if decision.label is not None:
                decision.reason = 'holding still'
        return decision

    def _proposals(self, motion, raw, tail, start, times, n) -> List[int]:
        """Possible starts of the next part: the proposals after the current part's start."""
        found = set(tail + c for c in motion.candidates)
        # A motion after a rest inside the part: it may start the next part,
        # with the rest the stored primitives begin with (lead_in).
        onset = tail + _last_run_start(raw)
        if onset > tail and raw[onset - tail] and not raw[onset - tail - 1]:
            found.add(onset)
            lead = onset
            while lead > start and times[onset] - times[lead - 1] <= self.options.lead_in + 1e-9:
                lead -= 1
            found.add(lead)
        shortest = self.options.min_segment - 1e-9
        return sorted(c for c in found if c > start + 1 and times[c - 1] - times[start] >= shortest
                      and c < n)

    def _keep(self, start: int, proposals: List[int], tail: int) -> None:
        """Alignments for the part's start and its latest proposals; settled ones stay."""
        keep = {start: self._alignment(start)}
        settled = [c for c in self._starts if start < c < tail]
        for c in sorted(set(settled) | set(proposals))[-self.live.max_starts:]:
            keep[c] = self._alignment(c)
        self._starts = keep

    def _ends(self, start: int, cut: int, times) -> List[int]:
        """Where the part before ``cut`` may end: at it, or where the rest before it began."""
        ends = [cut]
        moving = self._moving
        a = cut
        while a > start + 1 and not moving[a - 1]:
            a -= 1
        if a < cut and a > start + 1:
            ends.append(a)
        shortest = self.options.min_segment - 1e-9
        return [e for e in ends if times[e - 1] - times[start] >= shortest]

    def _touching(self, end: int, cut: int) -> bool:
        """Whether parts [.., end) and [cut, ..) follow one another with no pause between them.

        Only such neighbours are kept apart in label (one motion is not cut
        into two of a kind). A pause between two motions, the stream's own
        ``moving`` saying so, lets the next one be named freely: unlike a
        recorded chain the stream holds motions that are no stored
        primitive (the approach to a start pose, homing) and repeats (two
        pushes), and the label such a motion got must not forbid the next's.
        """
        moving = self._moving
        return end == cut and bool(moving[cut - 1]) and bool(moving[cut])

    def _nameable(self, alignment: Alignment, exclude: int) -> bool:
        """Whether a new part has shown enough to be named (its motion, its vote)."""
        if alignment.start in self._named_starts:
            return True
        if alignment.travel < self.live.min_travel:
            return False
        named = self._named(alignment, exclude)
        return named.label is not None and self._first_name(alignment, named, exclude)

    def _first_name(self, alignment: Alignment, named: Decision, exclude: int) -> bool:
        """Whether a part not named yet may be named ``named.label``.

        It must have moved ``min_travel``, a ``first_confidence`` share of
        the votes must agree, and the label's nearest beginning must be
        ``first_margin`` nearer than every other label's: in the first tenths
        of a second the part is mostly the rest before it, which begins many
        stored primitives alike, and a vote between near ties (broken by the
        stored order) names it at random, to be renamed a moment later.
        """
        if alignment.travel < self.live.min_travel \
                or named.confidence < self.live.first_confidence - 1e-9:
            return False
        per_label = self.stored.per_label(alignment.prefix)
        if exclude >= 0:
            per_label[exclude] = np.inf
        mine = self.stored.labels.index(named.label)
        others = np.delete(per_label, mine)
        others = others[np.isfinite(others)]
        return not others.size or per_label[mine] * (1.0 + self.live.first_margin) < others.min()

    def _named(self, alignment: Alignment, exclude: int) -> Decision:
        stored = self.stored
        order = alignment.nearest(self.classifier.k_, exclude)
        if not order:
            order = alignment.nearest(self.classifier.k_)
        if not order:
            # Longer than max_stretch times every stored primitive: like none of them.
            return Decision(reason=UNLIKE, start=alignment.start)
        neighbours = [Neighbour(r, stored.names[r], float(alignment.prefix[r]), stored.sources[r])
                      for r in order]
        result = vote(neighbours)
        label, confidence = result.label, float(result.confidence)
        shown = self._shown.get(alignment.start)
        if shown is not None and shown != label and shown in stored.labels:
            # Hysteresis: the label on show stays unless the new one is clearly nearer.
            mine = alignment.prefix[stored.label_of == stored.labels.index(shown)].min()
            theirs = alignment.prefix[stored.label_of == stored.labels.index(label)].min()
            if mine <= (1.0 + self.live.stick) * theirs:
                label = shown
                confidence = sum(n.label == shown for n in result.neighbours) / len(result.neighbours)
                order = alignment.nearest(len(stored), exclude) or order
        nearest = next(r for r in order if stored.names[r] == label)
        progress = float(min(1.0, (alignment.where[nearest] + 1) / stored.lengths[nearest]))
        return Decision(label, confidence, progress, alignment.start, nearest)

    def _finish_part(self, rows, start: int, end: int, label: int) -> None:
        """The part [start, end) is over: named by a k-NN vote of its distances as a whole.

        The distances are the alignment's, on every ``search_stride``-th
        sample as the search compares them (-g's final partition names its
        parts on all samples).
        """
        if end - start < 2:
            return
        alignment = self._starts.get(start)
        distances = alignment.whole_distances(end) if alignment is not None else None
        order = nearest(distances, self.classifier.k_, self.stored.label_of) \
            if distances is not None else []
        if order:
            result = vote([Neighbour(r, self.stored.names[r], float(distances[r]),
                                     self.stored.sources[r]) for r in order])
            name, confidence = result.label, float(result.confidence)
        else:
            name, confidence = (self.stored.labels[label] if label >= 0 else IDLE_NAME), 0.0
        self.finished.append((start, end, name, confidence))


IDLE_NAME = 'idle'


def _last_run_start(mask: np.ndarray) -> int:
    """Where the run that ends ``mask`` begins."""
    value = mask[-1]
    different = np.flatnonzero(mask != value)
    return int(different[-1]) + 1 if different.size else 0


def _cut_cost(whole: np.ndarray, after: np.ndarray, apart: bool = True) -> Tuple[float, int]:
    """Cheapest whole-primitive cost before plus beginning cost after (different labels if ``apart``)."""
    best, label = np.inf, -1
    for l1 in np.flatnonzero(np.isfinite(whole)):
        others = after.copy()
        if apart:
            others[l1] = np.inf
        total = whole[l1] + others.min()
        if total < best:
            best, label = float(total), int(l1)
    return best, label
