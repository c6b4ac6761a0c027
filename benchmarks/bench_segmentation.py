#!/usr/bin/env python3
"""How well group recordings are partitioned into primitives and named.

Sections (each printed as a table and written to ``--output`` as JSON):

* ``sim``: chained demonstrations of the simulator's scripted demonstrator
  (``lfd_actions.arm.demonstrator`` driving ``MicoSimulation`` in-process, no
  ROS), 2 to 5 primitives in random order, with and without pauses, seeded;
  truth from the demonstrator's own segment marks, written to a dataset and
  its ``.boundaries.jsonl`` sidecar and read back as any such file is; the
  classifier holds the embedded default dataset (80 simulated primitives).
  ``--chains FILE --train FILE ...`` scores a file of chained recordings
  instead (labels ``a|b|c``, truth in ``FILE.boundaries`` or
  ``FILE.boundaries.jsonl``), e.g. one ``demonstrate.launch chain:=true``
  wrote.
* ``synthetic`` (not run by default): the same on chains of
  ``lfd_actions.classify.synthetic`` primitives, the stand-in used before the
  simulator existed.
* ``real``: chains of real primitives drawn as a person makes them
  (``lfd_actions.segment.folds``: labels drawn independently, repeats
  included; each primitive's rest trimmed; no hold, or a hold of 0 to 0.5 s
  between primitives), on two folds that share no demonstration
  (``real_folds``: A is test_set_3, B test_set_1 + test_set_2 + demo_set).
  Every choice among ``CANDIDATES`` (rules, weights, thresholds) is made on
  one fold's 3-primitive chains, its classifiers storing that fold only
  (by the exact rate, among the candidates that read the real group
  recordings as before with that fold stored; ``COMPARISONS`` are measured
  beside them and never chosen),
  and reported on the other fold's chains of 2 to 5 primitives (classifiers
  storing the reported fold's other primitives and all of the choosing
  fold): chosen on A, reported on B, and the other way round. Each miss is
  put down to a kind (merged repeat, split part, wrong label, boundary).
  ``oracle`` is the exact rate when cut where the chain was joined: what
  classification alone allows.
* ``timing``: seconds to segment the longest real group recording.
* ``group``: what the real group recordings are segmented into (no truth).

Usage: ./env.sh python benchmarks/bench_segmentation.py [--output PATH] [--count N]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from typing import Dict, List, Optional

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
sys.path.insert(0, os.path.join(ROOT, 'src'))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from lfd_actions.classify.classifier import KNeighborsDTW  # noqa: E402
from lfd_actions.classify.synthetic import PRIMITIVES, make_dataset, make_demonstration  # noqa: E402
from lfd_actions.dataset import read_dataset, write_dataset  # noqa: E402
from lfd_actions.segment.folds import HOLDS, person_chains, unseen  # noqa: E402
from lfd_actions.segment.group_evaluation import (MISS_KINDS, BoundaryScore, edit_distance,  # noqa: E402
                                                  find_sidecar, line_number, miss_kind,
                                                  read_boundaries, sidecar_path, write_boundaries)
from lfd_actions.segment.options import SegmentationOptions  # noqa: E402
from lfd_actions.segment.segmentation import segment_and_classify  # noqa: E402
from real_folds import (FOLD_FILES, REAL, SELECT_SEED, available, classifier_for, load,  # noqa: E402
                        real_folds, report_cases)
from figures import write_figures  # noqa: E402

DEFAULT_DATASET = os.path.join(ROOT, 'data', 'default_demonstrations.csv')
CANDIDATES = {
    # name: changes to the options; the first is the default, and wins ties.
    'default: repeats where the arm rests, whole grasps, max_stretch 3': {},
    'max_stretch 2 (the default before 2026-12-24)': {'max_stretch': 2.0},
    'max_stretch 1.5': {'max_stretch': 1.5},
    'part_cost per_sample': {'part_cost': 'per_sample'},
    'repeats across pauses only (no stops)': {'stops': False},
}
COMPARISONS = {
    # Measured beside the candidates, never chosen: each gives up a rule of the design.
    'no repeats (neighbours never share a label)': {'allow_repeats': False},
    'a grasp may be cut between opening and closing': {'whole_grasps': False},
    'candidates from pauses and gripper only (no dips, turns, stops)': {'dip_ratio': 0.0,
                                                                        'turn_angle': 3.2,
                                                                        'stops': False},
    'motion only: cut at pauses': {'method': 'motion'},
}
# What the real group recordings are read as (docs/segmentation.md, 2026-12-16); a setting that
# reads one otherwise, the choosing fold's primitives stored, is not chosen.
GROUP_READINGS = ('push|lift', 'push|grasp', 'lift|sweep', 'sweep|push|grasp', 'lift|sweep|push',
                  'grasp|sweep|lift', 'push|grasp|sweep|push', 'sweep|lift|sweep|grasp',
                  'push|grasp|sweep|push', 'lift|grasp|lift|sweep|push')
_group_classifiers: Dict[tuple, KNeighborsDTW] = {}
OTHER_READING, COMPARISON = 10.0, 20.0   # what exact_rate takes off


def rate_and_mark(score: float):
    """A choice's score as its exact rate and why it was not eligible ('' if it was)."""
    if score > -OTHER_READING / 2:
        return score, ''
    if score > -COMPARISON + OTHER_READING / 2:
        return score + OTHER_READING, '  (reads a group recording otherwise)'
    return score + COMPARISON, '  (a comparison, never chosen)'


