"""``classify_action -g``: segment every line of the test files as a group recording.

Each line is partitioned into primitives (``segmentation``) and the label
sequence printed with sample ranges. A labelled line (``a|b|c``) is scored:
exact sequence, label edit distance, and, where true boundaries are known
(the sidecar file ``TEST.boundaries`` or the simulator's
``TEST.boundaries.jsonl`` beside the test file, or ``--boundaries FILE``;
formats in ``group_evaluation``), boundary precision,
recall and F1. ``--plot DIR`` writes one PNG per recording.
"""
from __future__ import annotations

import argparse
import json
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, List, Optional

from ..classify.evaluation import Progress
from ..dataset import DatasetError
from ..segment.group_evaluation import (GroupEvaluation, GroupOutcome, find_sidecar, format_group_report,
                                        line_number, plot_name, plot_segmentation, read_boundaries)
from ..segment.options import METHODS, PART_COSTS, SegmentationOptions
from ..segment.segmentation import segment_and_classify
from .common import UsageError, load


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options only -g uses."""
    group = parser.add_argument_group('group recordings (-g)')
    group.add_argument('--boundaries', metavar='FILE',
                       help='true boundaries of the test file\'s lines (default: TEST.boundaries '
                            'or TEST.boundaries.jsonl when one exists)')
    group.add_argument('--max-segments', type=int, default=SegmentationOptions().max_segments,
                       metavar='N', help='most parts per recording (default %(default)s)')
    group.add_argument('--min-segment', type=float, default=SegmentationOptions().min_segment,
                       metavar='S', help='shortest part in seconds (default %(default)s)')
    group.add_argument('--segment-method', choices=METHODS, default=SegmentationOptions().method,
                       help='joint: partitions scored by the classifier (default); '
                            'motion: cut at pauses')
    group.add_argument('--online', action='store_true',
                       help='replay each recording sample by sample through the live recogniser '
                            '(as recognize_live sees it) and score its label timeline too')
    group.add_argument('--rate', type=float, default=10.0, metavar='HZ',
                       help='with --online: updates per second of the recording (default %(default)s)')
    group.add_argument('--part-cost', choices=PART_COSTS, default=SegmentationOptions().part_cost,
                       help='raw: a part costs its DTW cost to a stored primitive (default); '
                            'per_sample: the distance per sample, nothing per part')


def run_group(arguments: argparse.Namespace, classifier) -> int:
    """Segment, print, score and plot; raises UsageError on bad input."""
    if not arguments.test:
        raise UsageError('-g needs -t TEST: the group recordings to segment')
    if arguments.cross_validate:
        raise UsageError('-g segments the -t files; --cross-validate does not apply')
    if arguments.supervised:
        raise UsageError('give either -g or -s, not both')
    if arguments.boundaries and len(arguments.test) > 1:
        raise UsageError('--boundaries goes with a single -t file (or put TEST.boundaries '
                         'beside each)')
    try:
        options = SegmentationOptions(max_segments=arguments.max_segments,
                                      min_segment=arguments.min_segment,
                                      method=arguments.segment_method,
                                      part_cost=arguments.part_cost)
    except ValueError as error:
        raise UsageError(str(error)) from None

    recordings = []
    for path in arguments.test:
        part = load([path], arguments.strict, 'test file')
        known = _boundaries_for(path, arguments.boundaries, UsageError)
        for demo in part:
            boundaries = None
            if known is not None:
                number = line_number(demo)
                boundaries = known.get(number, []) if number is not None else None
            recordings.append((demo, boundaries))
    if not recordings:
        raise UsageError('the test file holds no recording: ' + ', '.join(arguments.test))
    if arguments.plot:
        try:
            os.makedirs(arguments.plot, exist_ok=True)
        except OSError as error:
            raise UsageError(f'cannot make the plot directory {arguments.plot}: '
                             f'{error.strerror}') from None

    if arguments.online:
        from .offline_live import run_online
        return run_online(arguments, classifier, recordings, options)
    evaluation = GroupEvaluation()
    progress = Progress(len(recordings))
    segmentations = _segment_all(classifier, [demo for demo, _ in recordings], options,
                                 arguments.jobs)
    for index, (demo, boundaries) in enumerate(recordings):
        try:
            segmentation = next(segmentations)
        except ValueError as error:
            raise UsageError(f'test file: {error}') from None
        outcome = GroupOutcome(demo, segmentation, demo.labels, boundaries)
        evaluation.outcomes.append(outcome)
        progress.step(demo.source)
        if arguments.plot:
            target = os.path.join(arguments.plot, plot_name(demo, index))
            try:
                plot_segmentation(outcome, target)
            except OSError as error:
                raise UsageError(f'cannot write {target}: {error.strerror}') from None

    if arguments.json:
        result = evaluation.as_json()
        result.update({'k': classifier.k_, 'method': classifier.method,
                       'segment_method': options.method, 'part_cost': options.part_cost})
        print(json.dumps(result, sort_keys=True))
    else:
        print(format_group_report(evaluation))
    return 0


def _segment_all(classifier, demos, options, jobs: int):
    """Segmentations of ``demos`` in order, ``jobs`` recordings at a time (same results).

    The compiled kernels release the GIL, so threads use several cores.
    """
    if jobs <= 1 or len(demos) < 2:
        for demo in demos:
            yield segment_and_classify(classifier, demo, options)
        return
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        yield from pool.map(lambda demo: segment_and_classify(classifier, demo, options), demos)


def _boundaries_for(path: str, explicit: Optional[str], error_type) -> Optional[Dict[int, List]]:
    """True boundaries of one test file's lines, or None when none are known."""
    source = explicit or find_sidecar(path)
    if source is None:
        return None
    try:
        return read_boundaries(source)
    except DatasetError as error:
        raise error_type(f'boundaries {error}') from None
