"""Few-shot draws: N distinct recordings per label, seeded, copies never on both sides."""
import numpy as np
import pytest

from lfd_actions.classify.classifier import KNeighborsDTW, content_key
from lfd_actions.classify.few_shot import draw_training, explain_miss, few_shot
from lfd_actions.classify.synthetic import make_dataset
from lfd_actions.dataset import Demonstration


@pytest.fixture(scope='module')
def pool():
    return [Demonstration(d.samples, d.label, f'pool:{i + 1}')
            for i, d in enumerate(make_dataset(per_label=4, seed=21))]


def test_draws_take_n_distinct_recordings_of_each_label_and_repeat_with_the_seed(pool):
    copy = Demonstration(pool[0].samples.copy(), pool[0].label, 'copy')
    with_copy = pool + [copy]
    draws = draw_training(with_copy, 2, draws=30, seed=4)
    assert draws == draw_training(with_copy, 2, draws=30, seed=4)
    assert draws != draw_training(with_copy, 2, draws=30, seed=5)
    for training in draws:
        labels = [with_copy[i].label for i in training]
        assert sorted(labels) == sorted(['lift', 'push', 'sweep', 'grasp'] * 2)
        assert len({content_key(with_copy[i]) for i in training}) == 8
        assert len(with_copy) - 1 not in training  # a copy stands for its first recording
    assert len({tuple(t) for t in draws}) > 10


def test_too_few_recordings_of_a_label_are_refused(pool):
    with pytest.raises(ValueError, match='lift has 4'):
        draw_training(pool, 5)
    with pytest.raises(ValueError, match='at least 1'):
        draw_training(pool, 0)


def test_each_draw_tests_on_the_rest_and_copies_stay_out(pool):
    copy = Demonstration(pool[1].samples.copy(), pool[1].label, 'copy')
    result = few_shot(lambda: KNeighborsDTW(), pool + [copy], 1, draws=5, seed=2)
    assert len(result.evaluations) == 5
    for evaluation, training in zip(result.evaluations, result.training):
        assert len(training) == 4
        tested = {o.demo.source for o in evaluation.outcomes}
        assert not tested & set(training)
        if pool[1].source in training:
            assert 'copy' not in tested
        assert evaluation.k == 1 and evaluation.automatic_k
    assert result.worst_accuracy <= result.mean_accuracy <= result.best_accuracy
    figures = result.as_json()
    assert figures['draws'] == 5 and figures['mean_accuracy'] == pytest.approx(
        np.mean([e.accuracy for e in result.evaluations]))
    assert sum(sum(row.values()) for row in figures['confusion'].values()) == figures['total']


def test_given_tests_leave_their_copies_out_of_the_pool(pool):
    tests = pool[:4]
    result = few_shot(lambda: KNeighborsDTW(), pool, 2, draws=3, tests=tests)
    assert result.left_out == 4
    assert all(e.total == 4 for e in result.evaluations)
    assert all(not set(t) & {d.source for d in tests} for t in result.training)


def test_a_miss_names_the_nearest_and_the_nearest_of_the_true_label(pool):
    classifier = KNeighborsDTW(k=1).fit([d for d in pool if d.label != 'sweep'][:3])
    sweep = next(d for d in pool if d.label == 'sweep')
    result = classifier.classify(sweep)
    from lfd_actions.classify.evaluation import Outcome
    text = explain_miss(classifier, Outcome(sweep, 'sweep', result))
    assert f'predicted {result.label}; nearest {result.label}' in text and 'no sweep stored' in text
    classifier.add(Demonstration(sweep.samples + 0.0, 'sweep', 'the sweep'))
    text = explain_miss(classifier, Outcome(pool[0], pool[0].label, classifier.classify(pool[0])))
    assert f'nearest {pool[0].label}:' in text and '(rank 1)' in text