def score(recordings, options: SegmentationOptions, oracle: bool = False) -> dict:
    """recordings: [(classifier, demo, true boundaries or None, true parts or None)] -> the metrics."""
    exact = right_when_cut = 0
    edits = 0
    boundaries = BoundaryScore()
    known = False
    seconds = []
    failures = []
    misses = {kind: 0 for kind in MISS_KINDS}
    for classifier, demo, truth, parts in recordings:
        started = time.perf_counter()
        result = segment_and_classify(classifier, demo, options)
        seconds.append(time.perf_counter() - started)
        exact += result.labels == demo.labels
        edits += edit_distance(result.labels, demo.labels)
        if truth is not None:
            known = True
            boundaries.add(result.boundaries, truth)
            kind = miss_kind(result.labels, result.boundaries, demo.labels, truth)
            if kind:
                misses[kind] += 1
        if result.labels != demo.labels and len(failures) < 5:
            failures.append(f'{"|".join(demo.labels)} -> {"|".join(result.labels) or "-"}')
        if oracle:
            labels = [classifier.classify(demo.sliced(a, b)).label for a, b in parts]
            right_when_cut += labels == demo.labels
    total = len(recordings)
    row = {
        'total': total,
        'exact': exact / total if total else None,
        'edit_distance': edits / total if total else None,
        'boundary_precision': boundaries.precision if known else None,
        'boundary_recall': boundaries.recall if known else None,
        'boundary_f1': boundaries.f1 if known else None,
        'seconds_mean': float(np.mean(seconds)) if seconds else None,
        'seconds_max': float(np.max(seconds)) if seconds else None,
        'failures': failures,
        'misses': misses if known else None,
    }
    if oracle:
        row['oracle_exact'] = right_when_cut / total if total else None
    return row


def read_chain_file(path: str, boundaries_path: Optional[str]):
    """[(demo, boundaries)] of a dataset of chained recordings and its sidecar."""
    demos = list(read_dataset(path, strict=True))
    sidecar = boundaries_path or find_sidecar(path)
    known = read_boundaries(sidecar) if sidecar else None
    return [(d, known.get(line_number(d), []) if known is not None else None) for d in demos]


