#!/usr/bin/env python3
"""Teaching with one or two demonstrations: few-shot curves on the real recordings.

Each visible labelled file is the test set in turn; the pool is every other
labelled file (the pool's copies of test demonstrations left out: extra_set
repeats grasps of test_set_1). Each draw trains on N demonstrations per
label of the pool (``lfd_actions.classify.few_shot``, as ``classify_action
--few-shot N -t TEST`` does), seeded, the same draws for every method.

Sections (``--sections``, each printed and written to ``--output`` as JSON):

* ``curves``: N = 1, 2, 3, 5: mean / worst / best accuracy per test file for
  the defaults, the previous defaults (joints features, k = 3, no mirror),
  the 2016 tool's representation (absolute joints features, k = 3), and
  aeon's 1-NN under DTW on the same draws (in .venv-bench, on the travel and
  the joints features); and the full-data tasks (A: train test_set_1 +
  demo_set, test test_set_3; B: every other file, test test_set_3; L:
  leave-one-out over all 103).
* ``ablations``: the defaults with one choice undone each
  (``fewshot_variants.VARIANTS``), N = 1 and 2, by brute-force DTW.
* ``invariances``: task A with the test demonstrations slower, faster,
  elsewhere about the base, with the hand turned, mirrored, or with the hand
  open (``fewshot_variants.TRANSFORMS``).
* ``pairs``: sweeps taught as two labels by their side (sweep_left,
  sweep_right): few-shot with mirror auto, on and off.

Usage: ./env.sh python benchmarks/bench_fewshot.py [--output PATH] [--draws 20] [--sections ...]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from fewshot_variants import TRANSFORMS, VARIANTS, ROOT  # noqa: E402

from lfd_actions.classify.classifier import KNeighborsDTW, automatic_k, content_key  # noqa: E402
from lfd_actions.classify.distance import DistanceWeights  # noqa: E402
from lfd_actions.classify.dtw import dtw_kernel  # noqa: E402
from lfd_actions.classify.evaluation import evaluate  # noqa: E402
from lfd_actions.classify.features import FeatureOptions, clean_samples, features_from_samples  # noqa: E402
from lfd_actions.classify.few_shot import draw_training, few_shot  # noqa: E402
from lfd_actions.classify.voting import Neighbour, vote  # noqa: E402
from lfd_actions.dataset import Demonstration, read_dataset  # noqa: E402
from figures import write_figures  # noqa: E402

REAL = os.path.normpath(os.environ.get('LFD_REAL_DATA', os.path.join(ROOT, '..', 'shared', 'data', 'real')))
FILES = ['test_set_1', 'test_set_2', 'test_set_3', 'demo_set', 'extra_set']
NS = (1, 2, 3, 5)
PEER_PYTHON = os.path.join(ROOT, '.venv-bench', 'bin', 'python')
METHODS = {
    'defaults': lambda: KNeighborsDTW(),
    'previous defaults (joints, k=3)': lambda: KNeighborsDTW(k=3, features=FeatureOptions(representation='joints')),
    "2016 tool's (absolute, k=3)": lambda: KNeighborsDTW(k=3, features=FeatureOptions(relative_to_start=False)),
}


def load():
    return {name: [d for d in read_dataset(os.path.join(REAL, name + '.csv')) if d.label] for name in FILES}


def folds(data):
    """test file -> (pool, tests), the pool without copies of the tests."""
    out = {}
    for name in FILES:
        keys = {content_key(d) for d in data[name]}
        pool = [d for other in FILES if other != name for d in data[other] if content_key(d) not in keys]
        out[name] = (pool, data[name])
    return out


def summary(accuracies):
    return {'mean': float(np.mean(accuracies)), 'worst': float(np.min(accuracies)),
            'best': float(np.max(accuracies)), 'draws': len(accuracies)}


def curves(data, draws, seed, peers=True):
    result = {'methods': {}, 'full': {}}
    parts = folds(data)
    for method, make in METHODS.items():
        table = result['methods'][method] = {}
        for n in NS:
            for name, (pool, tests) in parts.items():
                found = few_shot(make, pool, n, draws, seed, tests)
                table[f'{name} N={n}'] = summary(found.accuracies)
        result['full'][method] = full_tasks(data, make)
    if peers:
        result['methods'].update(aeon(parts, draws, seed))
    return result


def full_tasks(data, make):
    def fit(*names):
        return make().fit([d for name in names for d in data[name]])
    task_a = evaluate(fit('test_set_1', 'demo_set'), data['test_set_3']).accuracy
    task_b = evaluate(fit('test_set_1', 'test_set_2', 'demo_set', 'extra_set'), data['test_set_3']).accuracy
    everything = [d for name in FILES for d in data[name]]
    loo = evaluate(make().fit(everything), everything, leave_one_out=True, jobs=2).accuracy
    return {'A': task_a, 'B': task_b, 'L': loo}


def aeon(parts, draws, seed):
    if not os.path.exists(PEER_PYTHON):
        return {'aeon': {'error': f'no peer venv at {PEER_PYTHON}: make .build/bench-venv'}}
    out = {}
    for representation in ('travel', 'joints'):
        options = FeatureOptions(representation=representation)
        everything = [d for pool, tests in parts.values() for d in pool + tests]
        index = {id(d): i for i, d in enumerate(everything)}
        arrays = {f'series_{i}': features_from_samples(d.samples, options) for i, d in enumerate(everything)}
        arrays['labels'] = np.array([d.label for d in everything])
        tasks = []
        for n in NS:
            for name, (pool, tests) in parts.items():
                task = f'{name} N={n}'
                tasks.append(task)
                arrays[f'{task}_test'] = np.array([index[id(d)] for d in tests])
                for k, training in enumerate(draw_training(pool, n, draws, seed)):
                    arrays[f'{task}_train_{k}'] = np.array([index[id(pool[i])] for i in training])
        arrays['tasks'] = np.array(tasks)
        with tempfile.TemporaryDirectory() as folder:
            archive = os.path.join(folder, 'fewshot.npz')
            np.savez(archive, **arrays)
            done = subprocess.run([PEER_PYTHON, os.path.join(HERE, 'peer_fewshot.py'), archive],
                                  capture_output=True, text=True)
        if done.returncode:
            out[f'aeon 1-NN DTW ({representation})'] = {'error': done.stderr[-500:]}
            continue
        found = json.loads(done.stdout)
        version = found.pop('aeon')
        out[f'aeon {version} 1-NN DTW ({representation} features)'] = {
            task: summary(accuracies) for task, accuracies in found.items()}
    return out


def matrix(demos, featurise, reflect):
    """Pairwise distances under brute-force DTW, each the nearer of as is and reflected."""
    features = [np.ascontiguousarray(featurise(clean_samples(d.samples))) for d in demos]
    reflected = [np.ascontiguousarray(reflect(f)) for f in features] if reflect else None
    weights = DistanceWeights().as_array()
    n = len(features)
    distances = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            length = len(features[i]) + len(features[j])
            distances[i, j] = distances[j, i] = dtw_kernel(features[i], features[j], weights, -1,
                                                           np.inf) / length
    if reflected is not None:  # reflecting i is reflecting j: one of the two suffices
        for i in range(n):
            for j in range(i + 1, n):
                length = len(features[i]) + len(features[j])
                d = dtw_kernel(reflected[i], features[j], weights, -1, np.inf) / length
                distances[i, j] = distances[j, i] = min(distances[i, j], d)
    return distances


def ablations(data, draws, seed):
    everything = [d for name in FILES for d in data[name]]
    position = {id(d): i for i, d in enumerate(everything)}
    parts = folds(data)
    out = {}
    for name, (featurise, reflect, k) in VARIANTS.items():
        distances = matrix(everything, featurise, reflect)

        def name_of(query, training):
            counts = {}
            for j in training:
                counts[everything[j].label] = counts.get(everything[j].label, 0) + 1
            kk = k or automatic_k(list(counts.values()))
            order = sorted(training, key=lambda j: (distances[query, j], j))[:kk]
            return vote([Neighbour(j, everything[j].label, distances[query, j]) for j in order]).label

        row = out[name] = {}
        for n in (1, 2):
            for test_name, (pool, tests) in parts.items():
                accuracies = []
                for training in draw_training(pool, n, draws, seed):
                    stored = [position[id(pool[i])] for i in training]
                    accuracies.append(np.mean([name_of(position[id(t)], stored) == t.label for t in tests]))
                row[f'{test_name} N={n}'] = summary(accuracies)
        row['L'] = float(np.mean([name_of(i, [j for j in range(len(everything))
                                              if content_key(everything[j]) != content_key(everything[i])])
                                  == everything[i].label for i in range(len(everything))]))
    return out


def invariances(data):
    training = data['test_set_1'] + data['demo_set']
    out = {}
    for method, make in METHODS.items():
        classifier = make().fit(training)
        out[method] = {name: evaluate(classifier, [change(d) for d in data['test_set_3']]).accuracy
                       for name, change in TRANSFORMS.items()}
    return out


def pairs(data, draws, seed):
    def by_side(demo):
        if demo.label != 'sweep':
            return demo
        travel = features_from_samples(demo.samples)[-1, 17]
        return Demonstration(demo.samples, 'sweep_left' if travel > 0 else 'sweep_right', demo.source)
    sided = {name: [by_side(d) for d in demos] for name, demos in data.items()}
    parts = folds(sided)
    out = {}
    for mirror in ('auto', 'on', 'off'):
        for n in (1, 2):
            accuracies, sweeps = [], []
            for name, (pool, tests) in parts.items():
                if not any(t.label.startswith('sweep') for t in tests):
                    continue
                found = few_shot(lambda: KNeighborsDTW(mirror=mirror), pool, n, draws, seed, tests)
                accuracies += found.accuracies
                sweeps += [np.mean([o.result.label == o.truth for o in e.outcomes if o.truth.startswith('sweep')])
                           for e in found.evaluations]
            out[f'mirror {mirror} N={n}'] = {'all': summary(accuracies), 'sweeps': summary(sweeps)}
    return out


def cell(figures):
    if 'error' in figures:
        return 'n/a'
    return f'{100 * figures["mean"]:.1f} / {100 * figures["worst"]:.0f}'


def print_tables(figures):
    if 'curves' in figures:
        methods = figures['curves']['methods']
        for n in NS:
            print(f'\nN = {n} per label: mean / worst draw accuracy (%), test file by test file')
            print('method'.ljust(44) + ''.join(name.rjust(14) for name in FILES))
            for method, table in methods.items():
                print(method[:43].ljust(44) + ''.join(cell(table.get(f'{name} N={n}', {'error': 1})).rjust(14)
                                                     for name in FILES))
        print('\nfull data: A / B / leave-one-out')
        for method, full in figures['curves']['full'].items():
            print(method.ljust(44) + ' / '.join(f'{100 * full[t]:.1f}' for t in 'ABL'))
    if 'ablations' in figures:
        print('\nablations: lowest mean / lowest worst over the five test files, N = 1 and 2; leave-one-out')
        for name, row in figures['ablations'].items():
            worst = [(min(row[f'{f} N={n}']['mean'] for f in FILES), min(row[f'{f} N={n}']['worst'] for f in FILES))
                     for n in (1, 2)]
            print(name[:50].ljust(52) + '   '.join(f'N={n}: {100 * m:5.1f} / {100 * w:5.1f}'
                                                   for n, (m, w) in zip((1, 2), worst))
                  + f'   L {100 * row["L"]:.1f}')
    if 'invariances' in figures:
        print('\ntask A (50 test demonstrations) transformed: accuracy (%)')
        first = next(iter(figures['invariances'].values()))
        print('method'.ljust(34) + ''.join(name[:12].rjust(14) for name in first))
        for method, row in figures['invariances'].items():
            print(method[:33].ljust(34) + ''.join(f'{100 * a:.1f}'.rjust(14) for a in row.values()))
    if 'pairs' in figures:
        print('\nsweeps taught as two labels (sweep_left, sweep_right): mean / worst (%)')
        for name, row in figures['pairs'].items():
            print(name.ljust(20) + f'all {cell(row["all"])}   sweeps {cell(row["sweeps"])}')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures here as JSON')
    parser.add_argument('--draws', type=int, default=20)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--sections', default='curves,ablations,invariances,pairs')
    parser.add_argument('--no-peers', action='store_true', help='leave aeon out')
    arguments = parser.parse_args(argv)
    if not os.path.isdir(REAL):
        print(f'bench_fewshot: no real data at {REAL}; nothing measured')
        return 0
    data = load()
    figures = {'date': time.strftime('%Y-%m-%d'), 'draws': arguments.draws, 'seed': arguments.seed}
    sections = arguments.sections.split(',')
    started = time.perf_counter()
    if 'curves' in sections:
        figures['curves'] = curves(data, arguments.draws, arguments.seed, not arguments.no_peers)
    if 'ablations' in sections:
        figures['ablations'] = ablations(data, arguments.draws, arguments.seed)
    if 'invariances' in sections:
        figures['invariances'] = invariances(data)
    if 'pairs' in sections:
        figures['pairs'] = pairs(data, arguments.draws, arguments.seed)
    figures['seconds'] = time.perf_counter() - started
    print_tables(figures)
    write_figures(arguments.output, figures, indent=1, sort_keys=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
