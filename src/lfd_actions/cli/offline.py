"""The offline evaluator behind ``rosrun lfd_actions classify_action``.

No ROS here: it reads dataset files, classifies, scores and prints. Every
problem with the input is one line on stderr and a non-zero exit status.
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import List, Optional

from ..classify.classifier import DEFAULT_K, METHODS, KNeighborsDTW
from ..classify.evaluation import (Evaluation, Progress, evaluate, format_neighbours, format_report,
                                   plot_confusion)
from ..classify.features import REPRESENTATIONS, FeatureOptions
from ..classify.mirror import MIRRORS
from ..dataset import Demonstration
from . import few_shot, offline_group
from .common import UsageError, load, run_command
from .supervision import Supervisor


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='classify_action',
        description='Classify demonstrations of primitive actions by k-nearest neighbours '
                    'under dynamic time warping. With -t or --cross-validate it evaluates '
                    'offline; otherwise it runs the live /classify_action service.',
        epilog='classify_action --via-service -t TEST [--service NAME] [-k K] [--json] scores '
               'the running service on TEST instead, with the same report (see README).')
    parser.add_argument('-d', '--dataset', action='append', default=[], metavar='DATASET',
                        help='labelled demonstrations to compare with (repeatable)')
    parser.add_argument('-t', '--test', action='append', default=[], metavar='TEST',
                        help='labelled demonstrations to classify and score (repeatable)')
    parser.add_argument('--cross-validate', action='store_true',
                        help='leave-one-out over the datasets (exact copies held out too)')
    parser.add_argument('-k', type=int, default=None,
                        help=f'neighbours that vote (default: chosen from the training set, '
                             f'{DEFAULT_K} but never more than the smallest label\'s count)')
    parser.add_argument('-j', '--jobs', type=int, default=1, metavar='N',
                        help='classify (with -g: segment) N test demonstrations at a time, '
                             'one per core (default 1; the results are the same)')
    parser.add_argument('--method', choices=METHODS, default='dtw',
                        help='dtw (default) or the study\'s temporal-bins baseline')
    parser.add_argument('--band', type=float, default=None, metavar='F',
                        help='Sakoe-Chiba band, fraction of the longer length (default: none)')
    parser.add_argument('--features', choices=REPRESENTATIONS, default='travel',
                        help='travel: the hand\'s motion seen from where it started (default); '
                             'joints: the study\'s joint angles and velocities, position and '
                             'orientation relative to the start, absolute fingers')
    parser.add_argument('--absolute', action='store_true',
                        help='compare absolute positions and joint angles, as the 2016 tool did '
                             '(the joints features, not relative to the start)')
    parser.add_argument('--mirror', choices=MIRRORS, default='auto',
                        help='compare with each demonstration reflected left for right too: auto '
                             '(default; not between labels taught as mirror images), on, off; '
                             'travel features only')
    parser.add_argument('-v', '--verbose', action='store_true',
                        help='show each test demonstration\'s nearest neighbours')
    parser.add_argument('--json', action='store_true', help='print one JSON object on stdout')
    parser.add_argument('--plot', metavar='PNG',
                        help='write the confusion matrix as a PNG (with -g: a directory, one '
                             'PNG per recording)')
    parser.add_argument('--strict', action='store_true',
                        help='refuse a dataset file with any malformed line')
    parser.add_argument('-s', '--supervised', action='store_true',
                        help='ask whether each guess is right and append corrected demonstrations')
    parser.add_argument('-g', '--group', action='store_true',
                        help='treat each test line as a recording of several primitives: '
                             'segment it, classify each part, score label sequences')
    offline_group.add_arguments(parser)
    few_shot.add_arguments(parser)
    return parser


def make_classifier(arguments: argparse.Namespace) -> KNeighborsDTW:
    """An unfitted classifier with the command line's settings; UsageError if they clash."""
    features = FeatureOptions(relative_to_start=not arguments.absolute,
                              representation='joints' if arguments.absolute else arguments.features)
    mirror = arguments.mirror
    if not features.mirrorable:
        if mirror == 'on':
            raise UsageError(f'--mirror on needs the travel features, not {features.kind}')
        mirror = 'off'
    try:
        return KNeighborsDTW(k=arguments.k, method=arguments.method, band=arguments.band,
                             features=features, mirror=mirror)
    except ValueError as error:
        raise UsageError(str(error)) from None


