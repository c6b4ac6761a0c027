"""The pruned k-NN search: exactly brute force's answers; the store and its snapshots."""
import math
import threading

import numpy as np
import pytest

from helpers import random_demonstration
from lfd_actions.classify.classifier import KNeighborsDTW, content_key, warm_up
from lfd_actions.classify.distance import DistanceWeights, cost_matrix
from lfd_actions.classify.dtw import (
    acos_unit, band_radius, band_radius_kernel, cell_cost, columns_of, load_row, row_costs)
from lfd_actions.classify.evaluation import evaluate
from lfd_actions.classify.search import search as search_snapshot
from lfd_actions.classify.store import DemonstrationStore
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration

LABELS = ('lift', 'push', 'sweep', 'grasp')


def demonstrations(seed, count):
    """Synthetic primitives, every third sample kept (short: the tests stay fast)."""
    rng = np.random.default_rng(seed)
    demos = [make_demonstration(LABELS[i % 4], rng) for i in range(count)]
    return [Demonstration(d.samples[::3].copy(), d.label, d.source) for d in demos]


@pytest.fixture(scope='module')
def stored():
    return demonstrations(1, 32)


@pytest.fixture(scope='module')
def queries():
    return demonstrations(2, 10)


@pytest.mark.parametrize('k', [1, 3, 7])
@pytest.mark.parametrize('band', [None, 0.1, 0.5])
def test_pruned_search_returns_exactly_what_brute_force_does(stored, queries, k, band):
    pruned = KNeighborsDTW(k=k, band=band).fit(stored)
    brute = KNeighborsDTW(k=k, band=band, search='brute').fit(stored)
    for query in queries:
        assert pruned.kneighbors(query) == brute.kneighbors(query)


def test_pruned_search_matches_on_unrelated_random_series(stored):
    # Noise has no structure for the bounds to use: still the same answers.
    rng = np.random.default_rng(3)
    noise = [random_demonstration(rng, n=int(rng.integers(3, 60)), label=LABELS[i % 4])
             for i in range(30)]
    for weights in (DistanceWeights(), DistanceWeights(1.0, 0.0, 2.0, 0.1, 3.0)):
        pruned = KNeighborsDTW(k=4, weights=weights).fit(noise)
        brute = KNeighborsDTW(k=4, weights=weights, search='brute').fit(noise)
        for query in noise[:10] + stored[:5]:
            assert pruned.kneighbors(query) == brute.kneighbors(query)


def test_ties_go_to_the_lower_stored_index(stored):
    copies = [Demonstration(stored[0].samples.copy(), label) for label in LABELS] * 2
    pruned = KNeighborsDTW(k=3).fit(stored[5:10] + copies)
    brute = KNeighborsDTW(k=3, search='brute').fit(stored[5:10] + copies)
    found = pruned.kneighbors(stored[0])
    assert found == brute.kneighbors(stored[0])
    assert [n.index for n in found] == [5, 6, 7]
    assert found[0].distance == found[1].distance == found[2].distance < 1e-6


def test_exclusion_and_leave_one_out_match(stored):
    pruned = KNeighborsDTW(k=3).fit(stored)
    brute = KNeighborsDTW(k=3, search='brute').fit(stored)
    for demo in stored[:12]:
        keys = [content_key(demo), content_key(stored[-1])]
        assert pruned.kneighbors(demo, exclude_keys=keys) == brute.kneighbors(
            demo, exclude_keys=keys)
    assert [o.result for o in evaluate(pruned, stored, leave_one_out=True).outcomes] == [
        o.result for o in evaluate(brute, stored, leave_one_out=True).outcomes]


def test_search_reports_its_pruning(stored, queries):
    classifier = KNeighborsDTW(k=3).fit(stored)
    classifier.kneighbors(queries[0])
    counters = classifier.last_counters_
    assert counters['candidates'] == len(stored)
    assert counters['aligned'] >= 3
    assert (counters['pruned_by_bound'] + counters['pruned_by_reverse_bound']
            + counters['pruned_by_coarse_bound'] + counters['abandoned']
            + counters['aligned']) == len(stored)


def test_a_search_told_how_far_to_look_returns_the_nearest_within(stored, queries):
    # The mirrored search is told the direct one's k-th distance: what it
    # returns must be brute force's nearest up to there, and nothing farther.
    brute = KNeighborsDTW(k=5, search='brute', mirror='off').fit(stored)
    snapshot = brute._snapshot
    weights = brute._weights_array
    for query in queries[:6]:
        prepared = brute.prepare(query)
        nearest = [(n.index, n.distance) for n in brute.kneighbors(prepared)]
        for cut in (1, 3):
            beyond = nearest[cut][1]  # as far as the (cut + 1)-th: cut + 1 within
            within = [found for found in nearest if found[1] <= beyond]
            indices, distances, counters = search_snapshot(
                snapshot, prepared.features, 5, weights, None, (), beyond)
            assert list(zip(indices.tolist(), distances.tolist())) == within
            assert counters['narrow_alignments'] == 0
        indices, distances, _ = search_snapshot(snapshot, prepared.features, 5, weights, None)
        assert list(zip(indices.tolist(), distances.tolist())) == nearest