def sim_section(arguments, options) -> Dict[str, dict]:
    if arguments.chains:
        if not arguments.train:
            raise SystemExit('--chains needs --train FILE (the stored primitives)')
        train = [d for path in arguments.train for d in read_dataset(path) if d.label]
        classifier = KNeighborsDTW().fit(train)
        recordings = read_chain_file(arguments.chains, arguments.boundaries)
        by_length: Dict[str, list] = {}
        for demo, truth in recordings:
            by_length.setdefault(str(len(demo.labels)), []).append((classifier, demo, truth, None))
        rows = {}
        for n, recordings_n in sorted(by_length.items()):
            rows[f'{n} primitives'] = score(recordings_n, options)
            report('sim (' + os.path.basename(arguments.chains) + ')', f'{n} primitives',
                   rows[f'{n} primitives'])
        return {'input': arguments.chains, 'rows': rows}
    classifier = KNeighborsDTW().fit([d for d in read_dataset(DEFAULT_DATASET) if d.label])
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        for mode, pauses in (('no pause', False), ('pause', True)):
            for n in arguments.lengths:
                path = os.path.join(folder, f'sim_{n}_{mode.replace(" ", "_")}.csv')
                parts = simulate_chains(path, n, count_for(arguments, n), pauses, 5150 + 10 * n + pauses)
                recordings = [(classifier, demo, truth, true_parts) for (demo, truth), true_parts
                              in zip(read_chain_file(path, None), parts)]
                name = f'{mode}, {n} primitives'
                rows[name] = score(recordings, options, oracle=True)
                report('sim (simulator)', name, rows[name])
    return {'input': 'the scripted demonstrator on the simulator, in-process', 'rows': rows}


def simulate_chains(path: str, primitives: int, count: int, pauses: bool, seed: int):
    """Record ``count`` chains on the simulator into ``path`` and its boundaries sidecar.

    Returns each chain's true parts (sample ranges) for the oracle.
    """
    sys.path.insert(0, os.path.join(ROOT, 'test', 'unit'))
    from sim_driver import SimDriver  # the tests' in-process driver of the simulation
    from lfd_actions.arm.demonstrator import make_demonstrations
    from lfd_actions.record.recording import append_boundaries, boundaries_path
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.arm.simulation import MicoSimulation

    rng = np.random.default_rng(seed)
    plan = []
    for _ in range(count):
        sequence: List[str] = []
        for _ in range(primitives):
            choices = [label for label in PRIMITIVES if not sequence or label != sequence[-1]]
            sequence.append(choices[int(rng.integers(len(choices)))])
        plan.append(sequence)
    client = connect()
    try:
        driver = SimDriver(MicoSimulation(client, os.path.join(ROOT, 'urdf', 'mico.urdf')))
        recordings = list(make_demonstrations(driver, driver.recorder, plan, seed, pauses=pauses,
                                              log=lambda message: print('   ', message, flush=True)))
    finally:
        disconnect(client)
    write_dataset(path, [r.demonstration for r in recordings])
    for number, recording in enumerate(recordings, start=1):
        append_boundaries(boundaries_path(path), {'line': number, 'label': recording.demonstration.label,
                                                  'segments': recording.segments})
    return [[(s['start'], s['stop']) for s in r.segments] for r in recordings]


def synthetic_section(arguments, options) -> Dict[str, dict]:
    train = make_dataset(per_label=10, seed=2016)
    classifier = KNeighborsDTW().fit(train)
    rng = np.random.default_rng(4242)
    pool = [make_demonstration(label, rng) for label in PRIMITIVES * 10]
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        for number, (mode, hold) in enumerate(HOLDS.items()):
            for n in arguments.lengths:
                chains = person_chains(pool, count_for(arguments, n), n,
                                       np.random.default_rng(7000 + 10 * n + number), hold)
                path = os.path.join(folder, f'chains_{n}_{mode.replace(" ", "_")}.csv')
                write_dataset(path, [c.demo for c in chains])
                write_boundaries(sidecar_path(path), [c.boundaries for c in chains])
                recordings = [(classifier, demo, truth, c.parts) for (demo, truth), c
                              in zip(read_chain_file(path, None), chains)]
                name = f'{mode}, {n} primitives'
                rows[name] = score(recordings, options, oracle=True)
                report('synthetic stand-ins', name, rows[name])
    return {'input': 'synthetic stand-ins (lfd_actions.classify.synthetic), not the simulator', 'rows': rows}


