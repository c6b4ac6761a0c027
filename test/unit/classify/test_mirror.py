"""Mirror-symmetric comparison and the automatic k: left sweeps are right sweeps, unless taught apart."""
import numpy as np
import pytest

from lfd_actions.classify.classifier import DEFAULT_K, KNeighborsDTW, automatic_k
from lfd_actions.classify.features import FeatureOptions
from lfd_actions.classify.mirror import MIRROR_RATIO, merge, mirror_pairs
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration


def sweep(rng, side, label=None):
    """A synthetic sweep towards ``side`` (+1: left, -1: right)."""
    while True:
        demo = make_demonstration('sweep', rng)
        travel = demo.tool_positions[-1, 1] - demo.tool_positions[0, 1]
        if np.sign(travel) == side:
            return Demonstration(demo.samples, label or demo.label, demo.source)


@pytest.fixture(scope='module')
def primitives():
    rng = np.random.default_rng(3)
    others = [make_demonstration(label, rng) for label in ('lift', 'push', 'grasp')]
    return {'left': [sweep(rng, 1) for _ in range(3)], 'right': [sweep(rng, -1) for _ in range(3)],
            'others': others}


def test_the_automatic_k_is_three_but_never_more_than_the_smallest_label():
    assert automatic_k([20, 20, 8]) == DEFAULT_K == 3
    assert automatic_k([1, 5]) == 1
    assert automatic_k([2, 2, 2]) == 2
    assert automatic_k([]) == 3


def test_the_automatic_k_follows_the_store_as_it_grows(primitives):
    classifier = KNeighborsDTW().fit(primitives['others'] + primitives['left'][:1])
    assert classifier.k is None and classifier.k_ == 1
    assert len(classifier.kneighbors(primitives['left'][1])) == 1
    for demo in primitives['others'] + primitives['left'][1:3]:
        classifier.add(demo)
    assert classifier.k_ == 2
    for demo in primitives['others']:
        classifier.add(demo)
    assert classifier.k_ == 3 and len(classifier.kneighbors(primitives['left'][1])) == 3
    assert KNeighborsDTW(k=5).fit(primitives['others']).k_ == 5


def test_a_sweep_taught_one_way_names_one_the_other_way(primitives):
    taught = primitives['others'] + primitives['left'][:1]
    query = primitives['right'][0]
    mirrored = KNeighborsDTW().fit(taught)
    result = mirrored.classify(query)
    assert result.label == 'sweep' and result.neighbours[0].mirrored
    plain = KNeighborsDTW(mirror='off').fit(taught)
    assert plain.kneighbors(query)[0].distance > result.neighbours[0].distance
    assert not any(n.mirrored for n in plain.kneighbors(query, k=4))


def test_each_stored_demonstration_is_as_near_as_the_nearer_of_query_and_reflection(primitives):
    stored = primitives['others'] + primitives['left'] + primitives['right']
    query = sweep(np.random.default_rng(9), -1)
    for search in ('pruned', 'brute'):
        classifier = KNeighborsDTW(mirror='on', search=search).fit(stored)
        prepared = classifier.prepare(query)
        expected = sorted((min(classifier.distance(prepared, s), classifier.distance(prepared, s, reflected=True)), i)
                          for i, s in enumerate(classifier.stored_))
        found = classifier.kneighbors(query, k=len(stored))
        assert [n.index for n in found] == [i for _, i in expected]
        assert [n.distance for n in found] == pytest.approx([d for d, _ in expected], rel=1e-12)
    pruned = KNeighborsDTW(mirror='on').fit(stored).kneighbors(query, k=4)
    brute = KNeighborsDTW(mirror='on', search='brute').fit(stored).kneighbors(query, k=4)
    assert pruned == brute


def test_labels_taught_as_mirror_images_are_told_apart(primitives):
    left = [Demonstration(d.samples, 'sweep_left') for d in primitives['left']]
    right = [Demonstration(d.samples, 'sweep_right') for d in primitives['right']]
    for one in (1, 3):
        classifier = KNeighborsDTW().fit(primitives['others'] + left[:one] + right[:one])
        assert classifier.mirror_pairs_ == {frozenset({'sweep_left', 'sweep_right'})}
        query = sweep(np.random.default_rng(11), 1)
        result = classifier.classify(query)
        assert result.label == 'sweep_left' and not result.neighbours[0].mirrored
    forced = KNeighborsDTW(mirror='on').fit(primitives['others'] + left[:1] + right[:1])
    assert forced.mirror_pairs_ == frozenset()
    one_label = KNeighborsDTW().fit(primitives['others'] + primitives['left'][:2])
    assert one_label.mirror_pairs_ == frozenset()


def test_mirror_needs_the_travel_features():
    joints = FeatureOptions(representation='joints')
    with pytest.raises(ValueError, match='travel'):
        KNeighborsDTW(mirror='on', features=joints)
    assert not KNeighborsDTW(features=joints).mirroring_
    with pytest.raises(ValueError, match='mirror'):
        KNeighborsDTW(mirror='sometimes')


def test_merge_keeps_each_stored_demonstration_once_at_its_nearer():
    merged = merge([(0, 0.5), (1, 0.7)], [(1, 0.2), (2, 0.5)], 3)
    assert merged == [(1, 0.2, True), (0, 0.5, False), (2, 0.5, True)]
    assert merge([(0, 0.5)], [(0, 0.5)], 2) == [(0, 0.5, False)]


def test_mirror_pairs_need_a_much_nearer_reflection_for_most_checked():
    labels = ['a', 'a', 'b']
    near = {0: (2, 0.1), 1: (2, 0.1), 2: (0, 0.1)}
    far = {(0, 2): 1.0, (1, 2): 1.0, (2, 0): 1.0}
    assert mirror_pairs(labels, near.get, lambda i, j: far[(i, j)]) == {frozenset({'a', 'b'})}
    just_as_far = {key: 0.1 / MIRROR_RATIO for key in far}
    assert mirror_pairs(labels, near.get, lambda i, j: just_as_far[(i, j)]) == frozenset()
    same_label = {0: (1, 0.1), 1: (0, 0.1), 2: None}
    assert mirror_pairs(labels, same_label.get, lambda i, j: 1.0) == frozenset()
