"""Scoring a classifier on labelled demonstrations: confusion, tables, JSON."""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence

from ..dataset import Demonstration
from .classifier import KNeighborsDTW
from .voting import Classification


@dataclass
class Outcome:
    """One test demonstration: its true label and what the classifier said."""

    demo: Demonstration
    truth: str
    result: Classification


@dataclass
class Evaluation:
    outcomes: List[Outcome] = field(default_factory=list)
    k: int = 3
    method: str = 'dtw'
    automatic_k: bool = False  # k chosen from the stored set (see classifier.automatic_k)

    @property
    def total(self) -> int:
        return len(self.outcomes)

    @property
    def correct(self) -> int:
        return sum(o.truth == o.result.label for o in self.outcomes)

    @property
    def accuracy(self) -> float:
        return self.correct / self.total if self.total else 0.0

    def confusion(self) -> Dict[str, Dict[str, int]]:
        """true label -> predicted label -> count (every label on both sides)."""
        labels = self.labels()
        table = {t: {p: 0 for p in labels} for t in labels}
        for outcome in self.outcomes:
            table[outcome.truth][outcome.result.label] += 1
        return table

    def labels(self) -> List[str]:
        seen = {o.truth for o in self.outcomes} | {o.result.label for o in self.outcomes}
        return sorted(seen)

    def as_json(self) -> dict:
        return {
            'accuracy': self.accuracy,
            'correct': self.correct,
            'total': self.total,
            'confusion': self.confusion(),
            'k': self.k,
            'automatic_k': self.automatic_k,
            'method': self.method,
        }


class Progress:
    """A one-line progress bar on a terminal; silent when output is a file."""

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total = max(total, 1)
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.enabled = hasattr(self.stream, 'isatty') and self.stream.isatty()
        self.done = 0

    def step(self, note: str = '') -> None:
        self.done += 1
        if not self.enabled:
            return
        filled = int(self.width * self.done / self.total)
        bar = '#' * filled + '-' * (self.width - filled)
        self.stream.write(f'\r[{bar}] {self.done}/{self.total} {note[:30]:<30}')
        if self.done >= self.total:
            self.stream.write('\r' + ' ' * (self.width + 45) + '\r')
        self.stream.flush()


def evaluate(classifier: KNeighborsDTW, tests: Sequence[Demonstration],
             on_outcome: Optional[Callable[[Outcome], None]] = None,
             leave_one_out: bool = False, jobs: int = 1) -> Evaluation:
    """Classify every test demonstration and collect the outcomes.

    With ``leave_one_out`` each test demonstration is one of the stored ones
    and is held out of its own vote, with any exact copies of it. ``jobs``
    classifies that many at a time (threads); the outcomes, and their order,
    are the same for any ``jobs``.
    """
    evaluation = Evaluation(k=classifier.k_, method=classifier.method,
                            automatic_k=classifier.k is None)
    prepared = [classifier.prepare(demo) for demo in tests]
    exclude = [(p.key,) if leave_one_out else () for p in prepared]
    results = classifier.classify_many(prepared, exclude_keys=exclude, jobs=jobs)
    for demo, result in zip(tests, results):
        outcome = Outcome(demo, demo.label, result)
        evaluation.outcomes.append(outcome)
        if on_outcome is not None:
            on_outcome(outcome)
    return evaluation


def evaluate_with(classify: Callable[[Demonstration], Classification],
                  tests: Sequence[Demonstration], k: int, method: str,
                  on_outcome: Optional[Callable[[Outcome], None]] = None) -> Evaluation:
    """Like ``evaluate``, for any classifying function (e.g. a call to the live service)."""
    evaluation = Evaluation(k=k, method=method)
    for demo in tests:
        outcome = Outcome(demo, demo.label, classify(demo))
        evaluation.outcomes.append(outcome)
        if on_outcome is not None:
            on_outcome(outcome)
    return evaluation


def format_report(evaluation: Evaluation) -> str:
    """The confusion table, per-label counts and the overall percentage."""
    labels = evaluation.labels()
    confusion = evaluation.confusion()
    width = max([len('true \\ predicted')] + [len(label) for label in labels]) + 2
    cell = max(7, max((len(label) for label in labels), default=0) + 2)
    lines = ['Confusion matrix (rows: true label, columns: predicted label)']
    lines.append('true \\ predicted'.ljust(width) + ''.join(label.rjust(cell) for label in labels))
    for truth in labels:
        lines.append(truth.ljust(width) + ''.join(str(confusion[truth][p]).rjust(cell) for p in labels))
    lines.append('')
    lines.append('label'.ljust(width) + 'correct'.rjust(9) + 'incorrect'.rjust(11))
    for truth in labels:
        row = confusion[truth]
        total = sum(row.values())
        if total == 0:
            continue
        lines.append(truth.ljust(width) + str(row[truth]).rjust(9) + str(total - row[truth]).rjust(11))
    lines.append('')
    lines.append(f'Percent correct: {100.0 * evaluation.accuracy:.2f}% '
                 f'({evaluation.correct} of {evaluation.total}; k={k_text(evaluation)}, '
                 f'method={evaluation.method})')
    return '\n'.join(lines)


def k_text(evaluation: Evaluation) -> str:
    """``3``, or ``1 (automatic)`` when k was chosen from the stored set."""
    return f'{evaluation.k} (automatic)' if evaluation.automatic_k else str(evaluation.k)


def format_neighbours(outcome: Outcome) -> str:
    """One test demonstration's verdict and its neighbours, for ``-v``."""
    mark = 'ok ' if outcome.truth == outcome.result.label else 'BAD'
    head = (f'{mark} {outcome.demo.source}: true {outcome.truth or "?"}, '
            f'predicted {outcome.result.label} ({100 * outcome.result.confidence:.0f}%)')
    rows = [f'      {n.distance:10.5f}  {n.label:<10} {n.source}{" (mirrored)" if n.mirrored else ""}'
            for n in outcome.result.neighbours]
    return '\n'.join([head] + rows)


def plot_confusion(evaluation: Evaluation, path: str) -> None:
    """Write the confusion matrix as a PNG (matplotlib, no display needed)."""
    labels = evaluation.labels()
    confusion = evaluation.confusion()
    plot_matrix(labels, [[confusion[t][p] for p in labels] for t in labels],
                f'{evaluation.method}, k={k_text(evaluation)}: '
                f'{100 * evaluation.accuracy:.1f}% of {evaluation.total}', path)


def plot_matrix(labels: Sequence[str], matrix, title: str, path: str, cell: str = '{}') -> None:
    """A confusion matrix (rows: true label, columns: predicted) as a PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(1.2 * len(labels) + 2.5, 1.1 * len(labels) + 2))
    image = axes.imshow(matrix, cmap='Blues')
    axes.set_xticks(range(len(labels)), labels=labels)
    axes.set_yticks(range(len(labels)), labels=labels)
    axes.set_xlabel('predicted')
    axes.set_ylabel('true')
    peak = max((max(row) for row in matrix), default=0)
    for t, row in enumerate(matrix):
        for p, count in enumerate(row):
            axes.text(p, t, cell.format(count), ha='center', va='center',
                      color='white' if count > peak / 2 else 'black')
    axes.set_title(title)
    figure.colorbar(image, ax=axes)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