def count_for(arguments, primitives: int) -> int:
    return arguments.count3 if primitives == 3 else arguments.count


def exact_rate(setting, chosen_on) -> float:
    """What a choice is made by: the share of chains whose labels come out exactly right.

    ``setting`` is (options, eligible). A comparison (not eligible) ranks
    below every candidate, and a candidate that reads a real group recording
    otherwise than ``GROUP_READINGS`` below every one that does not.
    """
    options, eligible = setting
    rate = float(np.mean([segment_and_classify(classifier_for(case), case.chain.demo, options).labels
                          == case.chain.labels for case in chosen_on]))
    if not eligible:
        return rate - COMPARISON
    return rate if group_readings(options, chosen_on) == list(GROUP_READINGS) else rate - OTHER_READING


def group_readings(options: SegmentationOptions, chosen_on) -> List[str]:
    """The real group recordings' label sequences, the choosing fold's primitives stored."""
    fold = {d.source: d for case in chosen_on for d in case.stored}
    key = tuple(sorted(fold))
    if key not in _group_classifiers:
        _group_classifiers[key] = KNeighborsDTW().fit([fold[name] for name in key])
    classifier = _group_classifiers[key]
    return ['|'.join(segment_and_classify(classifier, demo, options).labels)
            for demo in read_dataset(os.path.join(REAL, 'actions_group_test.csv'))]


def real_section(arguments, options) -> dict:
    """Each fold reported with the candidate chosen on the other (``lfd_actions.segment.folds``)."""
    folds = real_folds()
    by_name = {fold.name: fold for fold in folds}
    candidates = {name: (dataclasses.replace(options, **changes), name in CANDIDATES)
                  for name, changes in {**CANDIDATES, **COMPARISONS}.items()}
    result = {}
    for choice in unseen(folds, candidates, exact_rate, arguments.select_count, 3, SELECT_SEED):
        if choice.reported not in arguments.folds:
            continue
        print(f'chosen on fold {choice.chosen_on} ({arguments.select_count} chains of 3 per hold, '
              f'its own primitives stored), to report on fold {choice.reported}:', flush=True)
        for name, value in choice.scores.items():
            rate, mark = rate_and_mark(value)
            print(f'    {100 * rate:5.1f}%  {name}{mark}{"   <- chosen" if name == choice.chosen else ""}')
        chosen = candidates[choice.chosen][0]
        rows = {}
        for hold in HOLDS:
            for n in arguments.lengths:
                made = report_cases(by_name[choice.reported], by_name[choice.chosen_on],
                                    count_for(arguments, n), n, hold)
                recordings = [(classifier_for(c), c.chain.demo, c.chain.boundaries, c.chain.parts)
                              for c in made]
                name = f'{hold}, {n} primitives'
                rows[name] = score(recordings, chosen, oracle=True)
                report(f'real, fold {choice.reported} (chosen on {choice.chosen_on})', name, rows[name])
        result[f'fold {choice.reported}'] = {
            'chosen_on': choice.chosen_on, 'chosen': choice.chosen, 'rows': rows,
            'choice': {name: dict(zip(('exact', 'not_eligible'), rate_and_mark(value)))
                       for name, value in choice.scores.items()}}
    return result


def timing_section(options) -> dict:
    classifier = KNeighborsDTW().fit(load(FOLD_FILES['B']))
    groups = list(read_dataset(os.path.join(REAL, 'actions_group_test.csv')))
    longest = max(groups, key=len)
    segment_and_classify(classifier, longest, options)  # compiled and cached before timing
    seconds = []
    for _ in range(3):
        started = time.perf_counter()
        segment_and_classify(classifier, longest, options)
        seconds.append(time.perf_counter() - started)
    result = {'samples': len(longest), 'stored': len(classifier), 'seconds_median': float(np.median(seconds))}
    print(f'timing: {len(longest)} samples against {len(classifier)} stored: '
          f'{result["seconds_median"]:.2f} s (median of 3)')
    return result


