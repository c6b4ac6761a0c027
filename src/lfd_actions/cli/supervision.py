"""Supervised classification in a terminal: the offline CLI's ``-s``.

For each demonstration the classifier shows its guess and a person says
whether it is right, gives the correct label when it is not, or skips it.
Every confirmed or corrected demonstration is appended to the dataset file
(crash-safe, ``dataset.append_demonstration``) and joins the neighbours at
once, so the next guess already uses it. Prompts go to ``ask_stream``
(stderr), so that stdout keeps only the report (or ``--json``); answers come
line by line from ``answer_stream`` (stdin), which tests feed.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence, TextIO

from ..classify.classifier import KNeighborsDTW
from ..classify.evaluation import Evaluation, Outcome
from ..dataset import GROUP_SEPARATOR, Demonstration, append_demonstration, validate_label

YES = ('y', 'yes')
NO = ('n', 'no')
SKIP = ('s', 'skip')
QUIT = ('q', 'quit')


class Stopped(Exception):
    """The person quit, or the answers ran out (end of input)."""


@dataclass
class SupervisedRun:
    """The outcomes the person answered, scored against their answers."""

    evaluation: Evaluation
    confirmed: int = 0
    corrected: int = 0
    skipped: int = 0
    unanswered: int = 0
    appended: List[Demonstration] = field(default_factory=list)

    def summary(self, path: str) -> str:
        return (f'supervised: {self.confirmed} confirmed, {self.corrected} corrected, '
                f'{self.skipped} skipped, {self.unanswered} not asked; appended '
                f'{len(self.appended)} demonstrations to {path}')


def check_true_label(label: str) -> str:
    """The label a person typed, if it can be stored as a primitive's label; else ValueError."""
    if not label:
        raise ValueError('a label is needed')
    validate_label(label)
    if GROUP_SEPARATOR in label:
        raise ValueError(f'{GROUP_SEPARATOR!r} separates the labels of a group recording; '
                         'give one primitive\'s label')
    return label


class Supervisor:
    """Asks about each guess; appends and learns what the person confirms or corrects."""

    def __init__(self, classifier: KNeighborsDTW, dataset_path: str,
                 answer_stream: Optional[TextIO] = None, ask_stream: Optional[TextIO] = None,
                 append: Optional[Callable[[str, Demonstration], None]] = None):
        self.classifier = classifier
        self.dataset_path = dataset_path
        self.answers = answer_stream if answer_stream is not None else sys.stdin
        self.out = ask_stream if ask_stream is not None else sys.stderr
        self.append = append if append is not None else append_demonstration

    def _ask(self, prompt: str) -> str:
        self.out.write(prompt)
        self.out.flush()
        line = self.answers.readline()
        if not line:
            self.out.write('\n')
            raise Stopped()
        if not (hasattr(self.answers, 'isatty') and self.answers.isatty()):
            self.out.write(line if line.endswith('\n') else line + '\n')  # a log reads like a session
        return line.strip()

    def _true_label(self) -> str:
        while True:
            answer = self._ask('  true label: ')
            try:
                return check_true_label(answer)
            except ValueError as error:
                self.out.write(f'  {error}\n')

    def run(self, tests: Sequence[Demonstration]) -> SupervisedRun:
        """Ask about every demonstration of ``tests`` in turn (until quit or end of input)."""
        run = SupervisedRun(Evaluation(k=self.classifier.k_, method=self.classifier.method,
                                       automatic_k=self.classifier.k is None))
        for position, demo in enumerate(tests):
            try:
                result = self.classifier.classify(demo)
            except ValueError as error:
                self.out.write(f'[{position + 1}/{len(tests)}] {demo.source}: cannot classify '
                               f'it ({error}); skipped\n')
                run.skipped += 1
                continue
            hint = f' (the file says {demo.label})' if demo.label else ''
            nearest = ', '.join(f'{n.label} {n.distance:.4f}' for n in result.neighbours)
            self.out.write(f'[{position + 1}/{len(tests)}] {demo.source}{hint}\n'
                           f'  guess: {result.label} ({100 * result.confidence:.0f}%); '
                           f'nearest: {nearest}\n')
            try:
                truth = self._answer(result.label)
            except Stopped:
                run.unanswered = len(tests) - position
                break
            if truth is None:
                run.skipped += 1
                continue
            learned = Demonstration(demo.samples, truth, demo.source, text=demo.text)
            # Learn in memory first: a demonstration the classifier refuses is not written.
            self.classifier.add(learned)
            self.append(self.dataset_path, learned)
            run.appended.append(learned)
            if truth == result.label:
                run.confirmed += 1
            else:
                run.corrected += 1
            run.evaluation.outcomes.append(Outcome(demo, truth, result))
        return run

    def _answer(self, guess: str) -> Optional[str]:
        """The true label, or None to skip; raises Stopped on quit or end of input."""
        while True:
            answer = self._ask(f'  is it {guess}? [y]es, [n]o, [s]kip, [q]uit: ').lower()
            if answer in YES:
                return guess
            if answer in NO:
                return self._true_label()
            if answer in SKIP:
                return None
            if answer in QUIT:
                raise Stopped()
            self.out.write('  answer y, n, s or q\n')
