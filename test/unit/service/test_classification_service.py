"""The ClassifyAction service's logic without ROS: answers, refusals, learning, snapshots."""
import threading

import numpy as np
import pytest

from helpers import random_demonstration
from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.synthetic import make_dataset, make_demonstration
from lfd_actions.dataset import JOINT_NAMES, Demonstration, read_dataset, write_dataset
from lfd_actions.service.classification_service import (HISTORY, ClassificationService, check_joint_names,
                                                        describe_k, describe_mirror, load_datasets)


@pytest.fixture(scope='module')
def training():
    return make_dataset(per_label=3, seed=5)


@pytest.fixture(scope='module')
def queries():
    rng = np.random.default_rng(77)
    return [make_demonstration(label, rng) for label in ('lift', 'push', 'sweep', 'grasp')]


def service(training, tmp_path=None, supervised=True, k=3, append=None):
    classifier = KNeighborsDTW(k=k).fit(training)
    path = None if tmp_path is None else str(tmp_path / 'learned.csv')
    options = {} if append is None else {'append': append}
    return ClassificationService(classifier, training, dataset_path=path, supervised=supervised,
                                 **options)


def unlabelled(demo):
    return Demonstration(demo.samples, '', 'query')


def test_answer_is_the_classifiers(training, queries):
    core = service(training)
    reference = KNeighborsDTW(k=3).fit(training)
    for demo in queries:
        answer = core.classify(unlabelled(demo))
        expected = reference.classify(demo)
        assert answer.success and answer.message == ''
        assert answer.label == expected.label == demo.label
        assert answer.confidence == expected.confidence
        assert [n.distance for n in answer.neighbours] == [n.distance for n in expected.neighbours]
        assert (answer.k, answer.method, answer.dataset_size) == (3, 'dtw', len(training))
        assert answer.samples == len(demo) and answer.duration >= 0


def test_k_zero_means_the_default_and_k_is_honoured(training, queries):
    core = service(training, k=3)
    assert core.classify(queries[0], 0).k == 3
    answer = core.classify(queries[0], 5)
    assert answer.success and answer.k == 5 and len(answer.neighbours) in (4, 5)


def test_ids_count_up(training, queries):
    core = service(training)
    ids = [core.classify(demo).id for demo in queries]
    assert ids == [1, 2, 3, 4]


@pytest.mark.parametrize('mutate, reason', [
    (lambda s: s.__setitem__((3, 1), np.nan), 'NaN'),
    (lambda s: s.__setitem__((0, 26), np.inf), 'NaN or infinite'),
])
def test_non_finite_values_are_refused(training, queries, mutate, reason):
    samples = queries[0].samples.copy()
    mutate(samples)
    answer = service(training).classify(Demonstration(samples, '', 'query'))
    assert not answer.success and reason in answer.message and answer.id == 0


@pytest.mark.parametrize('n', [0, 1])
def test_too_few_samples_are_refused(training, queries, n):
    answer = service(training).classify(Demonstration(queries[0].samples[:n], '', 'query'))
    assert not answer.success and 'at least 2 are needed' in answer.message


def test_segment_splits_a_chain_and_classifies_each_part(training):
    from lfd_actions.segment.chaining import chain
    rng = np.random.default_rng(11)
    parts = [make_demonstration(label, rng) for label in ('grasp', 'lift', 'sweep')]
    recording = chain(parts).demo
    answer = service(training).classify(recording, segment=True)
    assert answer.success and answer.id == 0  # a group recording is not confirmable
    assert [s.label for s in answer.segments] == ['grasp', 'lift', 'sweep']
    assert answer.label == 'grasp|lift|sweep'
    assert answer.confidence == min(s.confidence for s in answer.segments)
    starts = [s.start for s in answer.segments]
    assert starts == sorted(starts) and answer.segments[-1].end <= len(recording)


def test_segment_of_a_still_recording_gives_no_parts_and_says_why(training, queries):
    still = Demonstration(np.repeat(queries[0].samples[:1], 80, axis=0), '', 'still')
    still.samples[:, 0] = 1000.0 + np.arange(80) / 40.0
    answer = service(training).classify(still, segment=True)
    assert answer.success and answer.segments == () and answer.message


def test_k_above_the_dataset_size_votes_with_every_demonstration(training, queries):
    answer = service(training).classify(queries[0], len(training) + 5)
    assert answer.success and answer.k == len(training)
    assert 1 <= len(answer.neighbours) <= len(training)  # the tie rule may drop some


def test_empty_request_uses_the_most_recent_demonstration(training, queries):
    core = service(training)
    answer = core.classify(None)
    assert not answer.success and 'no demonstration' in answer.message
    core.receive(queries[1])
    core.receive(queries[2])
    answer = core.classify(None)
    assert answer.success and answer.label == queries[2].label
    core.receive_invalid('expected 8 joints, got 6')
    answer = core.classify(None)
    assert not answer.success and 'expected 8 joints, got 6' in answer.message