def test_jobs_give_the_same_results(stored, queries):
    classifier = KNeighborsDTW(k=3).fit(stored)
    one = list(classifier.classify_many(queries, jobs=1))
    assert list(classifier.classify_many(queries, jobs=2)) == one
    assert classifier.predict(queries, jobs=2) == [r.label for r in one]


def test_added_demonstrations_are_found_and_match_brute_force(stored, queries):
    pruned = KNeighborsDTW(k=3).fit(stored[:3])
    brute = KNeighborsDTW(k=3, search='brute').fit(stored[:3])
    for demo in stored[3:]:
        pruned.add(demo)
        brute.add(demo)
    assert len(pruned) == len(stored)
    for query in queries[:6]:
        assert pruned.kneighbors(query) == brute.kneighbors(query)
    copy = Demonstration(queries[0].samples.copy(), 'mine')
    pruned.add(copy)
    assert pruned.classify(queries[0], k=1).label == 'mine'


def test_adding_grows_the_arrays_geometrically(stored):
    store = DemonstrationStore()
    classifier = KNeighborsDTW()
    arenas = set()
    for demo in stored * 3:
        store.append(classifier.prepare(demo))
        arenas.add(id(store.snapshot.arena))
    assert len(store) == 3 * len(stored)
    assert len(arenas) <= 2 + math.ceil(math.log(3 * len(stored), 1.5))


def test_stored_features_are_views_of_the_arena_with_the_same_values(stored):
    classifier = KNeighborsDTW().fit(stored[:5])
    for demo in stored[5:9]:
        classifier.add(demo)  # grows the arena: the earlier views move with it
    snapshot = classifier._store.snapshot
    for index, item in enumerate(classifier.stored_):
        np.testing.assert_array_equal(item.features, classifier.prepare(item.demo).features)
        assert item.features.base is not None
        assert np.shares_memory(item.features, snapshot.arena)
        assert item.demo is stored[index]


def test_a_snapshot_does_not_change_when_demonstrations_are_added(stored):
    classifier = KNeighborsDTW().fit(stored[:4])
    view = classifier.stored_
    classifier.add(stored[4])
    assert len(view) == 4 and len(classifier.stored_) == 5
    assert [item.demo for item in view] == stored[:4]
    assert view[-1].demo is stored[3]
    with pytest.raises(IndexError):
        view[4]
    assert [item.demo for item in classifier.stored_[1:3]] == stored[1:3]


def test_classifying_while_another_thread_adds(stored, queries):
    classifier = KNeighborsDTW(k=3).fit(stored[:8])
    failures = []

    def classify():
        try:
            for query in queries * 2:
                found = classifier.kneighbors(query)
                assert [n.distance for n in found] == sorted(n.distance for n in found)
        except Exception as error:  # reported below, in the main thread
            failures.append(error)

    readers = [threading.Thread(target=classify) for _ in range(2)]
    for reader in readers:
        reader.start()
    for demo in stored[8:]:
        classifier.add(demo)
    for reader in readers:
        reader.join()
    assert not failures
    assert len(classifier) == len(stored)
    brute = KNeighborsDTW(k=3, search='brute').fit(stored)
    assert classifier.kneighbors(queries[0]) == brute.kneighbors(queries[0])


def test_stored_can_be_replaced(stored):
    source = KNeighborsDTW().fit(stored[:6])
    target = KNeighborsDTW(search='brute')
    target.stored_ = list(source.stored_)
    assert len(target) == 6
    assert target.kneighbors(stored[7]) == source.kneighbors(stored[7])


def test_bad_search_is_refused():
    with pytest.raises(ValueError, match='search must be'):
        KNeighborsDTW(search='fast')
    with pytest.raises(ValueError, match='n_bins must be'):
        KNeighborsDTW(n_bins=0)


def test_warm_up_runs_every_kernel():
    assert warm_up() >= 0.0


