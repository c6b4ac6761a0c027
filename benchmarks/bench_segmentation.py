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
* ``real``: chains of real demonstrations (``lfd_actions.segment.chaining``), 2 to 5
  primitives, without pauses (each primitive's own rest trimmed, a 0.2 s
  transition between them) and with pauses (as recorded, plus 1 to 2 s of
  rest), classifier trained on other files than the ones chained: fold A
  chains test_set_3 and trains on every other labelled file; fold B chains
  test_set_1 + test_set_2 and trains on test_set_3 + demo_set (extra_set
  copies grasps of test_set_1 and is left out). ``oracle`` is the exact rate
  when cut where the chain was joined: what classification alone allows.
* ``variants``: the same, fold A, 3 primitives, for other settings (why the
  defaults are what they are).
* ``timing``: seconds to segment the longest real group recording.
* ``group``: what the real group recordings are segmented into (no truth).

Usage: ./env.sh python benchmarks/bench_segmentation.py [--output PATH] [--count N]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import tempfile
import time
from typing import Dict, List, Optional, Sequence

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
sys.path.insert(0, os.path.join(ROOT, 'src'))

from lfd_actions.classify.classifier import KNeighborsDTW  # noqa: E402
from lfd_actions.classify.synthetic import PRIMITIVES, make_dataset, make_demonstration  # noqa: E402
from lfd_actions.dataset import Demonstration, read_dataset, write_dataset  # noqa: E402
from lfd_actions.segment.chaining import random_chains  # noqa: E402
from lfd_actions.segment.group_evaluation import (BoundaryScore, edit_distance, line_number,  # noqa: E402
                                                  find_sidecar, read_boundaries, sidecar_path,
                                                  write_boundaries)
from lfd_actions.segment.options import SegmentationOptions  # noqa: E402
from lfd_actions.segment.segmentation import segment_and_classify  # noqa: E402

DEFAULT_DATASET = os.path.join(ROOT, 'data', 'default_demonstrations.csv')
REAL = os.path.normpath(os.environ.get('LFD_REAL_DATA', os.path.join(ROOT, '..', 'shared', 'data', 'real')))
FOLDS = {
    'A': (['test_set_3'], ['test_set_1', 'test_set_2', 'demo_set', 'extra_set']),
    'B': (['test_set_1', 'test_set_2'], ['test_set_3', 'demo_set']),
}
MODES = {
    # name: (pause range in seconds, trim each primitive's own rest)
    'no pause': ((0.0, 0.0), True),
    'pause': ((1.0, 2.0), False),
}
VARIANTS = {
    'default (joint search)': {},
    'motion only: cut at pauses': {'method': 'motion'},
    'joint, candidates from pauses and gripper only': {'dip_ratio': 0.0, 'turn_angle': 3.2},
    'joint, every sample searched (search_stride 1)': {'search_stride': 1},
    'joint, slope-constrained search DTW': {'slope_constraint': True},
    'joint, segment_penalty 20': {'segment_penalty': 20.0},
    'joint, max_stretch 1.5': {'max_stretch': 1.5},
    'joint, max_stretch 3': {'max_stretch': 3.0},
    'joint, repeats allowed across pauses': {'allow_repeats': True},
    'joint, part_cost per_sample': {'part_cost': 'per_sample'},
}


def load(names: Sequence[str]) -> List[Demonstration]:
    demos = []
    for name in names:
        demos.extend(d for d in read_dataset(os.path.join(REAL, name + '.csv')) if d.label)
    return demos


def score(classifier, recordings, options: SegmentationOptions, oracle_parts=None) -> dict:
    """recordings: [(demo, true boundaries or None)] -> the metrics."""
    exact = oracle = 0
    edits = 0
    boundaries = BoundaryScore()
    known = False
    seconds = []
    failures = []
    for index, (demo, truth) in enumerate(recordings):
        started = time.perf_counter()
        result = segment_and_classify(classifier, demo, options)
        seconds.append(time.perf_counter() - started)
        exact += result.labels == demo.labels
        edits += edit_distance(result.labels, demo.labels)
        if truth is not None:
            known = True
            boundaries.add(result.boundaries, truth)
        if result.labels != demo.labels and len(failures) < 5:
            failures.append(f'{"|".join(demo.labels)} -> {"|".join(result.labels) or "-"}')
        if oracle_parts is not None:
            labels = [classifier.classify(demo.sliced(a, b)).label for a, b in oracle_parts[index]]
            oracle += labels == demo.labels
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
    }
    if oracle_parts is not None:
        row['oracle_exact'] = oracle / total if total else None
    return row


