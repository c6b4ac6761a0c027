"""study_report: the controller study's figures from a trials file (and the preferences).

Per task, with its two controllers: how many participants were faster with
each (the study's figure 9), the mean and median improvement (the baseline's
seconds minus the other's, per participant: what the other saves), and a
paired two-sided Wilcoxon signed-rank test over participants
(``scipy.stats.wilcoxon`` with its defaults) with the number of pairs.
A participant's seconds with a controller are the mean of their successful
trials; failed trials are counted apart and never averaged in, and a
participant without a success with both controllers is no pair. With fewer
than 2 pairs the report says so instead of a p-value. Preference counts
(figure 10) come from ``participant,preferred`` rows.

Rows with an ``assist`` column (``none``, ``blend``; empty is ``none``) are
compared by assistance condition too, as controllers are, per task and
controller: paired by participant and scene (``seed``), each pair's seconds
and ``input_effort`` the mean of its successful trials, the medians of the
two conditions and how much lower the other's is, the success counts, and
paired Wilcoxon tests of time and of effort. The controllers are then
compared on the unassisted rows.

    study_report FILE [--preferences PREFS.csv] [--plot DIR] [--json] [--baseline NAME]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
from collections import Counter, defaultdict
from typing import Dict, List, Optional, Sequence

from .trials_file import TrialRow, read_preferences, read_rows

DEFAULT_BASELINE = 'kinova_joystick'  # the arm's own joystick: the study's baseline


def _baseline(controllers: Sequence[str], wanted: Optional[str]) -> str:
    if wanted in controllers:
        return wanted
    return DEFAULT_BASELINE if DEFAULT_BASELINE in controllers else sorted(controllers)[-1]


def summarize_task(rows: Sequence[TrialRow], baseline: Optional[str] = None) -> dict:
    """The figures of one task's rows (all of the same task)."""
    controllers = sorted({r.controller for r in rows})
    trials = Counter(r.controller for r in rows)
    failed = Counter(r.controller for r in rows if not r.success)
    seconds: Dict[str, Dict[str, List[float]]] = defaultdict(lambda: defaultdict(list))
    for row in rows:
        if row.success:
            seconds[row.controller][row.participant].append(row.seconds)
    means = {c: {p: statistics.fmean(values) for p, values in seconds[c].items()} for c in controllers}
    summary = {'controllers': controllers, 'trials': dict(trials),
               'failed': {c: failed.get(c, 0) for c in controllers},
               'mean_seconds': {c: statistics.fmean(means[c].values()) if means[c] else None
                                for c in controllers},
               'median_seconds': {c: statistics.median(means[c].values()) if means[c] else None
                                  for c in controllers},
               'faster': {c: 0 for c in controllers}, 'ties': 0, 'pairs': 0,
               'mean_improvement': None, 'median_improvement': None, 'mean_improvement_percent': None,
               'wilcoxon_p': None, 'note': ''}
    if len(controllers) != 2:
        summary['note'] = (f'{len(controllers)} controller(s) ({", ".join(controllers)}): a comparison '
                           'needs exactly two')
        return summary
    base = _baseline(controllers, baseline)
    other = next(c for c in controllers if c != base)
    summary.update(baseline=base, improved=other)
    participants = sorted(set(means[base]) & set(means[other]))
    summary['pairs'] = len(participants)
    for p in participants:
        if means[base][p] == means[other][p]:
            summary['ties'] += 1
        else:
            summary['faster'][other if means[other][p] < means[base][p] else base] += 1
    gains = [means[base][p] - means[other][p] for p in participants]
    if gains:
        summary['mean_improvement'] = statistics.fmean(gains)
        summary['median_improvement'] = statistics.median(gains)
        summary['mean_improvement_percent'] = statistics.fmean(
            100.0 * g / means[base][p] for g, p in zip(gains, participants) if means[base][p] > 0)
    if len(participants) < 2:
        summary['note'] = f'fewer than 2 complete pairs ({len(participants)}): no Wilcoxon test'
        return summary
    summary['wilcoxon_p'], summary['note'] = _wilcoxon([means[other][p] for p in participants],
                                                       [means[base][p] for p in participants])
    return summary


def _wilcoxon(x: List[float], y: List[float]):
    from scipy.stats import wilcoxon
    if all(a == b for a, b in zip(x, y)):
        return None, 'every pair took the same time: no Wilcoxon test'
    try:
        p = float(wilcoxon(x, y).pvalue)
    except ValueError as error:
        return None, f'no Wilcoxon test: {error}'
    return (p, '') if math.isfinite(p) else (None, 'the Wilcoxon test gave no p-value')


