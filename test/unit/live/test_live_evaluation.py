"""Scoring a live label timeline against true primitives, on timelines made by hand."""
import numpy as np
import pytest

from lfd_actions.dataset import Demonstration
from lfd_actions.live.evaluation import LiveSummary, Timeline, score, true_primitives
from lfd_actions.live.stored import FileWatch, load
from lfd_actions.dataset import append_demonstration


def still_and_moving(times, moving_spans):
    """A recording whose tool moves sideways at 0.1 m/s inside ``moving_spans`` (s)."""
    n = times.shape[0]
    velocity = np.zeros(n)
    for a, b in moving_spans:
        velocity[(times >= a) & (times < b)] = 0.1
    tool = np.zeros((n, 3))
    tool[:, 1] = np.concatenate([[0.0], np.cumsum(velocity[:-1] * np.diff(times))])
    samples = np.zeros((n, 32))
    samples[:, 0] = times
    samples[:, 25:28] = tool + [0.3, 0.0, 0.4]
    samples[:, 31] = 1.0
    return Demonstration(samples, 'lift|push')


@pytest.fixture
def demo():
    # lift moves 1..4 s, boundary 4.5..5, push moves 5.5..9 s, recording 0..10 s
    return still_and_moving(np.arange(0.0, 10.0, 0.025), [(1.0, 4.0), (5.5, 9.0)])


BOUNDARIES = [(4.5, 5.0)]


def timeline(*pieces):
    times = np.array([t for t, _ in pieces])
    return Timeline(times, [label for _, label in pieces], [])


def test_true_primitives_run_between_the_boundaries(demo):
    assert true_primitives(demo, ['lift', 'push'], BOUNDARIES) == [
        ('lift', 0.0, 4.5), ('push', 5.0, pytest.approx(9.975))]
    assert true_primitives(demo, ['lift'], BOUNDARIES) == []


def test_a_timeline_named_at_once_scores_everything(demo):
    scores = score(timeline((0.0, 'idle'), (0.9, 'lift'), (4.6, 'idle'), (5.4, 'push')), demo,
                   ['lift', 'push'], BOUNDARIES)
    summary = LiveSummary(scores, [0.001] * 10).as_json()
    assert summary['frame_accuracy'] == pytest.approx(1.0)
    assert summary['median_delay'] == pytest.approx(0.0, abs=0.05)
    assert summary['early_fraction'] == 1.0 and summary['flips_per_primitive'] == 0.0
    assert summary['update_ms_p95'] == pytest.approx(1.0)
    # Rest inside a true primitive counts only in the _all figures: idle there is wrong.
    assert summary['frame_accuracy_all'] == pytest.approx((3.6 + 4.575) / (4.5 + 4.975), abs=0.01)


def test_delay_flips_and_a_primitive_never_named(demo):
    # lift: wrong (push) from 1.0, right from 2.0 on, a blip of sweep at 3.0 for 0.2 s
    # push: never named (lift throughout)
    line = timeline((0.0, 'idle'), (1.0, 'push'), (2.0, 'lift'), (3.0, 'sweep'), (3.2, 'lift'),
                    (5.2, 'lift'))
    lift, push = score(line, demo, ['lift', 'push'], BOUNDARIES)
    span = lift.span[1] - lift.span[0]
    assert lift.span[0] == pytest.approx(1.0, abs=0.1)
    assert lift.delay == pytest.approx(1.0, abs=0.1)          # from 2.0: 3.0 - 2.0 >= 0.5 s held
    assert lift.right == pytest.approx(span - 1.0 - 0.2, abs=0.1)
    assert lift.flips == 4 - 1  # idle->push->lift->sweep->lift: all but the first change to lift
    assert lift.early                                           # 2.0 < 2.5, half-way
    assert push.delay == pytest.approx(push.span[1] - push.span[0])
    assert push.right == 0.0 and push.flips == 0 and not push.early


def test_a_watched_file_tells_when_it_changed(tmp_path, demo):
    path = str(tmp_path / 'stored.csv')
    watch = FileWatch(path)
    assert not watch.changed()
    loaded = load(path)
    assert loaded.missing and loaded.demonstrations == []
    append_demonstration(path, Demonstration(demo.samples[:40], 'lift'))
    assert watch.changed() and not watch.changed()
    assert [d.label for d in load(path).demonstrations] == ['lift']
    assert 'lift 1' in load(path).summary()