def chains_for(pool, primitives: int, mode: str, count: int, seed: int):
    pause, trim = MODES[mode]
    rng = np.random.default_rng(seed)
    return random_chains(pool, count, primitives, rng, pause=pause, trim=trim)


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
            by_length.setdefault(str(len(demo.labels)), []).append((demo, truth))
        rows = {}
        for n, recordings_n in sorted(by_length.items()):
            rows[f'{n} primitives'] = score(classifier, recordings_n, options)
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
                recordings = read_chain_file(path, None)
                name = f'{mode}, {n} primitives'
                rows[name] = score(classifier, recordings, options, parts)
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
        for mode in MODES:
            for n in arguments.lengths:
                chains = chains_for(pool, n, mode, count_for(arguments, n), 7000 + 10 * n + len(mode))
                path = os.path.join(folder, f'chains_{n}_{mode.replace(" ", "_")}.csv')
                write_dataset(path, [c.demo for c in chains])
                write_boundaries(sidecar_path(path), [c.boundaries for c in chains])
                recordings = read_chain_file(path, None)
                name = f'{mode}, {n} primitives'
                rows[name] = score(classifier, recordings, options, [c.parts for c in chains])
                report('synthetic stand-ins', name, rows[name])
    return {'input': 'synthetic stand-ins (lfd_actions.classify.synthetic), not the simulator', 'rows': rows}


def count_for(arguments, primitives: int) -> int:
    return arguments.count3 if primitives == 3 else arguments.count


def real_section(arguments, options) -> Dict[str, dict]:
    rows = {}
    for fold, (chained, trained) in FOLDS.items():
        if fold not in arguments.folds:
            continue
        classifier = KNeighborsDTW().fit(load(trained))
        pool = load(chained)
        for mode in MODES:
            for n in arguments.lengths:
                chains = chains_for(pool, n, mode, count_for(arguments, n), 2016 + 10 * n + len(mode))
                recordings = [(c.demo, c.boundaries) for c in chains]
                name = f'fold {fold}, {mode}, {n} primitives'
                rows[name] = score(classifier, recordings, options, [c.parts for c in chains])
                report('real chains', name, rows[name])
    return rows


def variants_section(arguments, options) -> Dict[str, dict]:
    chained, trained = FOLDS['A']
    classifier = KNeighborsDTW().fit(load(trained))
    pool = load(chained)
    rows = {}
    for mode in MODES:
        chains = chains_for(pool, 3, mode, arguments.count, 2016 + 30 + len(mode))
        recordings = [(c.demo, c.boundaries) for c in chains]
        for name, changes in VARIANTS.items():
            key = f'{name}; {mode}'
            rows[key] = score(classifier, recordings, dataclasses.replace(options, **changes))
            report('variants (fold A, 3 primitives)', key, rows[key])
    return rows


def timing_section(options) -> dict:
    classifier = KNeighborsDTW().fit(load(FOLDS['A'][1]))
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
    classifier = KNeighborsDTW().fit(load(FOLDS['A'][0] + FOLDS['A'][1]))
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
    print(f'{section:32s} {name:52s} n={row["total"]:3d} exact {percent(row["exact"])}{oracle} '
          f'edit {row["edit_distance"]:.2f}  P {percent(row["boundary_precision"])} '
          f'R {percent(row["boundary_recall"])}  {row["seconds_mean"]:.2f} s/rec', flush=True)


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
    parser.add_argument('--folds', default='AB', help='folds of the real chains (default AB)')
    parser.add_argument('--sections', default='sim,real,variants,timing,group',
                        help='which sections to run (default sim,real,variants,timing,group; '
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

    real_needed = {'real', 'variants', 'timing', 'group'} & set(sections)
    if real_needed and not os.path.isfile(os.path.join(REAL, 'test_set_3.csv')):
        print(f'the real demonstrations are not in {REAL}: skipping {sorted(real_needed)}')
        sections = [s for s in sections if s not in real_needed]

    results = {'options': dataclasses.asdict(options), 'date': time.strftime('%Y-%m-%d')}
    if 'sim' in sections:
        results['sim'] = sim_section(arguments, options)
    if 'synthetic' in sections:
        results['synthetic'] = synthetic_section(arguments, options)
    if 'real' in sections:
        results['real'] = real_section(arguments, options)
    if 'variants' in sections:
        results['variants'] = variants_section(arguments, options)
    if 'timing' in sections:
        results['timing'] = timing_section(options)
    if 'group' in sections:
        results['group'] = group_section(options)
    if arguments.output:
        with open(arguments.output, 'w') as handle:
            json.dump(results, handle, indent=1, sort_keys=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
