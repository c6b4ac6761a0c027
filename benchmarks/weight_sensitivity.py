#!/usr/bin/env python3
"""How the classifier's accuracy on the real data depends on its settings.

For the default per-sample distance and for variations of it (each weight
set to zero, divided by 3 or multiplied by 3; absolute instead of
start-relative features; k = 1, 3, 5), it prints the accuracy of the three
tasks of the README:

  A  train test_set_1 + demo_set, test test_set_3
  B  train every other labelled file, test test_set_3
  L  leave-one-out over all labelled files (exact copies held out together)

One DTW distance matrix over all labelled demonstrations serves all three
tasks of a setting. Usage: ./env.sh python benchmarks/weight_sensitivity.py
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'src'))

from lfd_actions.classify.classifier import Neighbour, content_key, vote  # noqa: E402
from lfd_actions.classify.distance import DistanceWeights  # noqa: E402
from lfd_actions.classify.dtw import dtw_kernel  # noqa: E402
from lfd_actions.classify.features import FeatureOptions, demonstration_features  # noqa: E402
from lfd_actions.dataset import read_dataset  # noqa: E402

FILES = ['test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv']


def distance_rows(arguments):
    features, weights, rows = arguments
    n = len(features)
    out = np.zeros((len(rows), n))
    for r, i in enumerate(rows):
        for j in range(n):
            if j != i:
                length = len(features[i]) + len(features[j])
                out[r, j] = dtw_kernel(features[i], features[j], weights, -1, np.inf) / length
    return rows, out


def distance_matrix(demos, weights, options, jobs):
    features = [demonstration_features(d, options) for d in demos]
    n = len(features)
    chunks = [list(range(start, n, jobs * 4)) for start in range(jobs * 4)]
    matrix = np.zeros((n, n))
    with ProcessPoolExecutor(jobs) as pool:
        for rows, block in pool.map(distance_rows, [(features, weights.as_array(), c) for c in chunks]):
            matrix[rows] = block
    return matrix


def accuracy(matrix, labels, keys, queries, candidates, k):
    correct = 0
    for q in queries:
        usable = [c for c in candidates if keys[c] != keys[q]]
        order = sorted(usable, key=lambda c: (matrix[q, c], c))[:k]
        result = vote([Neighbour(c, labels[c], matrix[q, c]) for c in order])
        correct += result.label == labels[q]
    return correct / len(queries)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--data', default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                       '..', '..', 'shared', 'data', 'real'))
    parser.add_argument('--jobs', type=int, default=os.cpu_count() or 1)
    arguments = parser.parse_args()
    if not os.path.isfile(os.path.join(arguments.data, 'test_set_3.csv')):
        print(f'weight_sensitivity: no real data in {arguments.data}', file=sys.stderr)
        return 1
    demos, origin = [], []
    for name in FILES:
        for demo in read_dataset(os.path.join(arguments.data, name), strict=True):
            demos.append(demo)
            origin.append(name)
    labels = [d.label for d in demos]
    keys = [content_key(d) for d in demos]
    index = {name: [i for i, o in enumerate(origin) if o == name] for name in FILES}
    task_a = (index['test_set_3.csv'], index['test_set_1.csv'] + index['demo_set.csv'])
    task_b = (index['test_set_3.csv'], [i for i, o in enumerate(origin) if o != 'test_set_3.csv'])
    everything = list(range(len(demos)))

    default = DistanceWeights()
    settings = [('default', default, FeatureOptions())]
    for field in dataclasses.fields(DistanceWeights):
        value = getattr(default, field.name)
        for label, factor in (('0', 0.0), ('/3', 1 / 3), ('x3', 3.0)):
            settings.append((f'{field.name} {label}', dataclasses.replace(default, **{field.name: value * factor}),
                             FeatureOptions()))
    settings.append(('absolute features', default, FeatureOptions(relative_to_start=False)))

    print(f'{"setting":<20} {"k":>2} {"A":>6} {"B":>6} {"L":>6}')
    for name, weights, options in settings:
        matrix = distance_matrix(demos, weights, options, arguments.jobs)
        for k in (1, 3, 5):
            a = accuracy(matrix, labels, keys, *task_a, k)
            b = accuracy(matrix, labels, keys, *task_b, k)
            loo = accuracy(matrix, labels, keys, everything, everything, k)
            print(f'{name:<20} {k:>2} {100 * a:5.1f}% {100 * b:5.1f}% {100 * loo:5.1f}%', flush=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
