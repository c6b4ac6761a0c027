"""Segmentation on the real demonstrations (skipped where they are absent).

Chains of real primitives drawn as a person makes them (repeats included),
labelled by construction, against a classifier trained on other files
(benchmarks/bench_segmentation.py measures more of them); every real grasp
alone; and the real group recordings through ``classify_action -g``.
"""
import json
import os

import numpy as np
import pytest

from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.cli import offline
from lfd_actions.dataset import read_dataset
from lfd_actions.segment.folds import HOLDS, person_chains
from lfd_actions.segment.group_evaluation import BoundaryScore
from lfd_actions.segment.segmentation import segment_and_classify

LABELLED = ['test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv']


def labelled(real_data, *names):
    return [d for name in names for d in read_dataset(os.path.join(real_data, name)) if d.label]


@pytest.mark.parametrize('hold', ['no hold', 'hold'])
def test_chains_of_three_real_primitives_with_repeats(real_data, hold):
    classifier = KNeighborsDTW().fit(labelled(real_data, 'test_set_1.csv', 'test_set_2.csv',
                                              'demo_set.csv'))
    chains = person_chains(labelled(real_data, 'test_set_3.csv'), 10, 3,
                           np.random.default_rng(99), HOLDS[hold])
    assert any(a == b for made in chains for a, b in zip(made.labels[:-1], made.labels[1:]))
    exact = 0
    boundaries = BoundaryScore()
    for made in chains:
        result = segment_and_classify(classifier, made.demo)
        exact += result.labels == made.labels
        boundaries.add(result.boundaries, made.boundaries)
    assert exact >= 8
    assert boundaries.f1 >= 0.85


def test_every_real_grasp_alone_is_one_part(real_data):
    classifier = KNeighborsDTW().fit(labelled(real_data, 'test_set_1.csv', 'test_set_2.csv',
                                              'demo_set.csv'))
    grasps = [d for d in labelled(real_data, 'test_set_3.csv') if d.label == 'grasp']
    assert len(grasps) == 14
    for grasp in grasps:
        assert segment_and_classify(classifier, grasp).labels == ['grasp'], grasp.source


def test_real_group_recordings_are_segmented_and_plotted(real_data, capsys, tmp_path):
    arguments = []
    for name in LABELLED:
        arguments += ['-d', os.path.join(real_data, name)]
    plots = tmp_path / 'plots'
    status = offline.main(arguments + ['-t', os.path.join(real_data, 'actions_group_test.csv'),
                                       '-g', '--json', '--plot', str(plots)])
    assert status == 0
    result = json.loads(capsys.readouterr().out)
    assert result['total'] == 0 and result['accuracy'] is None  # the file has no labels
    assert len(result['recordings']) == 10
    for recording in result['recordings']:
        assert 2 <= len(recording['segments']) <= 5, recording['labels']
    assert len(list(plots.glob('actions_group_test_line*.png'))) == 10