def group_section(options) -> List[dict]:
    classifier = KNeighborsDTW().fit(load(FOLD_FILES['A'] + FOLD_FILES['B'] + ('extra_set',)))
    out = []
    for demo in read_dataset(os.path.join(REAL, 'actions_group_test.csv')):
        result = segment_and_classify(classifier, demo, options)
        out.append({'source': demo.source, 'samples': len(demo), 'labels': result.labels,
                    'segments': [s.as_json() for s in result]})
        print(f'group {demo.source}: {"|".join(result.labels) or result.note}')
    return out


def report(section: str, name: str, row: dict) -> None:
    def percent(value):
        return '   -  ' if value is None else f'{100 * value:5.1f}%'
    oracle = f' oracle {percent(row["oracle_exact"])}' if 'oracle_exact' in row else ''
    misses = row.get('misses') or {}
    missed = ', '.join(f'{kind} {count}' for kind, count in misses.items() if count)
    print(f'{section:32s} {name:24s} n={row["total"]:3d} exact {percent(row["exact"])}{oracle} '
          f'edit {row["edit_distance"]:.2f}  P {percent(row["boundary_precision"])} '
          f'R {percent(row["boundary_recall"])}  {row["seconds_mean"]:.2f} s/rec'
          f'{"  misses: " + missed if missed else ""}', flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures as JSON here')
    parser.add_argument('--count', type=int, default=20, help='chains per configuration (default 20)')
    parser.add_argument('--count3', type=int, default=40,
                        help='chains per configuration of 3 primitives (default 40)')
    parser.add_argument('--lengths', default='2,3,4,5', help='primitives per chain (default 2,3,4,5)')
    parser.add_argument('--chains', help='a dataset of chained recordings to score (e.g. the simulator\'s)')
    parser.add_argument('--boundaries', help='their true boundaries (default CHAINS.boundaries or '
                        'the simulator\'s CHAINS.boundaries.jsonl)')
    parser.add_argument('--train', action='append', default=[], help='stored primitives for --chains')
    parser.add_argument('--folds', default='AB', help='folds of the real chains reported (default AB)')
    parser.add_argument('--select-count', type=int, default=40,
                        help='3-primitive chains per hold a choice is made on (default 40)')
    parser.add_argument('--sections', default='sim,real,timing,group',
                        help='which sections to run (default sim,real,timing,group; '
                             'synthetic too on request)')
    parser.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                        help='a segmentation option, e.g. --set max_stretch=1.5')
    arguments = parser.parse_args(argv)
    arguments.lengths = [int(n) for n in arguments.lengths.split(',')]
    sections = arguments.sections.split(',')
    changes = {}
    for item in arguments.set:
        name, _, value = item.partition('=')
        default = getattr(SegmentationOptions(), name)
        changes[name] = type(default)(value) if not isinstance(default, bool) else value == 'true'
    options = SegmentationOptions(**changes)

    real_needed = {'real', 'timing', 'group'} & set(sections)
    if real_needed and not available():
        print(f'the real demonstrations are not in {REAL}: skipping {sorted(real_needed)}')
        sections = [s for s in sections if s not in real_needed]

    results = {'options': dataclasses.asdict(options), 'date': time.strftime('%Y-%m-%d')}
    if 'sim' in sections:
        results['sim'] = sim_section(arguments, options)
    if 'synthetic' in sections:
        results['synthetic'] = synthetic_section(arguments, options)
    if 'real' in sections:
        results['real'] = real_section(arguments, options)
    if 'timing' in sections:
        results['timing'] = timing_section(options)
    if 'group' in sections:
        results['group'] = group_section(options)
    write_figures(arguments.output, results, indent=1, sort_keys=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
