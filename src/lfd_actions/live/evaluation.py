"""Recordings replayed through the live recogniser, and its label timeline scored.

``replay`` feeds a recording sample by sample at its own time stamps and
updates the recogniser every 1/rate seconds of the recording's clock, as
the node does; the result is a ``Timeline`` (the label from each update on),
the seconds each update took, and the final partition.

``score`` compares a timeline with the true primitives of a recording (the
label sequence and the boundaries ``-g`` reads). A true primitive runs from
the previous boundary's end to the next one's start. Its **scored span**
runs from its first to its last moving sample (the segmentation's motion
analysis of the whole recording): a still arm shows no primitive yet, and the
recogniser says ``idle`` there by design. Over the scored spans:

* ``frame_accuracy``: the fraction of time the live label is the true one;
* ``delay``: from the span's start to the first moment from which the label
  is the true one and stays so for ``hold`` seconds (0.5, or to the span's
  end); never named: the span's duration;
* ``early``: named (as for the delay) before the span's half-way point;
* ``flips``: label changes inside the span, not counting the one that first
  makes it right.

``frame_accuracy_all`` and ``delay_from_start`` measure the same over the
whole true primitive, its rest before and after included.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import Demonstration
from ..segment.motion import analyse_motion
from ..segment.segmentation import Segmentation
from .recogniser import IDLE, LiveRecogniser, LiveState

HOLD = 0.5  # s


@dataclass
class Timeline:
    """The live label from each update time on (times ascending)."""

    times: np.ndarray
    labels: List[str]
    states: List[LiveState] = field(default_factory=list)

    def label_at(self, t: float) -> str:
        i = int(np.searchsorted(self.times, t, side='right')) - 1
        return self.labels[i] if i >= 0 else IDLE

    def changes(self) -> List[Tuple[float, str, float]]:
        """(time, label, progress) each time the label changed."""
        out = []
        previous = None
        for t, label, state in zip(self.times, self.labels, self.states):
            if label != previous:
                out.append((float(t), label, float(state.progress)))
                previous = label
        return out


@dataclass
class Replay:
    timeline: Timeline
    update_seconds: List[float]
    final: Segmentation


def replay(recogniser: LiveRecogniser, demo: Demonstration, rate: float = 10.0,
           clock=time.perf_counter) -> Replay:
    """``demo`` fed sample by sample, with an update every 1/rate s of its own clock."""
    recogniser.restart('no samples yet')
    times, labels, states, seconds = [], [], [], []
    samples = demo.samples
    period = 1.0 / rate
    due = samples[0, 0] if len(demo) else 0.0
    if len(demo) > 1 and samples[1, 0] - samples[0, 0] > recogniser.live.max_gap:
        due = samples[1, 0]  # a stale first sample
    for row in samples:
        recogniser.add(row)
        while row[0] >= due:
            started = clock()
            state = recogniser.update()
            seconds.append(clock() - started)
            times.append(due)
            labels.append(state.label)
            states.append(state)
            due += period
    final = recogniser.finish()
    return Replay(Timeline(np.array(times), labels, states), seconds, final)


@dataclass
class PrimitiveScore:
    label: str
    span: Tuple[float, float]           # scored span (s)
    whole: Tuple[float, float]          # the whole true primitive (s)
    right: float                        # seconds named right inside the span
    right_all: float                    # ... inside the whole primitive
    delay: float
    delay_from_start: float
    early: bool
    flips: int


def true_primitives(demo: Demonstration, labels: Sequence[str],
                    boundaries: Sequence[Tuple[float, float]]) -> List[Tuple[str, float, float]]:
    """(label, first time, last time) of each true primitive; [] when they do not match."""
    if len(boundaries) != len(labels) - 1 or not len(demo):
        return []
    times = demo.times
    edges = [float(times[0])] + [v for b in boundaries for v in (b[0], b[1])] + [float(times[-1])]
    return [(label, edges[2 * i], edges[2 * i + 1]) for i, label in enumerate(labels)]


def score(timeline: Timeline, demo: Demonstration, labels: Sequence[str],
          boundaries: Sequence[Tuple[float, float]], options=None) -> List[PrimitiveScore]:
    """Each true primitive's figures (see the module docstring)."""
    motion = analyse_motion(demo, options) if options is not None else analyse_motion(demo)
    times = demo.times
    out = []
    for label, lo, hi in true_primitives(demo, labels, boundaries):
        inside = (times >= lo) & (times <= hi) & motion.moving
        if not inside.any():
            continue
        moving = np.flatnonzero(inside)
        a, b = float(times[moving[0]]), float(times[moving[-1]])
        right = _time_right(timeline, label, a, b)
        right_all = _time_right(timeline, label, lo, hi)
        named = _named_at(timeline, label, a, b)
        named_all = _named_at(timeline, label, lo, hi)
        delay = (named - a) if named is not None else b - a
        delay_all = (named_all - lo) if named_all is not None else hi - lo
        out.append(PrimitiveScore(label, (a, b), (lo, hi), right, right_all, delay, delay_all,
                                  named is not None and named < (a + b) / 2,
                                  _flips(timeline, label, a, b)))
    return out


