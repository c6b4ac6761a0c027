"""Scoring segmentations of group recordings: label sequences and boundaries.

* **Exact sequence**: the predicted labels, in order, equal the true ones.
* **Label edit distance**: the fewest insertions, deletions and substitutions
  that turn the predicted label sequence into the true one (Levenshtein).
* **Boundaries**: a boundary is an interval of time. A predicted one runs
  from a part's last sample to the next part's first (an instant when they
  touch, a rest when the segmenter left one between them); a true one from
  the previous primitive's last sample to the next one's first. They match
  when they come within ``tolerance`` seconds of each other; each is matched
  at most once, and the matching is the largest possible. Precision = matched / predicted,
  recall = matched / true, F1 their harmonic mean, all summed over the
  recordings (when there is nothing to find and nothing was found, 1).

True boundaries of a test file come from a sidecar file (``read_boundaries``):
line i holds the boundaries of the dataset's line i, comma-separated, each a
time ``t`` or an interval ``t1:t2`` in seconds on the recordings' own clock
(the dataset's time column); an empty line means a single primitive. The
simulator's demonstrator writes JSON Lines instead (``TEST.boundaries.jsonl``),
which is read as well.
"""
from __future__ import annotations

import json
import math
import os
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

from ..dataset import DatasetError, Demonstration
from .segmentation import Segmentation

TOLERANCE = 0.5  # s
Interval = Tuple[float, float]


def edit_distance(predicted: Sequence[str], truth: Sequence[str]) -> int:
    """Levenshtein distance between two label sequences."""
    previous = list(range(len(truth) + 1))
    for i, p in enumerate(predicted, start=1):
        current = [i] + [0] * len(truth)
        for j, t in enumerate(truth, start=1):
            current[j] = min(previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (p != t))
        previous = current
    return previous[-1]


def match_boundaries(predicted: Sequence[Interval], truth: Sequence[Interval],
                     tolerance: float = TOLERANCE) -> int:
    """How many predicted boundaries match true ones, one to one, at most.

    Both are intervals (lo, hi) of time; they match when they come within
    ``tolerance`` of each other. Greedy: true intervals by their end, each
    taking the unmatched prediction that ends first among those it meets;
    with boundaries in time order on both sides (disjoint, sorted intervals)
    this finds a largest matching.
    """
    points = sorted((float(lo), float(hi)) for lo, hi in predicted)
    used = [False] * len(points)
    matched = 0
    for lo, hi in sorted(truth, key=lambda w: (w[1], w[0])):
        for i, (p_lo, p_hi) in enumerate(points):
            if not used[i] and p_lo <= hi + tolerance and p_hi >= lo - tolerance:
                used[i] = True
                matched += 1
                break
    return matched


MISS_KINDS = ('merged repeat', 'split part', 'wrong label', 'boundary')


def miss_kind(predicted: Sequence[str], predicted_boundaries: Sequence[Interval],
              truth: Sequence[str], true_boundaries: Sequence[Interval],
              tolerance: float = TOLERANCE) -> str:
    """What went wrong with a segmentation whose labels are not exactly right ('' if they are).

    * ``merged repeat``: fewer parts, as if two neighbouring parts of one label
      were one (the truth with some repeats merged gives the labels found);
    * ``split part``: more parts than there are (a part cut in pieces);
    * ``wrong label``: the right parts, boundaries all within ``tolerance``,
      a label wrong;
    * ``boundary``: a boundary missed, misplaced or merging two different
      labels, so that a part is named after what it wrongly holds.
    """
    predicted, truth = list(predicted), list(truth)
    if predicted == truth:
        return ''
    if len(predicted) > len(truth):
        return 'split part'
    if len(predicted) < len(truth):
        return 'merged repeat' if _merges_repeats(predicted, truth) else 'boundary'
    matched = match_boundaries(predicted_boundaries, true_boundaries, tolerance)
    return 'wrong label' if matched == len(true_boundaries) else 'boundary'


