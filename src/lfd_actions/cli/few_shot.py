"""``classify_action --few-shot N``: how well N demonstrations per label teach the classifier.

Each draw trains on N random demonstrations per label of the ``-d`` files
and tests on the rest of them (or on the ``-t`` files); the report gives the
mean, worst and best accuracy over the draws and the confusions summed over
them (``lfd_actions.classify.few_shot``).
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Callable, List

from ..classify.classifier import KNeighborsDTW
from ..classify.evaluation import format_report, k_text, plot_matrix
from ..classify.few_shot import DRAWS, FewShotResult, explain_miss, few_shot
from ..dataset import Demonstration
from .common import UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options only --few-shot uses."""
    group = parser.add_argument_group('few-shot evaluation (--few-shot N)')
    group.add_argument('--few-shot', type=int, metavar='N',
                       help='train on N random demonstrations per label of the datasets, test on '
                            'the rest (or on -t TEST); repeated over --draws draws')
    group.add_argument('--draws', type=int, default=DRAWS, metavar='D',
                       help=f'draws of the few-shot evaluation (default {DRAWS})')
    group.add_argument('--seed', type=int, default=0, metavar='S',
                       help='seed of the draws (default 0)')


def run_few_shot(arguments: argparse.Namespace, make_classifier: Callable[[], KNeighborsDTW],
                 pool: List[Demonstration], tests) -> int:
    """Draw, score, print (or --json) and --plot; raises UsageError on bad input."""
    if arguments.cross_validate or arguments.supervised or arguments.group:
        raise UsageError('--few-shot draws its own training sets: --cross-validate, -s and -g '
                         'do not apply')
    if arguments.few_shot < 1:
        raise UsageError(f'--few-shot must be at least 1, got {arguments.few_shot}')
    if arguments.draws < 1:
        raise UsageError(f'--draws must be at least 1, got {arguments.draws}')

    def report(index, classifier, evaluation):
        if not arguments.verbose or arguments.json:
            return
        for outcome in evaluation.outcomes:
            if outcome.truth != outcome.result.label:
                print(f'draw {index + 1}: {explain_miss(classifier, outcome)}')

    try:
        result = few_shot(make_classifier, pool, arguments.few_shot, arguments.draws,
                          arguments.seed, tests, on_draw=report, jobs=arguments.jobs)
    except ValueError as error:
        raise UsageError(f'--few-shot: {error}') from None
    if result.left_out:
        print(f'warning: {result.left_out} dataset demonstrations are copies of test '
              'demonstrations: never drawn', file=sys.stderr)
    if not any(e.total for e in result.evaluations):
        raise UsageError('--few-shot: nothing left to test (every demonstration was drawn); '
                         'give -t TEST or a smaller N')
    if arguments.json:
        print(json.dumps(result.as_json(), sort_keys=True))
    else:
        print(format_few_shot(result, tests is not None))
    if arguments.plot:
        try:
            plot_few_shot(result, arguments.plot)
        except OSError as error:
            raise UsageError(f'cannot write {arguments.plot}: {error.strerror}') from None
    return 0


def format_few_shot(result: FewShotResult, given_tests: bool) -> str:
    """The summed confusion table, then the accuracies over the draws."""
    summed = result.summed()
    lines = [f'{result.n} demonstration{"s" if result.n > 1 else ""} per label, '
             f'{len(result.evaluations)} draws (seed {result.seed}), tested on '
             + ('the test files' if given_tests else 'the rest of the datasets'),
             'Summed over the draws:']
    lines += format_report(summed).splitlines()[:-1]
    per_draw = ' '.join(f'{100 * a:.0f}' for a in result.accuracies)
    lines.append(f'Accuracy per draw (%): {per_draw}')
    lines.append(f'Mean accuracy: {100 * result.mean_accuracy:.2f}% (worst draw '
                 f'{100 * result.worst_accuracy:.2f}%, best {100 * result.best_accuracy:.2f}%; '
                 f'k={k_text(summed)}, method={summed.method})')
    return '\n'.join(lines)


def plot_few_shot(result: FewShotResult, path: str) -> None:
    """The mean confusion matrix over the draws as a PNG."""
    labels = result.labels()
    confusion = result.confusion()
    draws = max(len(result.evaluations), 1)
    matrix = [[confusion[t][p] / draws for p in labels] for t in labels]
    plot_matrix(labels, matrix, f'{result.n} per label, mean of {draws} draws: '
                f'{100 * result.mean_accuracy:.1f}% (worst {100 * result.worst_accuracy:.1f}%)',
                path, '{:.1f}')