def test_empty_dataset_is_answered_and_can_be_started_by_confirming(tmp_path, queries):
    core = service([], tmp_path)
    answer = core.classify(queries[0])
    assert not answer.success and 'dataset is empty' in answer.message
    assert answer.id == 1 and f'id {answer.id}' in answer.message
    confirmed = core.confirm('lift', answer.id)
    assert confirmed.success and confirmed.dataset_size == 1 and not confirmed.corrected
    assert core.classify(queries[1]).label == 'lift'
    # read-only or unsupervised: nothing to confirm, and no id handed out
    for core in (service([]), service([], tmp_path, supervised=False)):
        answer = core.classify(queries[0])
        assert not answer.success and answer.id == 0 and 'empty' in answer.message


@pytest.mark.parametrize('names, ok', [
    ([], True), (list(JOINT_NAMES), True), (list(JOINT_NAMES[:6]), False),
    (list(reversed(JOINT_NAMES)), False),
])
def test_joint_names_must_be_the_micos_in_order(names, ok):
    if ok:
        check_joint_names(names)
    else:
        with pytest.raises(ValueError, match='joint_names must be mico_joint_1'):
            check_joint_names(names)


def test_confirm_appends_and_joins_the_neighbours_at_once(training, queries, tmp_path):
    core = service(training, tmp_path)
    query = unlabelled(queries[1])
    before = core.classify(query, 1)
    assert before.label == 'push'
    answer = core.confirm('wave', before.id)
    assert answer.success and answer.corrected and answer.guess == 'push'
    assert answer.id == before.id and answer.dataset_size == len(training) + 1
    stored = read_dataset(str(tmp_path / 'learned.csv'))
    assert len(stored) == 1 and stored.demonstrations[0].label == 'wave'
    np.testing.assert_array_equal(stored.demonstrations[0].samples, query.samples)
    after = core.classify(query, 1)
    assert after.label == 'wave' and after.neighbours[0].distance < 1e-6
    assert after.dataset_size == len(training) + 1
    # the same classification cannot be added twice
    again = core.confirm('wave', before.id)
    assert not again.success and 'already confirmed' in again.message
    assert len(read_dataset(str(tmp_path / 'learned.csv'))) == 1


def test_the_automatic_k_follows_the_dataset_as_confirmations_grow_it(training, queries, tmp_path):
    one_each = training[:4]
    core = service(one_each, tmp_path, k=None)
    assert describe_k(core.model.classifier).startswith('k automatic: 1 (3 at most')
    first = core.classify(unlabelled(queries[0]))
    assert first.success and first.k == 1 and len(first.neighbours) == 1
    rng = np.random.default_rng(8)
    for _ in range(2):
        for label in ('lift', 'push', 'sweep', 'grasp'):
            answer = core.classify(unlabelled(make_demonstration(label, rng)))
            assert core.confirm(label, answer.id).success
    later = core.classify(unlabelled(queries[0]))
    assert later.k == 3 and len(later.neighbours) == 3 and later.label == queries[0].label
    assert 'k automatic: 3' in describe_k(core.model.classifier)
    assert first.k == 1  # an answer given is never changed
    assert describe_k(KNeighborsDTW(k=5)) == 'k = 5 (~k)'
    assert 'reflected' in describe_mirror(core.model.classifier)


def test_confirm_without_id_takes_the_most_recent(training, queries, tmp_path):
    core = service(training, tmp_path)
    assert not core.confirm('lift').success  # nothing classified yet
    core.classify(queries[0])
    last = core.classify(queries[3])
    answer = core.confirm(queries[3].label)
    assert answer.success and answer.id == last.id and not answer.corrected


def test_old_ids_are_forgotten(queries, tmp_path):
    history = 3
    demo = queries[0]
    core = ClassificationService(KNeighborsDTW(k=1).fit([demo]), [demo], str(tmp_path / 'l.csv'),
                                 history=history)
    first = core.classify(demo).id
    for _ in range(history):
        core.classify(demo)
    answer = core.confirm('lift', first)
    assert not answer.success and f'no classification with id {first}' in answer.message
    assert f'the last {history} are kept' in answer.message
    assert HISTORY >= 10


@pytest.mark.parametrize('label, reason', [
    ('a,b', 'not a single token'), ('a\nb', 'not a single token'), ('a\rb', 'not a single token'),
    ('two words', 'whitespace'), ('', 'empty'), ('grasp|lift', 'group recording'),
])
def test_bad_labels_are_refused_and_nothing_is_written(training, queries, tmp_path, label, reason):
    core = service(training, tmp_path)
    answer_id = core.classify(queries[0]).id
    answer = core.confirm(label, answer_id)
    assert not answer.success and reason in answer.message
    assert not (tmp_path / 'learned.csv').exists()
    assert core.model.size == len(training)