def _merges_repeats(predicted: List[str], truth: List[str]) -> bool:
    """Whether merging some neighbouring parts of one label in ``truth`` gives ``predicted``."""
    if not predicted or not truth:
        return not predicted and not truth
    if predicted[0] != truth[0]:
        return False
    # Either truth's first part stands alone, or it is merged into the next of its label.
    rest = _merges_repeats(predicted[1:], truth[1:])
    return rest or (len(truth) > 1 and truth[1] == truth[0] and _merges_repeats(predicted, truth[1:]))


@dataclass
class BoundaryScore:
    matched: int = 0
    predicted: int = 0
    true: int = 0

    def add(self, predicted: Sequence[Interval], truth: Sequence[Interval],
            tolerance: float = TOLERANCE) -> None:
        self.matched += match_boundaries(predicted, truth, tolerance)
        self.predicted += len(predicted)
        self.true += len(truth)

    @property
    def precision(self) -> float:
        return self.matched / self.predicted if self.predicted else (1.0 if not self.true else 0.0)

    @property
    def recall(self) -> float:
        return self.matched / self.true if self.true else (1.0 if not self.predicted else 0.0)

    @property
    def f1(self) -> float:
        p, r = self.precision, self.recall
        return 2 * p * r / (p + r) if p + r else 0.0


@dataclass
class GroupOutcome:
    """One recording: what the segmenter found, and the truth where known."""

    demo: Demonstration
    segmentation: Segmentation
    truth: List[str] = field(default_factory=list)
    boundaries: Optional[List[Interval]] = None

    @property
    def labels(self) -> List[str]:
        return self.segmentation.labels

    @property
    def scored(self) -> bool:
        return bool(self.truth)

    @property
    def exact(self) -> bool:
        return self.labels == self.truth

    def as_json(self) -> dict:
        result = {
            'source': self.demo.source,
            'labels': self.labels,
            'segments': [s.as_json() for s in self.segmentation],
            'note': self.segmentation.note,
        }
        if self.scored:
            result['truth'] = self.truth
            result['exact'] = self.exact
            result['edit_distance'] = edit_distance(self.labels, self.truth)
        if self.boundaries is not None:
            result['true_boundaries'] = [list(b) for b in self.boundaries]
        return result


@dataclass
class GroupEvaluation:
    outcomes: List[GroupOutcome] = field(default_factory=list)
    tolerance: float = TOLERANCE

    @property
    def scored(self) -> List[GroupOutcome]:
        return [o for o in self.outcomes if o.scored]

    @property
    def total(self) -> int:
        return len(self.scored)

    @property
    def correct(self) -> int:
        return sum(o.exact for o in self.scored)

    @property
    def accuracy(self) -> Optional[float]:
        return self.correct / self.total if self.total else None

    @property
    def edit_distance(self) -> Optional[float]:
        scored = self.scored
        if not scored:
            return None
        return sum(edit_distance(o.labels, o.truth) for o in scored) / len(scored)

    def boundary_score(self) -> Optional[BoundaryScore]:
        known = [o for o in self.outcomes if o.boundaries is not None]
        if not known:
            return None
        score = BoundaryScore()
        for outcome in known:
            score.add(outcome.segmentation.boundaries, outcome.boundaries, self.tolerance)
        return score

    def as_json(self, recordings: bool = True) -> dict:
        score = self.boundary_score()
        result = {
            'accuracy': self.accuracy,
            'correct': self.correct,
            'total': self.total,
            'edit_distance': self.edit_distance,
            'boundary_f1': score.f1 if score else None,
            'boundary_precision': score.precision if score else None,
            'boundary_recall': score.recall if score else None,
            'boundary_tolerance': self.tolerance,
        }
        if recordings:
            result['recordings'] = [o.as_json() for o in self.outcomes]
        return result


# ---------------------------------------------------------------------------
# Sidecar files of true boundaries

_LINE_NUMBER = re.compile(r':(\d+)$')


def format_boundaries(boundaries: Sequence[Interval]) -> str:
    """One sidecar line: ``t`` for an instant, ``t1:t2`` for an interval."""
    entries = []
    for lo, hi in boundaries:
        entries.append(repr(float(lo)) if lo == hi else f'{float(lo)!r}:{float(hi)!r}')
    return ','.join(entries)


