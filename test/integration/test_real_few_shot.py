"""Teaching with one or two demonstrations, on the real recordings (skipped where absent).

The issue's targets: each visible labelled file classified by N random
demonstrations per label of the others (20 seeded draws; extra_set's copies
of test_set_1 grasps never drawn against them): N = 1, mean at least 95% and
the worst draw at least 85%; N = 2, at least 98% and 92%. Here for the two
large files (39 and 50 demonstrations); benchmarks/bench_fewshot.py measures
every file, and N = 3 and 5.
"""
import json
import os

import pytest

from lfd_actions.cli import offline

LABELLED = ['test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv']
TARGETS = {1: (0.95, 0.85), 2: (0.98, 0.92)}


@pytest.mark.parametrize('n', sorted(TARGETS))
@pytest.mark.parametrize('test_file', ['test_set_1.csv', 'test_set_3.csv'])
def test_few_demonstrations_per_label_name_each_file(real_data, capsys, test_file, n):
    argv = []
    for name in LABELLED:
        if name != test_file:
            argv += ['-d', os.path.join(real_data, name)]
    argv += ['-t', os.path.join(real_data, test_file), '--few-shot', str(n), '--draws', '20',
             '--seed', '0', '--json', '--jobs', '2']
    assert offline.main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result['draws'] == 20 and result['k'] == n and result['automatic_k']
    mean, worst = TARGETS[n]
    assert result['mean_accuracy'] >= mean, result['per_draw']
    assert result['worst_accuracy'] >= worst, result['per_draw']