def _pieces(timeline: Timeline, a: float, b: float):
    """(from, to, label) pieces of the timeline covering [a, b]."""
    if b <= a:
        return []
    cuts = [a] + [float(t) for t in timeline.times if a < t < b] + [b]
    return [(t0, t1, timeline.label_at(t0)) for t0, t1 in zip(cuts[:-1], cuts[1:])]


def _time_right(timeline, label, a, b) -> float:
    return sum(t1 - t0 for t0, t1, name in _pieces(timeline, a, b) if name == label)


def _named_at(timeline, label, a, b) -> Optional[float]:
    """First moment in [a, b] from which ``label`` holds for HOLD s (or to b)."""
    pieces = _pieces(timeline, a, b)
    for i, (t0, _, name) in enumerate(pieces):
        if name != label:
            continue
        until = min(b, t0 + HOLD)
        if all(n == label for s0, _, n in pieces[i:] if s0 < until):
            return t0
    return None


def _flips(timeline, label, a, b) -> int:
    names = [name for _, _, name in _pieces(timeline, a, b)]
    changes = sum(1 for x, y in zip(names[:-1], names[1:]) if x != y)
    if names and names[0] != label and label in names:
        changes -= 1
    return changes


@dataclass
class LiveSummary:
    """The figures over many recordings."""

    primitives: List[PrimitiveScore] = field(default_factory=list)
    update_seconds: List[float] = field(default_factory=list)

    def as_json(self) -> dict:
        p = self.primitives
        scored = sum(s.span[1] - s.span[0] for s in p)
        whole = sum(s.whole[1] - s.whole[0] for s in p)
        return {
            'primitives': len(p),
            'frame_accuracy': sum(s.right for s in p) / scored if scored > 0 else None,
            'median_delay': float(np.median([s.delay for s in p])) if p else None,
            'early_fraction': sum(s.early for s in p) / len(p) if p else None,
            'flips_per_primitive': sum(s.flips for s in p) / len(p) if p else None,
            'update_ms_p95': (1000 * float(np.percentile(self.update_seconds, 95))
                              if self.update_seconds else None),
            'update_ms_median': (1000 * float(np.median(self.update_seconds))
                                 if self.update_seconds else None),
            'updates': len(self.update_seconds),
            'frame_accuracy_all': sum(s.right_all for s in p) / whole if whole > 0 else None,
            'median_delay_from_start': (float(np.median([s.delay_from_start for s in p]))
                                        if p else None),
            'scored_seconds': scored,
        }


COLOURS = {'grasp': 'tab:green', 'lift': 'tab:blue', 'push': 'tab:orange', 'sweep': 'tab:purple'}
OTHER_COLOURS = ['tab:cyan', 'tab:olive', 'tab:pink', 'tab:brown', 'tab:red']


def _colour(label: str, seen: dict) -> str:
    if label in COLOURS:
        return COLOURS[label]
    return seen.setdefault(label, OTHER_COLOURS[len(seen) % len(OTHER_COLOURS)])


def plot_timeline(timeline: Timeline, demo: Demonstration, outcome, path: str, options=None) -> None:
    """Tool speed with the live label as coloured bands; the true and the final parts beneath."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    motion = analyse_motion(demo, options) if options is not None else analyse_motion(demo)
    origin = float(demo.times[0]) if len(demo) else 0.0
    figure, (axes, parts) = plt.subplots(2, 1, figsize=(11, 4.2), sharex=True,
                                         gridspec_kw={'height_ratios': [3, 1]})
    seen: dict = {}
    end = float(demo.times[-1]) if len(demo) else 0.0
    for t0, t1, label in _pieces(timeline, float(timeline.times[0]) if timeline.times.size else 0.0,
                                 end):
        if label != IDLE:
            axes.axvspan(t0 - origin, t1 - origin, color=_colour(label, seen), alpha=0.25, lw=0)
    axes.plot(demo.times - origin, motion.tool_speed, color='k', lw=1.0)
    for label in sorted(set(timeline.labels) - {IDLE}):
        axes.plot([], [], color=_colour(label, seen), lw=6, alpha=0.4, label=label)
    axes.legend(loc='upper right', fontsize=8, ncol=4)
    axes.set_ylabel('tool speed (m/s)')
    truth = true_primitives(demo, outcome.truth, outcome.boundaries or []) if outcome.truth else []
    rows = [('true', [(label, lo, hi) for label, lo, hi in truth]),
            ('final', [(s.label, s.start_time, s.end_time) for s in outcome.segmentation])]
    for y, (_, spans) in enumerate(rows):
        for label, lo, hi in spans:
            parts.broken_barh([(lo - origin, hi - lo)], (1 - y + 0.1, 0.8), color=_colour(label, seen),
                              alpha=0.6)
            parts.text((lo + hi) / 2 - origin, 1 - y + 0.5, label, ha='center', va='center', fontsize=8)
    parts.set_yticks([1.5, 0.5])
    parts.set_yticklabels([name for name, _ in rows])
    parts.set_ylim(0, 2)
    parts.set_xlabel('time since the first sample (s); bands: the live label, beneath: the true '
                     'primitives and the final partition')
    title = f'{demo.source}: live labels'
    if outcome.truth:
        title += f'   (true {"|".join(outcome.truth)})'
    axes.set_title(title, fontsize=10)
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
