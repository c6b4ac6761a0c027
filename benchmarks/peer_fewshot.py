#!/usr/bin/env python3
"""The peer of bench_fewshot.py: aeon's k-NN under DTW on the same few-shot draws.

Runs in .venv-bench (see peer_knn.py), never imports lfd_actions, and reads
the .npz bench_fewshot.py wrote: ``series_<i>`` (samples x 23, one of the
project's feature representations, per demonstration), ``labels``, and for
each task ``<task>_train_<d>`` / ``<task>_test`` (indices of the series) with
the task names in ``tasks``. aeon's ``KNeighborsTimeSeriesClassifier``
(``distance="dtw"``: squared Euclidean per-sample cost, no window) with
``n_neighbors=1`` (its default; with one demonstration per label more
neighbours could only outvote it). Prints one JSON object: task -> accuracy
per draw.
"""
from __future__ import annotations

import argparse
import json
import sys
import warnings

import numpy as np

warnings.filterwarnings('ignore')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('archive')
    arguments = parser.parse_args(argv)
    from aeon.classification.distance_based import KNeighborsTimeSeriesClassifier
    archive = np.load(arguments.archive)
    labels = archive['labels']
    series = [archive[f'series_{i}'].T.copy() for i in range(len(labels))]
    results = {}
    for task in archive['tasks']:
        test = archive[f'{task}_test']
        accuracies = []
        draw = 0
        while f'{task}_train_{draw}' in archive:
            train = archive[f'{task}_train_{draw}']
            model = KNeighborsTimeSeriesClassifier(n_neighbors=1, distance='dtw')
            model.fit([series[i] for i in train], labels[train])
            predicted = model.predict([series[i] for i in test])
            accuracies.append(float(np.mean(predicted == labels[test])))
            draw += 1
        results[str(task)] = accuracies
    results['aeon'] = __import__('aeon').__version__
    print(json.dumps(results))
    return 0


if __name__ == '__main__':
    sys.exit(main())
