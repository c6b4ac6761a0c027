#!/usr/bin/env python3
"""The peers of bench_classifier.py: aeon's and tslearn's k-NN under DTW.

Runs in the benchmark's own venv (.venv-bench, from requirements-bench.txt:
aeon needs an older numba than the project's), never imports lfd_actions,
and reads the demonstrations bench_classifier.py wrote: an .npz holding
``train_<i>`` / ``test_<i>`` feature series (samples x 23, the project's
features) and ``train_labels`` / ``test_labels``. Prints one JSON object.

Each library classifies with k = 3 under plain DTW (squared Euclidean
per-sample cost, no window), on two scalings of the same 23 channels:
``features`` (as they are: radians, rad/s, metres, quaternion) and
``standardised`` (each channel minus the training set's mean, over its
standard deviation); aeon also with ``n_jobs=2`` (both cores, as our
``--jobs 2``). Times are of ``predict`` on every test series, the best
of ``--repeats``, after one untimed call that compiles their kernels, by the
wall clock and by this process's CPU time.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings

import numpy as np

# A quiet run: the libraries warn about near-constant channels and optional packages.
warnings.filterwarnings('ignore')

K = 3


def series(archive, part):
    labels = archive[part + '_labels']
    return [archive[f'{part}_{i}'] for i in range(len(labels))], labels


def scalings(train):
    channels = np.concatenate(train)
    mean = channels.mean(axis=0)
    spread = channels.std(axis=0)
    spread[spread == 0] = 1.0
    return {'features': lambda x: x, 'standardised': lambda x: (x - mean) / spread}


def timed(predict, repeats):
    """((wall seconds, CPU seconds of this process), predictions): the best of ``repeats``."""
    predict()  # compiles
    best = float('inf')
    best_cpu = float('inf')
    predicted = None
    for _ in range(repeats):
        started, started_cpu = time.perf_counter(), time.process_time()
        predicted = predict()
        best = min(best, time.perf_counter() - started)
        best_cpu = min(best_cpu, time.process_time() - started_cpu)
    return (best, best_cpu), predicted


def figures(seconds, predicted, truth):
    return {'seconds': seconds[0], 'cpu_seconds': seconds[1],
            'accuracy': float(np.mean(np.asarray(predicted) == truth))}


def run_aeon(train, y_train, test, repeats, jobs=1):
    from aeon.classification.distance_based import KNeighborsTimeSeriesClassifier
    # aeon takes unequal-length collections as a list of (channels, time) arrays.
    model = KNeighborsTimeSeriesClassifier(n_neighbors=K, distance='dtw', n_jobs=jobs)
    model.fit([x.T.copy() for x in train], y_train)
    queries = [x.T.copy() for x in test]
    return timed(lambda: model.predict(queries), repeats)


def run_tslearn(train, y_train, test, repeats):
    from tslearn.neighbors import KNeighborsTimeSeriesClassifier
    from tslearn.utils import to_time_series_dataset
    # tslearn pads unequal lengths with NaN, which its DTW ignores.
    model = KNeighborsTimeSeriesClassifier(n_neighbors=K, metric='dtw')
    model.fit(to_time_series_dataset(train), y_train)
    queries = to_time_series_dataset(test)
    return timed(lambda: model.predict(queries), repeats)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('archive', help='.npz written by bench_classifier.py')
    parser.add_argument('--repeats', type=int, default=2)
    parser.add_argument('--libraries', default='aeon,tslearn')
    arguments = parser.parse_args(argv)
    archive = np.load(arguments.archive)
    train, y_train = series(archive, 'train')
    test, y_test = series(archive, 'test')
    runners = {'aeon': run_aeon, 'tslearn': run_tslearn}
    results = {}
    for library in arguments.libraries.split(','):
        module = __import__(library)
        results[library] = {'version': module.__version__, 'scalings': {}}
        for name, scale in scalings(train).items():
            seconds, predicted = runners[library]([scale(x) for x in train], y_train,
                                                  [scale(x) for x in test], arguments.repeats)
            results[library]['scalings'][name] = figures(seconds, predicted, y_test)
        if library == 'aeon':  # beside our --jobs 2: both cores
            seconds, predicted = run_aeon(train, y_train, test, arguments.repeats, jobs=2)
            results[library]['scalings']['features, 2 jobs'] = figures(seconds, predicted, y_test)
    results['python'] = sys.version.split()[0]
    results['numba'] = __import__('numba').__version__
    results['cpu_count'] = os.cpu_count()
    print(json.dumps(results))
    return 0


if __name__ == '__main__':
    sys.exit(main())