def write_boundaries(path: str, per_line: Sequence[Sequence[Interval]]) -> None:
    """A sidecar file: line i holds the boundaries of the dataset's line i."""
    with open(path, 'w', encoding='utf-8') as handle:
        for boundaries in per_line:
            handle.write(format_boundaries(boundaries) + '\n')


def parse_boundaries(text: str, path: str = '<string>', line: int = 1) -> List[Interval]:
    """The boundaries of one sidecar line; DatasetError naming file and line if malformed."""
    text = text.strip()
    if not text:
        return []
    boundaries = []
    for entry in text.split(','):
        parts = entry.strip().split(':')
        try:
            values = [float(p) for p in parts]
        except ValueError:
            raise DatasetError(f'boundary {entry.strip()!r} is not a time or an interval t1:t2',
                               path, line) from None
        if len(values) not in (1, 2) or not all(math.isfinite(v) for v in values):
            raise DatasetError(f'boundary {entry.strip()!r} is not a time or an interval t1:t2',
                               path, line)
        lo, hi = values[0], values[-1]
        if hi < lo:
            raise DatasetError(f'boundary interval {entry.strip()!r} ends before it starts', path, line)
        boundaries.append((lo, hi))
    return boundaries


def read_boundaries(path: str) -> Dict[int, List[Interval]]:
    """Sidecar file -> {dataset line number: boundaries}.

    Two formats: the plain one above, and the simulator's demonstrator's
    JSON Lines (``DATASET.boundaries.jsonl``, a name ending in ``.jsonl``):
    one object per chained line, ``{"line": N, "segments": [{"start_time",
    "stop_time", ...}, ...]}``; the boundary between two segments is then
    the interval from the one's last sample to the next one's first.
    """
    try:
        with open(path, 'r', encoding='utf-8') as handle:
            lines = handle.read().splitlines()
    except FileNotFoundError:
        raise DatasetError('no such file', path) from None
    except IsADirectoryError:
        raise DatasetError('is a directory, not a boundaries file', path) from None
    except (PermissionError, UnicodeDecodeError) as error:
        raise DatasetError(f'cannot read it ({error})', path) from None
    if path.endswith('.jsonl'):
        return _json_lines_boundaries(lines, path)
    return {number: parse_boundaries(text, path, number) for number, text in enumerate(lines, start=1)}


def _json_lines_boundaries(lines: Sequence[str], path: str) -> Dict[int, List[Interval]]:
    result: Dict[int, List[Interval]] = {}
    for number, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        try:
            record = json.loads(text)
            segments = record['segments']
            times = [(float(s['start_time']), float(s['stop_time'])) for s in segments]
            line = int(record['line'])
        except (ValueError, KeyError, TypeError) as error:
            raise DatasetError(f'not a boundaries record ({error!r})', path, number) from None
        boundaries = [(previous[1], following[0]) for previous, following in zip(times[:-1], times[1:])]
        if any(not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo for lo, hi in boundaries):
            raise DatasetError('segments out of order or not finite', path, number)
        result[line] = boundaries
    return result


def sidecar_path(test_path: str) -> str:
    """Where boundaries are written beside a test file: ``TEST.boundaries``."""
    return test_path + '.boundaries'


def find_sidecar(test_path: str) -> Optional[str]:
    """The boundaries of a test file, if any: ``TEST.boundaries``, else the simulator's
    ``TEST.boundaries.jsonl``."""
    for candidate in (sidecar_path(test_path), test_path + '.boundaries.jsonl'):
        if os.path.isfile(candidate):
            return candidate
    return None


def line_number(demo: Demonstration) -> Optional[int]:
    """The dataset line a demonstration was read from (its ``source`` ends in ``:N``)."""
    found = _LINE_NUMBER.search(demo.source)
    return int(found.group(1)) if found else None


# ---------------------------------------------------------------------------
# Report and plots


def format_segments(segmentation: Segmentation) -> str:
    if not segmentation.segments:
        return f'(no segments: {segmentation.note})'
    return '  '.join(f'[{s.start}:{s.end}) {s.label} {100 * s.confidence:.0f}%'
                     for s in segmentation)