def assist_of(row: TrialRow) -> str:
    return (row.extras.get('assist') or '').strip() or 'none'


def _number(text) -> Optional[float]:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def compare_assistance(rows: Sequence[TrialRow], other: str, base: str = 'none') -> dict:
    """One task's and controller's rows: ``other`` against ``base``, paired by participant and seed."""
    cells: Dict[str, Dict[tuple, List[TrialRow]]] = {base: defaultdict(list), other: defaultdict(list)}
    for row in rows:
        if assist_of(row) in cells:
            cells[assist_of(row)][(row.participant, row.extras.get('seed', ''))].append(row)
    keys = sorted(set(cells[base]) & set(cells[other]))
    summary = {'pairs': len(keys), 'conditions': [base, other], 'note': ''}
    summary['succeeded'] = {c: sum(r.success for k in keys for r in cells[c][k]) for c in (base, other)}
    summary['trials'] = {c: sum(len(cells[c][k]) for k in keys) for c in (base, other)}
    for name, value in (('seconds', lambda r: r.seconds),
                        ('input_effort', lambda r: _number(r.extras.get('input_effort')))):
        pairs = []
        for key in keys:
            means = [[value(r) for r in cells[c][key] if r.success and value(r) is not None] for c in (base, other)]
            if all(means):
                pairs.append((statistics.fmean(means[0]), statistics.fmean(means[1])))
        medians = [statistics.median(p[i] for p in pairs) if pairs else None for i in (0, 1)]
        summary[name] = {'pairs': len(pairs), 'median': dict(zip((base, other), medians)),
                         'lower_percent': (100.0 * (1.0 - medians[1] / medians[0])
                                           if pairs and medians[0] else None),
                         'wilcoxon_p': None}
        if len(pairs) >= 2:
            summary[name]['wilcoxon_p'], note = _wilcoxon([p[1] for p in pairs], [p[0] for p in pairs])
            if note:
                summary['note'] += f'{name}: {note}. '
        else:
            summary['note'] += f'{name}: fewer than 2 complete pairs ({len(pairs)}): no Wilcoxon test. '
    summary['note'] = summary['note'].strip()
    return summary


def summarize_assistance(rows: Sequence[TrialRow]) -> Dict[str, dict]:
    """``{"TASK/CONTROLLER/CONDITION": comparison with none}`` where both were run."""
    groups: Dict[tuple, List[TrialRow]] = defaultdict(list)
    for row in rows:
        groups[(row.task, row.controller)].append(row)
    out = {}
    for (task, controller), group in sorted(groups.items()):
        conditions = sorted({assist_of(r) for r in group} - {'none'})
        if len(conditions) < len({assist_of(r) for r in group}):
            for other in conditions:
                out[f'{task}/{controller}/{other}'] = compare_assistance(group, other)
    return out


def summarize(rows: Sequence[TrialRow], preferences: Optional[Dict[str, str]] = None,
              baseline: Optional[str] = None) -> dict:
    """``{"tasks": {TASK: {...}}, "assistance": {...}, "preferences": {CONTROLLER: count}}``."""
    assistance = summarize_assistance(rows)
    if len({assist_of(r) for r in rows}) > 1:
        rows = [r for r in rows if assist_of(r) == 'none']
    by_task: Dict[str, List[TrialRow]] = defaultdict(list)
    for row in rows:
        by_task[row.task].append(row)
    return {'tasks': {task: summarize_task(task_rows, baseline) for task, task_rows in sorted(by_task.items())},
            'assistance': assistance,
            'preferences': dict(sorted(Counter((preferences or {}).values()).items()))}


def _s(value: Optional[float], unit: str = ' s') -> str:
    return '-' if value is None else f'{value:.1f}{unit}'