def test_series_arc_cosine_is_as_accurate_as_the_library():
    x = np.concatenate([np.linspace(0.0, 1.0, 20001), 1.0 - np.logspace(-17, -1, 500),
                        [0.5, np.nextafter(0.5, 0.0), np.nextafter(0.5, 1.0)]])
    ours = np.array([acos_unit(v) for v in x])
    np.testing.assert_allclose(ours, np.arccos(x), rtol=4e-16, atol=4e-16)
    assert acos_unit(1.0) == 0.0


def test_cell_costs_are_the_distance_and_the_vector_loop_gives_the_same_bits():
    rng = np.random.default_rng(9)
    a, b = random_rows(rng, 5), random_rows(rng, 40)
    b[7, 2] = a[0, 2] + 9.0  # a leftover turn and a half: the remainder path
    expected = cost_matrix(a, b)
    w = tuple(DistanceWeights().as_array())
    columns_a, columns_b = columns_of(a), columns_of(b)
    out = np.empty(40)
    for i in range(5):
        x = load_row(columns_a, i)
        row_costs(x, columns_b, 0, 39, w, out)
        np.testing.assert_allclose(out, expected[i], rtol=1e-12, atol=1e-12)
        assert list(out) == [cell_cost(x, columns_b, j, w) for j in range(40)]
        row_costs(x, columns_b, 8, 39, w, out)  # without the wide cell: the fast loop
        assert list(out[8:]) == [cell_cost(x, columns_b, j, w) for j in range(8, 40)]


def random_rows(rng, n):
    rows = rng.normal(size=(n, 23))
    rows[:, 19:23] /= np.linalg.norm(rows[:, 19:23], axis=1, keepdims=True)
    return rows


def test_compiled_band_radius_is_the_same():
    for n in (1, 2, 3, 10, 77, 300):
        for m in (1, 5, 64, 299, 1000):
            for band in (None, 0.0, 0.05, 0.1, 0.33, 0.999, 1.0):
                assert band_radius_kernel(n, m, -1.0 if band is None else band) == band_radius(
                    n, m, band)


def test_offline_jobs_give_the_same_report(tmp_path, capsys):
    from lfd_actions.cli import offline
    from lfd_actions.dataset import write_dataset
    demos = demonstrations(4, 16)
    train, test = str(tmp_path / 'train.csv'), str(tmp_path / 'test.csv')
    write_dataset(train, demos[:10])
    write_dataset(test, demos[10:])
    reports = []
    for jobs in ('1', '2'):
        assert offline.main(['-d', train, '-t', test, '--json', '--jobs', jobs, '-v']) == 0
        reports.append(capsys.readouterr().out)
    assert reports[0] == reports[1]
    assert offline.main(['-d', train, '--cross-validate', '--json', '-j', '2']) == 0
    capsys.readouterr()
    assert offline.main(['-d', train, '-t', test, '--jobs', '0']) == 1
    assert '--jobs must be at least 1' in capsys.readouterr().err


def test_a_shallow_copy_adds_without_the_original_seeing_it(stored, queries):
    import copy
    original = KNeighborsDTW(k=1).fit(stored[:6])
    mine = Demonstration(queries[0].samples.copy(), 'mine')
    branch = copy.copy(original)
    branch.add(mine)
    assert len(original) == 6 and len(branch) == 7
    assert original.classify(queries[0]).label != 'mine'
    assert branch.classify(queries[0]).label == 'mine'
    # The original learning something else afterwards: each keeps its own.
    theirs = Demonstration(queries[1].samples.copy(), 'theirs')
    original.add(theirs)
    assert len(original) == 7 and len(branch) == 7
    assert original.classify(queries[0]).label != 'mine'
    assert original.classify(queries[1]).label == 'theirs'
    assert branch.classify(queries[1]).label != 'theirs'
    brute = KNeighborsDTW(k=1, search='brute').fit(stored[:6] + [theirs])
    assert original.kneighbors(queries[2]) == brute.kneighbors(queries[2])


def test_a_classifier_survives_pickling_and_deep_copies(stored, queries):
    import copy
    import pickle
    classifier = KNeighborsDTW(k=3).fit(stored[:10])
    for twin in (pickle.loads(pickle.dumps(classifier)), copy.deepcopy(classifier)):
        assert twin.kneighbors(queries[0]) == classifier.kneighbors(queries[0])
        twin.add(stored[10])
        assert len(twin) == 11 and len(classifier) == 10


def test_the_arc_sine_polynomial_is_the_one_its_tool_derives():
    import importlib.util
    import os
    from lfd_actions.classify import dtw
    path = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'tools', 'asin_coefficients.py')
    spec = importlib.util.spec_from_file_location('asin_coefficients', path)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    # (not to the last bit: the nodes come from the C library's cosine)
    np.testing.assert_allclose(tool.coefficients(), dtw._ASIN, rtol=1e-9, atol=0)
