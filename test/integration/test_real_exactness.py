"""The pruned search gives brute force's answers on every real query (skipped without the data)."""
import os

import pytest

from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.evaluation import evaluate
from lfd_actions.classify.features import FeatureOptions
from lfd_actions.dataset import read_dataset

LABELLED = ['test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv']


def labelled(real_data, *names):
    return [d for name in names for d in read_dataset(os.path.join(real_data, name)) if d.label]


@pytest.fixture(scope='module')
def small_task(real_data):
    return (labelled(real_data, 'test_set_1.csv', 'demo_set.csv'),
            labelled(real_data, 'test_set_3.csv', 'test_set_2.csv'))


@pytest.mark.parametrize('k', [1, 3, 5])
def test_every_query_of_the_small_task_gets_brute_force_neighbours(small_task, k):
    train, tests = small_task
    pruned = KNeighborsDTW(k=k).fit(train)
    brute = KNeighborsDTW(k=k, search='brute').fit(train)
    assert len(tests) == 55
    for demo in tests:
        assert pruned.kneighbors(demo) == brute.kneighbors(demo), demo.source


@pytest.mark.parametrize('band, absolute', [(0.1, False), (None, True)])
def test_band_and_absolute_features_too(small_task, band, absolute):
    train, tests = small_task
    options = FeatureOptions(relative_to_start=not absolute)
    pruned = KNeighborsDTW(band=band, features=options).fit(train)
    brute = KNeighborsDTW(band=band, features=options, search='brute').fit(train)
    for demo in tests:
        assert pruned.kneighbors(demo) == brute.kneighbors(demo), demo.source


def test_leave_one_out_over_every_labelled_file(real_data):
    demos = labelled(real_data, *LABELLED)
    assert len(demos) == 103
    pruned = evaluate(KNeighborsDTW().fit(demos), demos, leave_one_out=True, jobs=2)
    brute = evaluate(KNeighborsDTW(search='brute').fit(demos), demos, leave_one_out=True)
    for ours, theirs in zip(pruned.outcomes, brute.outcomes):
        assert ours.result == theirs.result, ours.demo.source
    assert pruned.accuracy == brute.accuracy >= 0.97