def test_unsupervised_mode_never_adds(training, queries, tmp_path):
    core = service(training, tmp_path, supervised=False)
    first = core.classify(queries[0], 1)
    answer = core.confirm('wave', first.id)
    assert not answer.success and '~supervised: false' in answer.message
    assert not (tmp_path / 'learned.csv').exists()
    again = core.classify(queries[0], 1)
    assert again.label == first.label and again.dataset_size == len(training)
    assert [n.distance for n in again.neighbours] == [n.distance for n in first.neighbours]


def test_read_only_dataset_refuses_to_learn(training, queries):
    core = service(training)
    core.classify(queries[0])
    answer = core.confirm('lift')
    assert not answer.success and '~dataset:=PATH' in answer.message
    assert core.model.size == len(training)


def test_failed_append_changes_nothing(training, queries, tmp_path):
    def broken(path, demo):
        raise OSError(28, 'No space left on device')

    core = service(training, tmp_path, append=broken)
    query = unlabelled(queries[1])
    answer = core.confirm('wave', core.classify(query, 1).id)
    assert not answer.success and 'No space left on device' in answer.message
    assert 'nothing was added' in answer.message
    assert core.model.size == len(training) and core.classify(query, 1).label == 'push'


def test_a_snapshot_never_changes_when_the_dataset_grows(training, queries, tmp_path):
    core = service(training, tmp_path)
    snapshot = core.model
    query = unlabelled(queries[1])
    core.confirm('wave', core.classify(query, 1).id)
    assert core.model is not snapshot and core.model.generation == snapshot.generation + 1
    assert snapshot.size == len(training) and len(snapshot.classifier) == len(training)
    assert snapshot.classifier.classify(query, 1).label == 'push'
    assert dict(snapshot.label_counts).get('wave') is None
    assert dict(core.model.label_counts)['wave'] == 1


def test_calls_during_updates_see_the_old_or_the_new_dataset(tmp_path):
    # Each query is learned under a new label while other threads classify the
    # queries with k = 1: once query i is learned, it is its own nearest neighbour.
    rng = np.random.default_rng(3)
    small = [random_demonstration(rng, n=20, label=label) for label in ('a', 'b', 'c') * 2]
    core = service(small, tmp_path)
    plain = [random_demonstration(rng, n=20, label='') for _ in range(4)]
    ids = [core.classify(demo).id for demo in plain]
    seen, errors = [], []
    start = threading.Barrier(len(plain) + 1)

    def classify_repeatedly(index):
        start.wait()
        for _ in range(5):
            seen.append((index, core.classify(plain[index], 1)))

    def confirm_all():
        start.wait()
        for index, answer_id in enumerate(ids):
            if not core.confirm(f'learned{index}', answer_id).success:
                errors.append(answer_id)

    threads = [threading.Thread(target=classify_repeatedly, args=(i,)) for i in range(len(plain))]
    threads.append(threading.Thread(target=confirm_all))
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors and core.model.size == len(small) + len(plain)
    learned = [Demonstration(d.samples, f'learned{i}', 'query') for i, d in enumerate(plain)]
    reference = {len(small) + j: KNeighborsDTW(k=1).fit(small + learned[:j])
                 for j in range(len(plain) + 1)}
    for index, answer in seen:
        # whichever dataset the call saw, its answer is exactly that dataset's
        expected = reference[answer.dataset_size].classify(plain[index], 1)
        assert answer.success and answer.label == expected.label
        assert answer.neighbours[0].distance == expected.neighbours[0].distance


def test_warm_up_works_with_and_without_demonstrations(training, tmp_path):
    assert service(training).warm_up(training[0]) >= 0
    assert service([], tmp_path).warm_up(None) >= 0


def test_load_datasets_reports_counts_problems_and_a_missing_dataset(training, tmp_path):
    main = tmp_path / 'main.csv'
    extra = tmp_path / 'extra.csv'
    write_dataset(str(main), training[:4])
    unlabelled_demo = Demonstration(training[4].samples, '')
    write_dataset(str(extra), [training[5], unlabelled_demo])
    with open(extra, 'a') as handle:
        handle.write('1,2,3,lift\n')
    loaded = load_datasets(str(main), [str(extra)])
    assert len(loaded.demonstrations) == 5 and loaded.unlabelled == 1
    assert len(loaded.problems) == 1 and f'{extra}:3' in str(loaded.problems[0])
    assert not loaded.missing_dataset
    summary = loaded.summary()
    assert f'{main} (4)' in summary and f'{extra} (1)' in summary
    assert 'push 2' in summary and 'skipped 1 malformed' in summary and 'ignored 1 unlabelled' in summary
    missing = load_datasets(str(tmp_path / 'new.csv'), [str(main)])
    assert missing.missing_dataset and len(missing.demonstrations) == 4
    with pytest.raises(ValueError, match='no such file'):
        load_datasets(str(main), [str(tmp_path / 'nowhere.csv')])
    with pytest.raises(ValueError, match='is a directory'):
        load_datasets(str(tmp_path))