def run(arguments: argparse.Namespace) -> int:
    if not arguments.dataset:
        raise UsageError('no dataset given (-d DATASET)')
    if arguments.test and arguments.cross_validate:
        raise UsageError('give either -t TEST or --cross-validate, not both')
    if arguments.supervised and not arguments.test:
        raise UsageError('-s (supervised) needs -t TEST: the demonstrations to ask about')
    if arguments.k is not None and arguments.k < 1:
        raise UsageError(f'-k must be at least 1, got {arguments.k}')
    if arguments.online and not arguments.group:
        raise UsageError('--online goes with -g (it replays group recordings)')
    if arguments.jobs < 1:
        raise UsageError(f'--jobs must be at least 1, got {arguments.jobs}')
    if arguments.absolute and arguments.features != 'travel':
        raise UsageError('--absolute is the joints features in absolute values: leave out '
                         '--features')
    classifier = make_classifier(arguments)

    training = load(arguments.dataset, arguments.strict, 'dataset')
    labelled = [d for d in training if d.label]
    if not labelled:
        raise UsageError('the dataset holds no labelled demonstration: '
                         + ', '.join(arguments.dataset))
    if arguments.few_shot is not None:
        tests = load_tests(arguments) if arguments.test else None
        return few_shot.run_few_shot(arguments, lambda: make_classifier(arguments), labelled,
                                     tests)
    try:
        classifier.fit(labelled)
    except ValueError as error:
        raise UsageError(f'dataset: {error}') from None

    if arguments.group:
        return offline_group.run_group(arguments, classifier)
    if arguments.cross_validate:
        tests = labelled
    elif arguments.supervised:
        tests = load(arguments.test, arguments.strict, 'test file').demonstrations
        return print_results(supervise(classifier, tests, arguments.dataset[0]), arguments)
    else:
        tests = load_tests(arguments)

    try:
        evaluation = evaluate(classifier, tests, on_outcome=reporter(len(tests), arguments),
                              leave_one_out=arguments.cross_validate, jobs=arguments.jobs)
    except ValueError as error:
        raise UsageError(f'test file: {error}') from None
    return print_results(evaluation, arguments)


def reporter(count: int, arguments: argparse.Namespace):
    """What to do with each of ``count`` outcomes: the progress bar, and its neighbours with -v."""
    progress = Progress(count)

    def report(outcome):
        progress.step(outcome.demo.source)
        if arguments.verbose and not arguments.json:
            print(format_neighbours(outcome))
    return report


def load_tests(arguments: argparse.Namespace) -> List[Demonstration]:
    """The labelled demonstrations of the -t files; warns about unlabelled ones."""
    test_set = load(arguments.test, arguments.strict, 'test file')
    tests = [d for d in test_set if d.label]
    if not tests:
        raise UsageError('the test file holds no labelled demonstration to score: '
                         + ', '.join(arguments.test))
    unlabelled = len(test_set) - len(tests)
    if unlabelled:
        print(f'warning: {unlabelled} unlabelled test demonstrations not scored', file=sys.stderr)
    return tests


def supervise(classifier: KNeighborsDTW, tests: List[Demonstration], path: str) -> Evaluation:
    """-s: ask about each guess in the terminal, append what is confirmed or corrected."""
    try:
        result = Supervisor(classifier, path).run(tests)
    except OSError as error:
        raise UsageError(f'cannot append to {path}: {error.strerror or error}') from None
    except ValueError as error:
        raise UsageError(f'test file: {error}') from None
    print(result.summary(path), file=sys.stderr)
    return result.evaluation


def print_results(evaluation: Evaluation, arguments: argparse.Namespace) -> int:
    """The report (or --json) on stdout, and the --plot; shared with --via-service."""
    if arguments.json:
        print(json.dumps(evaluation.as_json(), sort_keys=True))
    else:
        print(format_report(evaluation))
    if arguments.plot:
        try:
            plot_confusion(evaluation, arguments.plot)
        except OSError as error:
            raise UsageError(f'cannot write {arguments.plot}: {error.strerror}') from None
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    return run_command(run, build_parser().parse_args(argv))
