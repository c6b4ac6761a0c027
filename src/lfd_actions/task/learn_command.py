"""``learn_task FILE... --task NAME -o PROGRAM.yaml [--json]``: demonstrations of a task become its program.

Reads the demonstrations labelled NAME from the dataset files (with the
objects each watched, ``tracked_objects``), learns the program
(``learning.learn_program``: the classifier's own segmentation, against
``--dataset``, the embedded default unless given) and writes it to
PROGRAM.yaml atomically. It prints the steps, or with ``--json`` one
object: ``{"task", "program", "learned_from", "steps": [{"label", "frame",
"fingers", "carries", "duration", "goal": {"position", "orientation"}}],
"notes"}``. Exit status 0 when written; 1, with one line on stderr and
PROGRAM.yaml untouched, when the files cannot be read, none of their
demonstrations is of NAME (the labels there are named), one watched no
objects, or they do not show the same task; 2 for a bad command line.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import List, Optional

from ..cli.common import EXIT_FAILURE, UsageError, load, run_command
from ..segment.options import SegmentationOptions
from .learning import FRAME_MODES, LearningError, learn_program
from .program import Program, save_program


def arguments(argv: List[str], default_dataset: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog='learn_task', description='Learn a task\'s program from its '
                                     'demonstrations (docs/tasks.md).')
    parser.add_argument('files', nargs='+', metavar='FILE', help='dataset files holding the demonstrations')
    parser.add_argument('--task', required=True, metavar='NAME', help='the label of the task\'s demonstrations')
    parser.add_argument('-o', '--output', required=True, metavar='PROGRAM.yaml', help='where to write the program')
    parser.add_argument('--json', action='store_true', help='print one JSON object')
    parser.add_argument('--dataset', default=default_dataset, metavar='KNOWN.csv',
                        help='the primitives the segmentation names (default: the embedded default dataset)')
    parser.add_argument('--frames', choices=FRAME_MODES, default='choose',
                        help='choose: each step in the frame it is most consistent in (default); '
                             'base: every goal in the base frame (the baseline replay)')
    return parser.parse_args(argv)


def describe(program: Program, path: str, notes: List[str]) -> dict:
    return {'task': program.task, 'program': path, 'learned_from': program.learned_from,
            'steps': [{'label': s.label, 'frame': s.frame, 'fingers': s.fingers, 'carries': s.carries,
                       'duration': round(s.duration, 3),
                       'goal': {'position': [round(float(v), 4) for v in s.position],
                                'orientation': [round(float(v), 4) for v in s.orientation]}}
                      for s in program.steps],
            'notes': notes}


def text(program: Program, path: str, notes: List[str]) -> str:
    lines = [f'{program.task}: {len(program.steps)} steps from {len(program.learned_from)} '
             f'demonstration{"s" if len(program.learned_from) != 1 else ""}, written to {path}']
    for number, step in enumerate(program.steps, start=1):
        x, y, z = step.position
        held = f', carrying {step.carries}' if step.carries else ''
        fingers = f', then {step.fingers}' if step.fingers != 'none' else ''
        lines.append(f'{number:3d}. {step.label:<8s} to ({x:+.3f}, {y:+.3f}, {z:+.3f}) m in {step.frame}'
                     f'{held}{fingers} ({step.duration:.1f} s)')
    lines += [f'note: {note}' for note in notes]
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    output = os.path.abspath(args.output)
    if os.path.isdir(output) or not os.path.isdir(os.path.dirname(output)):
        raise UsageError(f'cannot write the program to {args.output}: '
                         f'{"it is a directory" if os.path.isdir(output) else "no such directory"}')
    demonstrations = load(args.files, False, 'demonstrations')
    chosen = [d for d in demonstrations if d.label == args.task]
    if not chosen:
        labels = ', '.join(sorted(demonstrations.label_counts())) or 'none'
        raise UsageError(f'no demonstration of {args.task!r} in {", ".join(args.files)} (labels there: {labels})')
    blind = [d.source for d in chosen if not d.objects]
    if blind:
        raise UsageError(f'{", ".join(blind)}: the demonstration watched no objects (record it with the '
                         f'recorder\'s ~objects or ~scene_objects, docs/recording.md)')
    from ..classify.classifier import KNeighborsDTW  # numba: only once the input is good
    known = load([args.dataset], False, 'dataset')
    if not len(known):
        raise UsageError(f'dataset {args.dataset} holds no demonstrations to segment with')
    classifier = KNeighborsDTW().fit(known.demonstrations)
    try:
        learned = learn_program(chosen, classifier, args.task, SegmentationOptions(), args.frames)
    except LearningError as error:
        raise UsageError(str(error)) from None
    try:
        save_program(output, learned.program)
    except OSError as error:
        raise UsageError(f'cannot write the program to {args.output}: {error.strerror or error}') from None
    if args.json:
        print(json.dumps(describe(learned.program, args.output, learned.notes)))
    else:
        print(text(learned.program, args.output, learned.notes))
    return 0


def main(argv: Optional[List[str]] = None, default_dataset: str = '') -> int:
    try:
        args = arguments(sys.argv[1:] if argv is None else argv, default_dataset)
    except SystemExit as error:  # argparse: a usage error
        return int(error.code or 0)
    status = run_command(run, args, 'learn_task')
    return status if status in (0, EXIT_FAILURE, 130) else EXIT_FAILURE
