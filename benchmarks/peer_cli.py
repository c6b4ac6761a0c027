#!/usr/bin/env python3
"""aeon's equivalent of ``classify_action -d TRAIN... -t TEST --json``, for bench_cli.py.

Runs in the benchmark's own venv (.venv-bench), as its own process, the way
a user of aeon would do the job: read the same dataset files, turn each
demonstration into the same 23 feature channels, fit aeon's k-NN under DTW
(k = 3) and print the accuracy on the test file. The files are read and
featurised by the project's own pure-Python modules (``lfd_actions.dataset``
and ``lfd_actions.classify.features``, numpy only: no numba of ours is
loaded), so both processes do that part identically and differ only in the
classifier.

Usage: peer_cli.py SRC -d TRAIN [-d TRAIN...] -t TEST
(SRC: the project's src folder)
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
    parser.add_argument('src')
    parser.add_argument('-d', '--dataset', action='append', default=[])
    parser.add_argument('-t', '--test', action='append', default=[])
    arguments = parser.parse_args(argv)
    sys.path.insert(0, arguments.src)
    from aeon.classification.distance_based import KNeighborsTimeSeriesClassifier

    from lfd_actions.classify.features import demonstration_features
    from lfd_actions.dataset import read_dataset

    def labelled(paths):
        return [d for path in paths for d in read_dataset(path) if d.label]

    train, tests = labelled(arguments.dataset), labelled(arguments.test)
    model = KNeighborsTimeSeriesClassifier(n_neighbors=3, distance='dtw', n_jobs=1)
    # aeon takes unequal-length collections as a list of (channels, time) arrays.
    model.fit([demonstration_features(d).T.copy() for d in train], np.array([d.label for d in train]))
    predicted = model.predict([demonstration_features(d).T.copy() for d in tests])
    accuracy = float(np.mean([p == d.label for p, d in zip(predicted, tests)]))
    print(json.dumps({'accuracy': accuracy, 'total': len(tests)}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
