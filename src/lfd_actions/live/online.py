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

from dataclasses import replace
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..classify.voting import Neighbour, vote
from ..dataset import Demonstration
from ..segment.motion import analyse_motion, raw_moving
from ..segment.options import SegmentationOptions
from .alignments import Alignment, StoredSet, nearest
from .options import LiveOptions
from .parts import Cut, Decision, FinishedPart, View, Weighing

STILL = 'the arm is still'
UNLIKE = 'the motion is unlike any stored primitive (longer than all)'


def _interval(times: np.ndarray) -> float:
    """The typical time between samples, of the latest 40."""
    gaps = np.diff(times[-41:])
    gaps = np.sort(gaps[gaps > 0])
    return float(gaps[gaps.size // 2]) if gaps.size else 0.025


class PartTracker:
    """The online partition of one stream (see the module docstring)."""

    def __init__(self, stored: Optional[StoredSet], options: SegmentationOptions,
                 live: LiveOptions, classifier):
        self.stored = stored
        self.options = options
        self.live = live
        self.classifier = classifier
        self.features = replace(classifier.features, drop_stale_first=False)
        self.finished: List[FinishedPart] = []
        self._moving = np.zeros(0, dtype=bool)
        self._stopped = np.zeros(0, dtype=bool)   # the stops (instants of rest inside a motion)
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
        """What the arm is doing after the samples ``rows`` (the stream since its start).

        ``base`` is the first sample to use (1 after a stale first sample).
        The steps, each a method below:

        1. ``_look``: the motion analysis of the latest ``context`` seconds
           (moving or still, the proposals, how long the arm has been still);
        2. ``_begin``: a part starts when the arm starts to move (idle till then);
           one longer than ``max_segment`` is ended;
        3. ``_follow``: alignments for the part's start and the proposals after
           it, extended by the new samples;
        4. ``_weigh``: the part in progress as one stored primitive's beginning
           against the same samples cut at a proposal (the cheapest ``Cut``);
        5. ``_commit``: a cut whose new part has led for ``commit_after`` ends
           the part before it;
        6. ``_decide``: the label shown, its vote share and progress;
        7. ``_settle``: a part at rest is over once far enough through its
           match, or after ``hold`` seconds still.

        Returns the ``Decision``: the label (None: idle, with the reason), and
        where the part began.
        """
        view = self._look(rows, base)
        if not self._begin(view, base):
            return Decision(reason=STILL)
        start = self._start
        if view.times[view.n - 1] - view.times[start] > self.options.max_segment:
            self._finish_part(rows, start, view.n, -1)
            return Decision(reason=STILL, moving=view.moving_now)
        self._follow(rows, view, start)
        cut = self._weigh(view, start)
        start, cut = self._commit(rows, view, start, cut)
        decision = self._decide(cut, view.moving_now)
        return self._settle(rows, view, start, decision)

    def _look(self, rows: np.ndarray, base: int) -> View:
        """Step 1: the motion of the latest ``context`` seconds, and how long the arm is still."""
        n = rows.shape[0]
        if self._moving.shape[0] < n:
            size = max(n, 2 * self._moving.shape[0])
            self._moving, self._stopped = (np.concatenate([mask, np.zeros(size - mask.shape[0], bool)])
                                           for mask in (self._moving, self._stopped))
        times = rows[:, 0]
        interval = _interval(times)
        self._lead = int(round(self.options.lead_in / interval))
        tail = max(base, n - int(round(self.live.context / interval)))
        motion = analyse_motion(Demonstration(rows[tail:n]), self.options, self.features)
        self._moving[tail:n] = motion.moving
        self._stopped[tail:n] = False
        self._stopped[[tail + c for c in motion.stops]] = True
        raw = raw_moving(motion, self.options)
        moving_now = bool(raw[-1])
        if moving_now:
            still_from = n
        else:
            moving_at = np.flatnonzero(raw)
            still_from = tail + int(moving_at[-1]) + 1 if moving_at.size else tail
        still_for = float(times[n - 1] - times[still_from]) if still_from < n else 0.0
        return View(n, times, tail, motion, raw, moving_now, still_from, still_for)

    def _begin(self, view: View, base: int) -> bool:
        """Step 2: whether a part is in progress; one starts when the arm starts to move.

        It begins ``lead_in`` before the motion (the rest stored primitives
        begin with), never before the last finished part's end.
        """
        if self._start is not None:
            return True
        if not view.moving_now:
            return False
        times = view.times
        onset = view.tail + _last_run_start(view.raw)
        earliest = max(base, self.finished[-1].end if self.finished else 0)
        start = onset
        while start > earliest and times[onset] - times[start - 1] <= self.options.lead_in + 1e-9:
            start -= 1
        self._start = start
        self._starts = {}
        self._previous = -1
        return True

    def _follow(self, rows: np.ndarray, view: View, start: int) -> None:
        """Step 3: the alignments of the part's start and of the proposals after it, brought up to date."""
        proposals = self._proposals(view.motion, view.raw, view.tail, start, view.times, view.n)
        self._keep(start, proposals, view.tail)
        for alignment in self._starts.values():
            alignment.extend(rows)

    def _weigh(self, view: View, start: int) -> Optional[Cut]:
        """Step 4: the cheapest cut, if any is cheaper than the part as one primitive's beginning.

        A cut at a proposal costs a whole stored primitive before it (up to
        it, or up to the rest before it) plus the beginning of one after it;
        parts that touch may not share a label. A cut at a stop, where the arm
        came to rest, wins once its new part can be named. A cut whose new
        part has not yet shown enough to be named is no cut (yet).
        """
        current = self._starts[start]
        one_part = current.prefix_costs(self._previous).min()
        best: Optional[Cut] = None
        for c, alignment in self._starts.items():
            if c == start or alignment.rows == 0:
                continue
            for end in self._ends(start, c, view.times):
                whole = current.whole_cost(end)
                if whole is None:
                    continue
                whole = whole.copy()
                if self._previous >= 0:
                    whole[self._previous] = np.inf
                touching = self._touching(end, c)
                cost, before = _cut_cost(whole, alignment.prefix_costs(), touching)
                if self._stopped[c] and end == c and np.isfinite(cost) \
                        and self._nameable(alignment, -1):
                    cost = -np.inf   # the arm came to rest: a boundary
                if cost < (best.cost if best is not None else one_part):
                    best = Cut(cost, c, end, before, touching)
        self.last_weighing = Weighing(one_part, best)
        if best is not None and not self._nameable(self._starts[best.start], best.barred):
            return None  # too little evidence since the cut to tell what it is
        return best

    def _commit(self, rows: np.ndarray, view: View, start: int,
                cut: Optional[Cut]) -> Tuple[int, Optional[Cut]]:
        """Step 5: a cut led for ``commit_after`` ends the part before it; (the part's start, the cut left)."""
        if cut is None or view.times[view.n - 1] - view.times[cut.start] < self.live.commit_after:
            return start, cut
        self._finish_part(rows, start, cut.end, cut.before)
        self._start = cut.start
        self._previous = cut.barred
        self._starts = {c: a for c, a in self._starts.items() if c >= cut.start}
        return cut.start, None

    def _decide(self, cut: Optional[Cut], moving_now: bool) -> Decision:
        """Step 6: the label shown: the new part's after a cut not yet made, else the part's.

        A part not named before is named only once ``_first_name`` allows it.
        """
        if cut is not None:
            shown_as, barred = self._starts[cut.start], cut.barred
        else:
            shown_as, barred = self._starts[self._start], self._previous
        decision = self._named(shown_as, barred)
        decision.moving = moving_now
        if decision.label is not None and decision.start not in self._named_starts:
            if not self._first_name(shown_as, decision, barred):
                return Decision(reason='starting to move', moving=moving_now)
            self._named_starts.add(decision.start)
        if decision.label is not None:
            self._shown[decision.start] = decision.label
        return decision

    def _settle(self, rows: np.ndarray, view: View, start: int, decision: Decision) -> Decision:
        """Step 7: a part still for ``min_pause`` is over when ``done_progress`` through, or after ``hold``."""
        if view.moving_now or view.still_for < self.options.min_pause:
            return decision
        if decision.progress >= self.live.done_progress or view.still_for >= self.live.hold:
            self._finish_part(rows, start, max(start + 1, view.still_from), -1)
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
        """Whether parts [.., end) and [cut, ..) follow one another with the arm never at rest between.

        Only such neighbours are kept apart in label (one motion is not cut
        into two of a kind), as ``-g`` keeps them. A pause or a stop between
        them (the stream's own motion analysis saying so) lets the next one
        be named freely: a repeat (two pushes), and, unlike a recorded
        chain, motions that are no stored primitive (the approach to a start
        pose, homing) whose label must not forbid the next's.
        """
        moving = self._moving
        return end == cut and bool(moving[cut - 1]) and bool(moving[cut]) and not self._stopped[cut]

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
        if shown is not None and shown != label and shown in stored.labels \
                and stored.labels.index(shown) != exclude:
            # Hysteresis: the label on show stays unless the new one is clearly nearer
            # (and unless it has become the one this part may not have).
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
        self.finished.append(FinishedPart(start, end, name, confidence))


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