def format_group_report(evaluation: GroupEvaluation) -> str:
    lines = []
    for outcome in evaluation.outcomes:
        sequence = '|'.join(outcome.labels) or '-'
        head = f'{outcome.demo.source}: {sequence}'
        if outcome.scored:
            mark = 'ok' if outcome.exact else 'BAD'
            head += f'  (true {"|".join(outcome.truth)}: {mark})'
        lines.append(head)
        lines.append('    ' + format_segments(outcome.segmentation))
    if evaluation.total:
        lines.append('')
        lines.append(f'Exact sequences: {100 * evaluation.accuracy:.2f}% ({evaluation.correct} of '
                     f'{evaluation.total}); mean label edit distance {evaluation.edit_distance:.3f}')
        score = evaluation.boundary_score()
        if score is not None:
            lines.append(f'Boundaries within {evaluation.tolerance:g} s: precision '
                         f'{100 * score.precision:.1f}%, recall {100 * score.recall:.1f}%, '
                         f'F1 {100 * score.f1:.1f}%')
    return '\n'.join(lines)


def plot_name(demo: Demonstration, index: int) -> str:
    """A file name for a recording's plot: ``<file>_line<N>.png``."""
    number = line_number(demo)
    stem = os.path.splitext(os.path.basename(demo.source.rsplit(':', 1)[0]))[0] or 'recording'
    return f'{stem}_line{number if number is not None else index + 1}.png'


def plot_segmentation(outcome: GroupOutcome, path: str) -> None:
    """Tool speed over time, the parts shaded and labelled, pauses and candidates marked."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    segmentation = outcome.segmentation
    motion = segmentation.motion
    demo = outcome.demo
    first = motion.first if motion is not None else 0
    origin = float(demo.times[first]) if len(demo) else 0.0
    figure, axes = plt.subplots(figsize=(11, 3.6))
    if motion is not None and len(demo):
        times = motion.times[first:] - origin
        axes.plot(times, motion.tool_speed[first:], color='tab:blue', lw=1.2, label='tool speed (m/s)')
        joints = axes.twinx()
        joints.plot(times, motion.joint_speed[first:], color='tab:gray', lw=0.8, alpha=0.6)
        joints.plot(times, motion.finger_speed[first:], color='tab:green', lw=0.8, alpha=0.8)
        joints.set_ylabel('joint (grey), finger (green) speed (rad/s)')
        for a, b in motion.pauses:
            axes.axvspan(demo.times[a] - origin, demo.times[b - 1] - origin, color='0.85', lw=0)
        for c in motion.candidates:
            axes.axvline(demo.times[c] - origin, color='0.6', lw=0.5, ls=':')
    colours = ['tab:orange', 'tab:purple', 'tab:cyan', 'tab:olive', 'tab:pink', 'tab:brown']
    top = axes.get_ylim()[1] if len(demo) else 1.0
    for i, segment in enumerate(segmentation):
        a, b = segment.start_time - origin, segment.end_time - origin
        axes.axvspan(a, b, color=colours[i % len(colours)], alpha=0.18, lw=0)
        axes.axvline(a, color='k', lw=1.0)
        axes.text((a + b) / 2, top * 0.97, f'{segment.label}\n{100 * segment.confidence:.0f}%',
                  ha='center', va='top', fontsize=9)
    for lo, hi in outcome.boundaries or []:
        axes.axvspan(lo - origin, hi - origin, color='red', alpha=0.35, lw=0)
        axes.axvline((lo + hi) / 2 - origin, color='red', lw=1.0, ls='--')
    title = f'{demo.source}: {"|".join(outcome.labels) or segmentation.note}'
    if outcome.scored:
        title += f'   (true {"|".join(outcome.truth)})'
    axes.set_title(title, fontsize=10)
    axes.set_xlabel('time since the first sample (s); shaded: parts (black line: first sample), '
                    'grey: pauses, dotted: candidate boundaries, red: true boundaries')
    axes.set_ylabel('tool speed (m/s)')
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
