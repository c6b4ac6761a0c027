#!/usr/bin/env python3
"""How the classifier's accuracy on the real data depends on its settings.

For the default classifier (travel features, mirrored, k chosen
automatically) and for variations of it (each distance weight set to zero,
divided by 3 or multiplied by 3; absolute instead of start-relative
features; no mirror; k = 1, 3, 5), it prints the accuracy of the README's
three tasks, each through the classifier itself (``KNeighborsDTW``,
``evaluate``), as ``classify_action`` runs them:

  A  train test_set_1 + demo_set, test test_set_3
  B  train every other labelled file, test test_set_3
  L  leave-one-out over all labelled files (exact copies held out together)

Usage: ./env.sh python benchmarks/weight_sensitivity.py [--jobs N]
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'src'))

from lfd_actions.classify.classifier import KNeighborsDTW  # noqa: E402
from lfd_actions.classify.distance import DistanceWeights  # noqa: E402
from lfd_actions.classify.evaluation import evaluate  # noqa: E402
from lfd_actions.classify.features import FeatureOptions  # noqa: E402
from lfd_actions.dataset import read_dataset  # noqa: E402

FILES = ['test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv']


def settings():
    """(name, KNeighborsDTW keyword arguments) of every variation, the default first."""
    default = DistanceWeights()
    out = [('default', {})]
    for field in dataclasses.fields(DistanceWeights):
        value = getattr(default, field.name)
        for label, factor in (('0', 0.0), ('/3', 1 / 3), ('x3', 3.0)):
            out.append((f'{field.name} {label}',
                        {'weights': dataclasses.replace(default, **{field.name: value * factor})}))
    out.append(('absolute features', {'features': FeatureOptions(relative_to_start=False)}))
    out.append(('mirror off', {'mirror': 'off'}))
    out += [(f'k = {k}', {'k': k}) for k in (1, 3, 5)]
    return out


def accuracy(keywords, train, tests, leave_one_out, jobs):
    classifier = KNeighborsDTW(**keywords)
    classifier.fit(train)
    return evaluate(classifier, tests, leave_one_out=leave_one_out, jobs=jobs).accuracy


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--data', default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                       '..', '..', 'shared', 'data', 'real'))
    parser.add_argument('--jobs', type=int, default=os.cpu_count() or 1)
    arguments = parser.parse_args()
    if not os.path.isfile(os.path.join(arguments.data, 'test_set_3.csv')):
        print(f'weight_sensitivity: no real data in {arguments.data}', file=sys.stderr)
        return 1
    files = {name: [d for d in read_dataset(os.path.join(arguments.data, name), strict=True) if d.label]
             for name in FILES}
    test = files['test_set_3.csv']
    tasks = {'A': (files['test_set_1.csv'] + files['demo_set.csv'], test, False),
             'B': ([d for name in FILES if name != 'test_set_3.csv' for d in files[name]], test, False),
             'L': ([d for name in FILES for d in files[name]],) * 2 + (True,)}
    started = time.process_time()
    print(f'{"setting":<20} {"A":>6} {"B":>6} {"L":>6}')
    for name, keywords in settings():
        figures = [accuracy(keywords, train, tests, loo, arguments.jobs) for train, tests, loo in tasks.values()]
        print(f'{name:<20} ' + ' '.join(f'{100 * a:5.1f}%' for a in figures), flush=True)
    print(f'{time.process_time() - started:.0f} CPU s in this process')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