def text(summary: dict) -> str:
    lines = []
    for task, figures in summary['tasks'].items():
        controllers = figures['controllers']
        lines.append(f'{task}: {figures["pairs"]} complete pair(s) of participants')
        for c in controllers:
            lines.append(f'  {c}: mean {_s(figures["mean_seconds"][c])}, median '
                         f'{_s(figures["median_seconds"][c])} over successful trials; '
                         f'{figures["failed"][c]} of {figures["trials"].get(c, 0)} trial(s) failed '
                         '(not averaged in)')
        if 'baseline' in figures:
            base, other = figures['baseline'], figures['improved']
            lines.append(f'  faster with {other}: {figures["faster"][other]}, with {base}: '
                         f'{figures["faster"][base]}, ties: {figures["ties"]}')
            if figures['mean_improvement'] is not None:
                lines.append(f'  improvement of {other} over {base}: mean {_s(figures["mean_improvement"])} '
                             f'({_s(figures["mean_improvement_percent"], " %")}), median '
                             f'{_s(figures["median_improvement"])}')
        if figures['wilcoxon_p'] is not None:
            lines.append(f'  Wilcoxon signed-rank, paired, two-sided: p = {figures["wilcoxon_p"]:.4g} '
                         f'(n = {figures["pairs"]})')
        if figures['note']:
            lines.append(f'  {figures["note"]}')
    for key, figures in summary.get('assistance', {}).items():
        task, controller, other = key.split('/')
        base = figures['conditions'][0]
        lines.append(f'assistance, {task} with {controller}: {figures["pairs"]} pair(s) of participant and scene')
        for c in figures['conditions']:
            lines.append(f'  {c}: median {_s(figures["seconds"]["median"][c])}, input effort median '
                         f'{_s(figures["input_effort"]["median"][c])}; {figures["succeeded"][c]} of '
                         f'{figures["trials"][c]} trial(s) succeeded')
        for name, label in (('seconds', 'time'), ('input_effort', 'input effort')):
            f = figures[name]
            if f['lower_percent'] is not None:
                p = ('' if f['wilcoxon_p'] is None
                     else f'; Wilcoxon signed-rank, paired, two-sided: p = {f["wilcoxon_p"]:.4g}')
                lines.append(f'  {other} against {base}: median {label} {f["lower_percent"]:.0f}% lower'
                             f'{p} (n = {f["pairs"]})')
        if figures['note']:
            lines.append(f'  {figures["note"]}')
    if summary['preferences']:
        lines.append('preferred: ' + ', '.join(f'{c} {n}' for c, n in summary['preferences'].items()))
    return '\n'.join(lines)


def plot(summary: dict, folder: str) -> List[str]:
    """figure 9 (faster.png) and, with preferences, figure 10 (preferences.png) in ``folder``."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    os.makedirs(folder, exist_ok=True)
    written = []
    tasks = list(summary['tasks'])
    controllers = sorted({c for f in summary['tasks'].values() for c in f['controllers']})
    figure, axes = plt.subplots(figsize=(1.8 + 1.6 * max(1, len(tasks)), 3.2))
    width = 0.8 / max(1, len(controllers))
    for k, controller in enumerate(controllers):
        counts = [summary['tasks'][t]['faster'].get(controller, 0) for t in tasks]
        axes.bar([i + k * width for i in range(len(tasks))], counts, width, label=controller)
    axes.set_xticks([i + width * (len(controllers) - 1) / 2 for i in range(len(tasks))])
    axes.set_xticklabels(tasks)
    axes.set_ylabel('participants faster with it')
    axes.legend()
    figure.tight_layout()
    written.append(os.path.join(folder, 'faster.png'))
    figure.savefig(written[-1], dpi=120)
    plt.close(figure)
    if summary['preferences']:
        figure, axes = plt.subplots(figsize=(3.6, 3.2))
        names = list(summary['preferences'])
        axes.bar(names, [summary['preferences'][n] for n in names])
        axes.set_ylabel('participants who preferred it')
        figure.tight_layout()
        written.append(os.path.join(folder, 'preferences.png'))
        figure.savefig(written[-1], dpi=120)
        plt.close(figure)
    return written


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='study_report', description=__doc__.split('\n\n')[0])
    parser.add_argument('trials', help='the trials file (study.launch appends to it)')
    parser.add_argument('--preferences', help='participant,preferred rows')
    parser.add_argument('--plot', metavar='DIR', help='write faster.png and preferences.png here')
    parser.add_argument('--json', action='store_true', help='print the figures as JSON')
    parser.add_argument('--baseline', help=f'the controller improved upon (default {DEFAULT_BASELINE} '
                        'when compared, else the last by name)')
    arguments = parser.parse_args(argv)
    try:
        rows, problems = read_rows(arguments.trials)
        preferences = None
        if arguments.preferences:
            preferences, more = read_preferences(arguments.preferences)
            problems += more
    except OSError as error:
        print(f'study_report: cannot read {error.filename}: {error.strerror}', file=sys.stderr)
        return 2
    for problem in problems:
        print(f'study_report: {problem}', file=sys.stderr)
    summary = summarize(rows, preferences, arguments.baseline)
    print(json.dumps(summary, indent=2, sort_keys=True) if arguments.json else text(summary))
    if arguments.plot:
        for path in plot(summary, arguments.plot):
            print(f'study_report: wrote {path}', file=sys.stderr)
    return 0
