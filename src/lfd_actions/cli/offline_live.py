"""``classify_action -g --online``: the group recordings replayed through the live recogniser.

Each recording is fed sample by sample at its own time stamps, with an
update every 1/``--rate`` s of its clock (``live.evaluation.replay``), as the
``recognize_live`` node would see it. The label timeline is printed (each
change: time since the first sample, label, progress) and, where the true
labels and boundaries are known, scored (``live.evaluation.score``); the final
partitions are scored as ``-g`` scores them, and are ``-g``'s own: the
recogniser ends a recording with the same call.
"""
from __future__ import annotations

import json
import os
from typing import List, Optional

from ..classify.evaluation import Progress
from ..live.evaluation import LiveSummary, plot_timeline, replay, score
from ..live.options import LiveOptions
from ..live.recogniser import LiveRecogniser
from ..segment.group_evaluation import GroupEvaluation, GroupOutcome, format_group_report, plot_name
from .common import UsageError


def run_online(arguments, classifier, recordings, options) -> int:
    """Replay, print, score and plot; raises UsageError on what the live recogniser cannot do."""
    if classifier.method != 'dtw' or classifier.band is not None:
        raise UsageError('--online compares with the DTW classifier without a band '
                         '(no --method bins, no --band)')
    if arguments.rate <= 0:
        raise UsageError(f'--rate must be > 0, got {arguments.rate}')
    recogniser = LiveRecogniser(classifier, options, LiveOptions())
    evaluation = GroupEvaluation()
    summary = LiveSummary()
    per_recording: List[dict] = []
    lines: List[str] = []
    progress = Progress(len(recordings))
    for index, (demo, boundaries) in enumerate(recordings):
        try:
            result = replay(recogniser, demo, arguments.rate)
        except ValueError as error:
            raise UsageError(f'test file: {error}') from None
        outcome = GroupOutcome(demo, result.final, demo.labels, boundaries)
        evaluation.outcomes.append(outcome)
        scores = []
        if demo.labels and boundaries is not None:
            scores = score(result.timeline, demo, demo.labels, boundaries, options)
        summary.primitives.extend(scores)
        summary.update_seconds.extend(result.update_seconds)
        origin = float(demo.times[0]) if len(demo) else 0.0
        changes = [(round(t - origin, 2), label, round(p, 2))
                   for t, label, p in result.timeline.changes()]
        per_recording.append({'source': demo.source, 'changes': changes,
                              'figures': LiveSummary(scores, result.update_seconds).as_json()})
        lines.append(f'{demo.source}: live ' + '  '.join(f'{t:.1f} s {label}' +
                                                         (f' ({100 * p:.0f}%)' if label != 'idle' else '')
                                                         for t, label, p in changes))
        progress.step(demo.source)
        if arguments.plot:
            target = os.path.join(arguments.plot, plot_name(demo, index))
            try:
                plot_timeline(result.timeline, demo, outcome, target, options)
            except OSError as error:
                raise UsageError(f'cannot write {target}: {error.strerror}') from None
    figures = summary.as_json()
    if arguments.json:
        result = evaluation.as_json()
        result.update({'k': classifier.k_, 'method': classifier.method,
                       'segment_method': options.method, 'part_cost': options.part_cost,
                       'rate': arguments.rate, 'online': per_recording})
        result.update(figures)
        print(json.dumps(result, sort_keys=True))
    else:
        print('\n'.join(lines))
        print()
        print('Final partitions (as -g):')
        print(format_group_report(evaluation))
        print(format_figures(figures))
    return 0


def format_figures(figures: dict) -> str:
    """The live figures in two lines (or why there are none)."""
    if not figures['primitives']:
        text = 'Live: no primitive with known label and boundaries to score'
    else:
        text = (f'Live, over {figures["primitives"]} primitives: frame accuracy '
                f'{100 * figures["frame_accuracy"]:.1f}%, median delay {figures["median_delay"]:.2f} s, '
                f'named before half-way {100 * figures["early_fraction"]:.0f}%, '
                f'{figures["flips_per_primitive"]:.2f} flips per primitive')
    ms: Optional[float] = figures['update_ms_p95']
    if ms is not None:
        text += f'\nUpdates: {figures["updates"]}, 95% within {ms:.1f} ms'
    return text
