#!/usr/bin/env python3
"""How fast the k-NN classifier is, beside aeon's and tslearn's.

Three parts, run one after another in one run (so that ratios hold on a
shared machine), printed as tables and written as JSON (``--output``):

1. The real-data task: classify test_set_3 + test_set_2 (55) against
   test_set_1 + demo_set (43) with our pruned search, our brute force (both
   with the defaults: k = 3, travel features, mirrored comparison), our
   pruned search without the mirror, and aeon's and tslearn's
   KNeighborsTimeSeriesClassifier (k = 3, DTW) on the same demonstrations as
   23-channel series (our features, as they are and standardised): accuracy,
   wall time, ratios. Ours is timed end to end (features of each query
   included); the peers' ``predict`` on ready arrays. The peers run in
   their own venv (.venv-bench, ``make bench`` sets it up). Times are the
   best of ``--repeats``, by the wall clock and by the CPU time of the
   process (the peers' own process for theirs; "x pruned" is each against
   our pruned search by the same clock): on a machine other work shares,
   CPU time moves far less than the wall clock.
2. Scale: reference sets of N = 100, 300, 1000, 3000 demonstrations made
   from the real ones (time-warped, resampled to 150..250 samples,
   perturbed; seeded), 50 queries each (copies of other real ones), each N
   in a fresh process: median and 95th percentile per query, the share of
   pairs never aligned, peak memory (the process's maximum resident set).
   Then N = 300 with every demonstration resampled to 100, 300 and 1000
   samples. Brute force on a few queries checks the answers are identical.
3. Cold start: ``rosrun lfd_actions classify_action`` on the small real task
   in a fresh process, with an empty numba cache and then with it filled.

Needs the real demonstrations (../shared/data/real or LFD_REAL_DATA).
Usage: ./env.sh python benchmarks/bench_classifier.py [--output results.json]
       [--quick] [--skip-peers] [--skip-cold]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, '..'))
if not os.environ.get('LFD_ACTIONS_ROOT'):
    sys.path.insert(0, os.path.join(ROOT, 'src'))

from lfd_actions.classify.classifier import KNeighborsDTW, warm_up  # noqa: E402
from lfd_actions.dataset import Demonstration, read_dataset  # noqa: E402
from figures import write_figures  # noqa: E402

REAL_DATA = os.environ.get('LFD_REAL_DATA', os.path.join(ROOT, '..', 'shared', 'data', 'real'))
TRAIN = ('test_set_1.csv', 'demo_set.csv')
TEST = ('test_set_3.csv', 'test_set_2.csv')
LABELLED = ('test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv',
            'extra_set.csv')
PEER_PYTHON = os.environ.get('LFD_BENCH_PEERS', os.path.join(ROOT, '.venv-bench', 'bin', 'python'))


def load(names):
    demos = []
    for name in names:
        demos.extend(d for d in read_dataset(os.path.join(REAL_DATA, name)) if d.label)
    return demos


def best_time(run, repeats):
    """(wall seconds, CPU seconds of this process, result): the best of ``repeats`` runs."""
    best = float('inf')
    best_cpu = float('inf')
    result = None
    for _ in range(repeats):
        started, started_cpu = time.perf_counter(), time.process_time()
        result = run()
        best = min(best, time.perf_counter() - started)
        best_cpu = min(best_cpu, time.process_time() - started_cpu)
    return best, best_cpu, result


# --- 1. the real-data task -------------------------------------------------------

def real_task(repeats: int, peers: bool) -> dict:
    train, tests = load(TRAIN), load(TEST)
    truth = [d.label for d in tests]
    figures = {'train': len(train), 'test': len(tests), 'k': 3, 'repeats': repeats}
    ours = {}
    # The mirrored comparison (the default, 'auto') searches the query and its
    # reflection; 'mirror off' shows what that costs.
    for name, searching, jobs, mirror in (('pruned', 'pruned', 1, 'auto'), ('brute', 'brute', 1, 'auto'),
                                          ('pruned, 2 jobs', 'pruned', 2, 'auto'),
                                          ('pruned, mirror off', 'pruned', 1, 'off')):
        classifier = KNeighborsDTW(k=3, search=searching, mirror=mirror).fit(train)
        classifier.predict(tests[:2])  # loads the kernels
        seconds, cpu, predicted = best_time(lambda: classifier.predict(tests, jobs=jobs), repeats)
        ours[name] = {'seconds': seconds, 'cpu_seconds': cpu,
                      'accuracy': float(np.mean([p == t for p, t in zip(predicted, truth)])),
                      'labels': predicted}
    same = ours['pruned']['labels'] == ours['brute']['labels'] == ours['pruned, 2 jobs']['labels']
    for entry in ours.values():
        entry.pop('labels')
    figures['ours'] = ours
    figures['pruned_equals_brute'] = same
    if peers:
        figures['peers'] = run_peers(train, tests, repeats)
    return figures


def run_peers(train, tests, repeats):
    if not os.path.exists(PEER_PYTHON):
        return {'error': f'no peer venv at {PEER_PYTHON}: run make bench (or make .build/bench-venv)'}
    features = KNeighborsDTW()
    arrays = {}
    for part, demos in (('train', train), ('test', tests)):
        for i, demo in enumerate(demos):
            arrays[f'{part}_{i}'] = features.prepare(demo).features
        arrays[part + '_labels'] = np.array([d.label for d in demos])
    with tempfile.TemporaryDirectory() as folder:
        archive = os.path.join(folder, 'series.npz')
        np.savez(archive, **arrays)
        done = subprocess.run([PEER_PYTHON, os.path.join(HERE, 'peer_knn.py'), archive,
                               '--repeats', str(repeats)], capture_output=True, text=True)
    if done.returncode != 0:
        return {'error': done.stderr.strip().splitlines()[-1] if done.stderr else 'failed'}
    return json.loads(done.stdout)


# --- 2. scale ---------------------------------------------------------------------

def warped_copy(demo: Demonstration, rng, length: int, label=None) -> Demonstration:
    """A time-warped copy of a demonstration resampled to ``length`` samples, perturbed."""
    samples = demo.samples
    if samples.shape[0] > 2 and samples[1, 0] - samples[0, 0] > 1.0:
        samples = samples[1:]  # the stale first sample: not worth copying
    n = samples.shape[0]
    # A smooth monotone warp of [0, 1]: identity plus a small sine, then resample.
    u = np.linspace(0.0, 1.0, length)
    amplitude = rng.uniform(-0.08, 0.08)
    warped = np.clip(u + amplitude * np.sin(np.pi * u) * np.sin(np.pi * rng.uniform(1, 3) * u),
                     0.0, 1.0)
    warped = np.maximum.accumulate(warped) * (n - 1)
    copy = np.empty((length, samples.shape[1]))
    for column in range(samples.shape[1]):
        copy[:, column] = np.interp(warped, np.arange(n), samples[:, column])
    copy[:, 0] = samples[0, 0] + np.arange(length) / 40.0
    joints = slice(1, 25, 3)
    copy[:, joints] += rng.normal(0.0, 0.01, size=(length, 8))              # rad
    copy[:, 2:25:3] += rng.normal(0.0, 0.02, size=(length, 8))              # rad/s
    # The tool: elsewhere by a few cm, a smooth detour of a few mm, and jitter
    # of the real recordings' size (their median second difference is 0.3 mm
    # a sample). Jitter of 2 mm a sample, as before the travel features, made
    # the tool's velocity (the travel per 10 s) mostly noise: every pair about
    # equally far, and next to nothing pruned.
    copy[:, 25:28] += (rng.normal(0.0, 0.0003, size=(length, 3)) + rng.normal(0.0, 0.05, 3)
                       + np.outer(np.sin(np.pi * u), rng.normal(0.0, 0.005, 3)))
    quaternions = copy[:, 28:32]
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    return Demonstration(copy, label or demo.label, f'{demo.source}~warped')


def scale_worker(n_stored: int, length, queries: int, seed: int, brute_queries: int) -> dict:
    """One reference set in this process: timings, pruning, peak memory."""
    rng = np.random.default_rng(seed)
    base = load(LABELLED)
    order = rng.permutation(len(base))
    query_base = [base[i] for i in order[:queries]]
    store_base = [base[i] for i in order[queries:]] or base

    def size():
        return int(length) if length else int(rng.integers(150, 251))

    stored = [warped_copy(store_base[i % len(store_base)], rng, size()) for i in range(n_stored)]
    tests = [warped_copy(demo, rng, size()) for demo in query_base]
    classifier = KNeighborsDTW(k=3)
    started = time.perf_counter()
    classifier.fit(stored)
    fit_seconds = time.perf_counter() - started
    del stored
    prepared = [classifier.prepare(demo) for demo in tests]
    classifier.kneighbors(prepared[0])
    per_query = []
    per_query_cpu = []
    counters = {}
    found = []
    for query in prepared:
        started, started_cpu = time.perf_counter(), time.thread_time()
        found.append(classifier.kneighbors(query))
        per_query.append(time.perf_counter() - started)
        per_query_cpu.append(time.thread_time() - started_cpu)
        for key, value in classifier.last_counters_.items():
            counters[key] = counters.get(key, 0) + value
    result = {
        'n': n_stored, 'length': length or '150..250', 'queries': len(prepared),
        'mean_length': float(np.mean([len(p) for p in classifier.stored_])),
        'median_ms': 1e3 * float(np.median(per_query)),
        'p95_ms': 1e3 * float(np.percentile(per_query, 95)),
        'cpu_median_ms': 1e3 * float(np.median(per_query_cpu)),
        'cpu_p95_ms': 1e3 * float(np.percentile(per_query_cpu, 95)),
        'pairs': counters['candidates'],
        'pairs_never_aligned': (counters['candidates'] - counters['aligned']
                                - counters['abandoned']) / counters['candidates'],
        'pairs_aligned_to_the_end': counters['aligned'] / counters['candidates'],
        'counters': counters,
        'fit_seconds': fit_seconds,
        'peak_rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }
    if brute_queries:
        brute = KNeighborsDTW(k=3, search='brute')
        brute.stored_ = list(classifier.stored_)
        brute_times = []
        same = True
        for query, expected in zip(prepared[:brute_queries], found):
            started = time.perf_counter()
            same &= brute.kneighbors(query) == expected
            brute_times.append(time.perf_counter() - started)
        result['brute_median_ms'] = 1e3 * float(np.median(brute_times))
        result['brute_queries'] = len(brute_times)
        result['pruned_equals_brute'] = bool(same)
    return result


def scale(quick: bool) -> dict:
    sizes = (100, 300, 1000) if quick else (100, 300, 1000, 3000)
    lengths = (100, 300) if quick else (100, 300, 1000)
    runs = {'sizes': [], 'lengths': []}
    for n_stored in sizes:
        runs['sizes'].append(in_subprocess(n_stored, None, 50, brute_queries=3 if n_stored <= 300 else 0))
    for length in lengths:
        runs['lengths'].append(in_subprocess(300, length, 50 if length < 1000 else 20,
                                             brute_queries=0))
    return runs


def in_subprocess(n_stored, length, queries, brute_queries):
    command = [sys.executable, os.path.abspath(__file__), '--scale-worker', str(n_stored),
               '--length', str(length or 0), '--queries', str(queries),
               '--brute-queries', str(brute_queries)]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        return {'n': n_stored, 'length': length, 'error': done.stderr.strip()[-500:]}
    return json.loads(done.stdout.strip().splitlines()[-1])


# --- 3. cold start ----------------------------------------------------------------

def cold_start() -> dict:
    rosrun = shutil.which('rosrun')
    if not rosrun:
        return {'error': 'rosrun not found: run through ./env.sh'}
    command = [rosrun, 'lfd_actions', 'classify_action',
               '-d', os.path.join(REAL_DATA, 'test_set_1.csv'),
               '-d', os.path.join(REAL_DATA, 'demo_set.csv'),
               '-t', os.path.join(REAL_DATA, 'test_set_3.csv'), '--json']
    figures = {'command': ' '.join(['classify_action'] + command[3:])}
    with tempfile.TemporaryDirectory() as cache:
        environment = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for state in ('cold', 'warm'):
            started = time.perf_counter()
            done = subprocess.run(command, capture_output=True, text=True, env=environment)
            figures[state + '_seconds'] = time.perf_counter() - started
            if done.returncode != 0:
                figures[state + '_error'] = done.stderr.strip()[-300:]
            else:
                figures[state + '_accuracy'] = json.loads(done.stdout)['accuracy']
    started = time.perf_counter()
    warm_up()
    figures['warm_up_seconds_in_this_process'] = time.perf_counter() - started
    return figures


# --- output -----------------------------------------------------------------------

def print_tables(figures: dict) -> None:
    real = figures.get('real')
    if real:
        print(f"Real task: train {real['train']} (test_set_1 + demo_set), classify {real['test']} "
              f"(test_set_3 + test_set_2), k = 3, best of {real['repeats']}")
        rows = [(name, entry) for name, entry in real['ours'].items()]
        peers = real.get('peers', {})
        for library in ('aeon', 'tslearn'):
            for scaling, entry in peers.get(library, {}).get('scalings', {}).items():
                rows.append((f'{library} {peers[library]["version"]} ({scaling})', entry))
        reference = real['ours']['pruned']
        print(f"{'classifier':<34}{'accuracy':>9}{'seconds':>10}{'ms/query':>10}{'x pruned':>10}"
              f"{'CPU s':>9}{'x pruned':>10}")
        for name, entry in rows:
            print(f"{name:<34}{100 * entry['accuracy']:>8.1f}%{entry['seconds']:>10.3f}"
                  f"{1e3 * entry['seconds'] / real['test']:>10.2f}"
                  f"{entry['seconds'] / reference['seconds']:>10.1f}{entry['cpu_seconds']:>9.3f}"
                  f"{entry['cpu_seconds'] / reference['cpu_seconds']:>10.1f}")
        print(f"pruned search returns the brute force's labels: {real['pruned_equals_brute']}")
        if 'error' in peers:
            print('peers:', peers['error'])
        print()
    scaled = figures.get('scale')
    if scaled:
        print('Scale: 50 queries (20 at length 1000) against N warped copies of real demonstrations')
        print(f"{'N':>6}{'length':>10}{'median ms':>11}{'p95 ms':>9}{'CPU median':>12}"
              f"{'never aligned':>15}{'aligned':>9}{'peak MB':>9}{'brute ms':>10}")
        for run in scaled['sizes'] + scaled['lengths']:
            if 'error' in run:
                print(f"{run['n']:>6}{str(run['length']):>10}  failed: {run['error'][-120:]}")
                continue
            brute = f"{run['brute_median_ms']:.1f}" if 'brute_median_ms' in run else '-'
            print(f"{run['n']:>6}{str(run['length']):>10}{run['median_ms']:>11.2f}"
                  f"{run['p95_ms']:>9.2f}{run['cpu_median_ms']:>12.2f}"
                  f"{100 * run['pairs_never_aligned']:>14.1f}%"
                  f"{100 * run['pairs_aligned_to_the_end']:>8.1f}%{run['peak_rss_mb']:>9.0f}"
                  f'{brute:>10}')
        print()
    cold = figures.get('cold_start')
    if cold:
        if 'error' in cold:
            print('cold start:', cold['error'])
        else:
            print(f"Cold start of `{cold['command']}`: {cold['cold_seconds']:.2f} s with an empty "
                  f"numba cache, {cold['warm_seconds']:.2f} s with it filled")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures here (JSON)')
    parser.add_argument('--quick', action='store_true', help='smaller scale runs')
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--skip-peers', action='store_true')
    parser.add_argument('--skip-scale', action='store_true')
    parser.add_argument('--skip-cold', action='store_true')
    parser.add_argument('--scale-worker', type=int, help=argparse.SUPPRESS)
    parser.add_argument('--length', type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument('--queries', type=int, default=50, help=argparse.SUPPRESS)
    parser.add_argument('--brute-queries', type=int, default=0, help=argparse.SUPPRESS)
    arguments = parser.parse_args(argv)
    if not os.path.isfile(os.path.join(REAL_DATA, 'test_set_3.csv')):
        print(f'bench_classifier needs the real demonstrations in {REAL_DATA} '
              '(or where LFD_REAL_DATA points)', file=sys.stderr)
        return 1
    if arguments.scale_worker:
        print(json.dumps(scale_worker(arguments.scale_worker, arguments.length or None,
                                      arguments.queries, seed=2016,
                                      brute_queries=arguments.brute_queries)))
        return 0
    figures = {'machine': {'cpus': os.cpu_count(), 'python': platform.python_version(),
                           'numba': __import__('numba').__version__,
                           'load_average_at_start': os.getloadavg()},
               'started': time.strftime('%Y-%m-%d %H:%M:%S')}
    figures['real'] = real_task(arguments.repeats, not arguments.skip_peers)
    if not arguments.skip_scale:
        figures['scale'] = scale(arguments.quick)
    if not arguments.skip_cold:
        figures['cold_start'] = cold_start()
    figures['machine']['load_average_at_end'] = os.getloadavg()
    print_tables(figures)
    write_figures(arguments.output, figures, indent=1, sort_keys=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
