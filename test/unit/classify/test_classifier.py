"""k-NN under DTW: votes, the tie rule, online learning, bad input."""
import numpy as np
import pytest

from helpers import random_demonstration
from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.voting import Neighbour, vote
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration


def neighbours(*labels):
    return [Neighbour(i, label, float(i)) for i, label in enumerate(labels)]


def test_majority_wins_with_its_vote_share():
    result = vote(neighbours('lift', 'push', 'lift'))
    assert result.label == 'lift'
    assert result.confidence == pytest.approx(2 / 3)


def test_tie_drops_the_farthest_neighbour_until_it_breaks():
    # lift, push tie at k=4 (2-2): drop the farthest (push) -> lift wins 2-1
    result = vote(neighbours('lift', 'push', 'lift', 'push'))
    assert result.label == 'lift'
    assert [n.label for n in result.neighbours] == ['lift', 'push', 'lift']
    # a three-way tie at k=3 falls back to the nearest
    result = vote(neighbours('sweep', 'push', 'lift'))
    assert result.label == 'sweep' and result.confidence == 1.0


def test_vote_needs_neighbours():
    with pytest.raises(ValueError, match='no neighbours'):
        vote([])


@pytest.fixture(scope='module')
def synthetic():
    rng = np.random.default_rng(42)
    train = [make_demonstration(label, rng) for label in ('lift', 'push', 'sweep', 'grasp') * 4]
    test = [make_demonstration(label, rng) for label in ('lift', 'push', 'sweep', 'grasp') * 2]
    return train, test


@pytest.mark.parametrize('method', ['dtw', 'bins'])
def test_classifies_clear_primitives(synthetic, method):
    train, test = synthetic
    classifier = KNeighborsDTW(k=1, method=method).fit(train)
    predicted = classifier.predict(test)
    assert sum(p == d.label for p, d in zip(predicted, test)) >= len(test) - 1


def test_neighbours_are_sorted_and_reported(synthetic):
    train, test = synthetic
    classifier = KNeighborsDTW(k=5).fit(train)
    found = classifier.kneighbors(test[0])
    assert len(found) == 5
    assert [n.distance for n in found] == sorted(n.distance for n in found)
    assert all(train[n.index].label == n.label for n in found)


def test_added_demonstration_is_a_neighbour_at_once(synthetic):
    train, test = synthetic
    classifier = KNeighborsDTW(k=1).fit(train[:4])
    query = test[0]
    copy = Demonstration(query.samples.copy(), 'my_new_label')
    classifier.add(copy)
    result = classifier.classify(query)
    assert result.label == 'my_new_label'
    assert result.neighbours[0].distance == pytest.approx(0.0, abs=1e-9)
    assert len(classifier) == 5


def test_excluded_copies_do_not_vote(synthetic):
    train, _ = synthetic
    classifier = KNeighborsDTW(k=1).fit(train)
    prepared = classifier.prepare(train[0])
    assert classifier.kneighbors(prepared)[0].index == 0
    assert classifier.kneighbors(prepared, exclude_keys=[prepared.key])[0].index != 0


def test_k_larger_than_the_dataset_uses_everything(synthetic):
    train, test = synthetic
    classifier = KNeighborsDTW(k=50).fit(train[:3])
    assert len(classifier.kneighbors(test[0])) == 3


def test_efforts_never_change_the_distance(synthetic):
    train, test = synthetic
    classifier = KNeighborsDTW(k=1).fit(train)
    garbage = Demonstration(test[1].samples.copy(), test[1].label)
    garbage.samples[:, 3:25:3] = 7.9e14
    assert classifier.kneighbors(garbage)[0].distance == pytest.approx(
        classifier.kneighbors(test[1])[0].distance)


@pytest.mark.parametrize('kwargs, message', [
    ({'k': 0}, 'k must be'), ({'k': 2.5}, 'k must be'), ({'method': 'svm'}, 'method must be'),
    ({'band': -1.0}, 'band must be'),
])
def test_bad_parameters_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        KNeighborsDTW(**kwargs)


def test_empty_dataset_is_reported(synthetic):
    with pytest.raises(ValueError, match='dataset is empty'):
        KNeighborsDTW().classify(synthetic[1][0])


def test_unlabelled_training_data_is_refused():
    demo = random_demonstration(np.random.default_rng(0), n=5, label='')
    with pytest.raises(ValueError, match='no label'):
        KNeighborsDTW().fit([demo])
    with pytest.raises(ValueError, match='without a label'):
        KNeighborsDTW().add(demo)


def test_nan_and_too_short_queries_are_refused(synthetic):
    classifier = KNeighborsDTW().fit(synthetic[0])
    broken = Demonstration(synthetic[1][0].samples.copy(), '')
    broken.samples[3, 26] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        classifier.classify(broken)
    with pytest.raises(ValueError, match='at least 2 are needed'):
        classifier.classify(Demonstration(synthetic[1][0].samples[:1].copy()))


def test_band_option_still_classifies(synthetic):
    train, test = synthetic
    classifier = KNeighborsDTW(k=1, band=0.2).fit(train)
    assert classifier.classify(test[0]).label == test[0].label
