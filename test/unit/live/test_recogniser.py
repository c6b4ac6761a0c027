"""The live recogniser: labels as samples come, the final partition, bounded work, bad input."""
import numpy as np
import pytest

import lfd_actions.live.alignments as alignments
from helpers import primitive
from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.dataset import Demonstration
from lfd_actions.live.evaluation import replay, score
from lfd_actions.live.options import LIVE_PARAMETERS, LiveOptions
from lfd_actions.live.recogniser import EMPTY_DATASET, IDLE, LiveRecogniser
from lfd_actions.segment.chaining import chain
from lfd_actions.segment.segmentation import segment_and_classify

LABELS = ('lift', 'push', 'sweep', 'grasp')


@pytest.fixture(scope='module')
def classifier():
    rng = np.random.default_rng(2016)
    return KNeighborsDTW().fit([primitive(label, rng) for label in LABELS * 4])


@pytest.fixture(scope='module')
def made():
    rng = np.random.default_rng(7)
    return chain([primitive(label, rng) for label in ('sweep', 'grasp', 'lift', 'push')],
                 pauses=[1.0, 0.0, 1.5])


def test_each_primitive_is_named_while_it_goes_on(classifier, made):
    result = replay(LiveRecogniser(classifier), made.demo)
    scores = score(result.timeline, made.demo, made.labels, made.boundaries)
    assert [s.label for s in scores] == made.labels
    right = sum(s.right for s in scores) / sum(s.span[1] - s.span[0] for s in scores)
    assert right > 0.8
    assert all(s.delay < 0.5 * (s.span[1] - s.span[0]) for s in scores)
    named = [state for state in result.timeline.states if not state.idle]
    assert named and all(0.0 <= s.progress <= 1.0 and 0.0 <= s.confidence <= 1.0 for s in named)
    assert np.mean([s.confidence for s in named]) > 0.5
    assert all(s.started <= s.stamp and s.predicted_position is not None for s in named)
    last = result.timeline.states[-1]
    assert [p.label for p in last.parts][:3] == made.labels[:3]


def test_the_final_partition_is_the_one_of_g(classifier, made):
    recogniser = LiveRecogniser(classifier)
    final = replay(recogniser, made.demo).final
    expected = segment_and_classify(classifier, made.demo)
    assert [(s.start, s.end, s.label) for s in final] == [(s.start, s.end, s.label) for s in expected]
    assert final.labels == made.labels


def test_an_update_costs_the_same_however_long_the_stream_has_run(classifier, monkeypatch):
    """Rows aligned per update stay bounded: the window does not grow with the recording."""
    rng = np.random.default_rng(6)
    sequence = [LABELS[i % 4] for i in range(12)]
    long = chain([primitive(label, rng) for label in sequence], pauses=[0.5, 0.0] * 5 + [0.5]).demo
    work = []
    original = alignments.extend_columns

    def counting(features, lengths, columns, done, rows, *rest):
        work[-1] += rows.shape[0] * features.shape[0]
        return original(features, lengths, columns, done, rows, *rest)

    monkeypatch.setattr(alignments, 'extend_columns', counting)
    recogniser = LiveRecogniser(classifier)
    live = recogniser.live
    for row in long.samples:
        recogniser.add(row)
        work.append(0)
        recogniser.update()
        tracker = recogniser._tracker
        assert len(tracker._starts) <= live.max_starts + 1
        if tracker._start is not None:
            oldest = min(tracker._starts)
            assert long.samples[len(work) - 1, 0] - long.samples[oldest, 0] <= \
                recogniser.options.max_segment + live.context
    # A new start is aligned over at most the latest context (the rest only
    # with the new rows): no update costs more than aligning every start
    # followed over the whole context, and the work does not grow.
    stored_rows = sum(len(p.features[::recogniser.options.search_stride]) for p in classifier.stored_)
    context_rows = live.context / 0.1 + 1
    assert max(work) <= (live.max_starts + 1) * context_rows * stored_rows
    third = len(work) // 3
    assert sum(work[-third:]) <= 1.5 * sum(work[:third])
    assert len(recogniser.update().parts) >= 8


def test_out_of_order_repeated_and_non_finite_samples_are_dropped(classifier, made):
    recogniser = LiveRecogniser(classifier)
    rows = made.demo.samples
    assert recogniser.add(rows[0]) == ''
    assert recogniser.add(rows[1]) == ''
    assert 'out of order or repeated' in recogniser.add(rows[1])
    assert 'out of order or repeated' in recogniser.add(rows[0])
    bad = rows[2].copy()
    bad[5] = np.nan
    assert 'NaN' in recogniser.add(bad)
    assert 'values' in recogniser.add(rows[2][:10])
    assert recogniser.update().samples == 2


def test_a_gap_ends_the_part_and_starts_afresh(classifier, made):
    recogniser = LiveRecogniser(classifier)
    rows = made.demo.samples
    half = len(rows) // 3
    for row in rows[:half]:
        recogniser.add(row)
        recogniser.update()
    later = rows[half].copy()
    later[0] += 5.0
    assert recogniser.add(later) == ''
    state = recogniser.update()
    assert state.idle and 'gap of 5' in state.reason and state.samples == 1
    assert state.parts == ()


def test_an_empty_dataset_is_idle_with_the_reason_until_one_is_stored(classifier, made):
    empty = KNeighborsDTW().fit([])
    recogniser = LiveRecogniser(empty)
    for row in made.demo.samples[:60]:
        recogniser.add(row)
    state = recogniser.update()
    assert state.idle and state.reason == EMPTY_DATASET
    assert recogniser.finish().note == EMPTY_DATASET
    recogniser.use(classifier)
    labels = set()
    for row in made.demo.samples[60:]:
        recogniser.add(row)
        labels.add(recogniser.update().label)
    assert labels - {IDLE}


def test_a_part_is_first_named_only_when_its_label_leads(classifier):
    """A near tie between two labels' nearest beginnings (the rest before a motion) names nothing yet."""
    from types import SimpleNamespace

    from lfd_actions.live.online import Decision
    tracker = LiveRecogniser(classifier)._tracker
    stored = tracker.stored
    lift, push = stored.labels.index('lift'), stored.labels.index('push')

    def part(push_distance, travel=0.05):
        prefix = np.where(stored.label_of == lift, 1.0,
                          np.where(stored.label_of == push, push_distance, 2.0))
        return SimpleNamespace(travel=travel, prefix=prefix)

    named = Decision('lift', 1.0)
    assert not tracker._first_name(part(1.0), named, -1)       # a tie
    assert not tracker._first_name(part(1.01), named, -1)      # within first_margin (2%)
    assert tracker._first_name(part(1.05), named, -1)
    assert tracker._first_name(part(1.0), named, push)         # the rival may not be its label
    assert not tracker._first_name(part(1.05, travel=0.003), named, -1)  # moved too little
    assert not tracker._first_name(part(1.05), Decision('lift', 0.34), -1)


def test_options_are_checked_and_tabled():
    with pytest.raises(ValueError, match='max_gap'):
        LiveOptions(max_gap=0.0)
    with pytest.raises(ValueError, match='integer'):
        LiveOptions(max_starts=2.5)
    with pytest.raises(ValueError, match='at most 1'):
        LiveOptions(done_progress=1.5)
    assert {p.name: p.default for p in LIVE_PARAMETERS} == LiveOptions().__dict__


def test_docs_document_the_live_settings_with_the_codes_defaults():
    from docs_tables import table_in
    from lfd_actions.parameters import readme_table
    assert table_in('live.md', 'live-parameters') == readme_table(LIVE_PARAMETERS)


def test_a_silent_stream_ends_the_part(classifier, made):
    recogniser = LiveRecogniser(classifier)
    for row in made.demo.samples[:80]:
        recogniser.add(row)
        recogniser.update(row[0])
    last = made.demo.samples[79, 0]
    assert recogniser.update(last + 0.5).samples == 80
    state = recogniser.update(last + 2.0)
    assert state.idle and 'no samples for 2.0 s' in state.reason and state.samples == 0


def test_a_faster_stream_is_thinned_to_the_stored_rate(classifier, made):
    """The stored primitives are at 10 Hz here: a 40 Hz stream keeps every fourth sample or so."""
    recogniser = LiveRecogniser(classifier)
    rows = made.demo.samples[:40]
    for a, b in zip(rows[:-1], rows[1:]):
        for u in np.linspace(0.0, 1.0, 4, endpoint=False):
            assert recogniser.add(a + u * (b - a)) == ''
    kept = recogniser.samples
    assert 39 <= len(kept) <= 40
    assert np.diff(kept[:, 0]).min() >= 0.9 * 0.1 - 1e-9


def test_after_a_pause_the_next_motion_may_take_the_label_the_one_before_was_cut_as(classifier):
    """A motion no stored primitive matches whole (a third of a sweep, as an approach to a start
    pose is), a pause too short to end it, then a push: the cut before the push takes the first
    motion for a whole push, and only parts that touch are kept apart in label."""
    rng = np.random.default_rng(1)
    sweep, push = primitive('sweep', rng), primitive('push', rng)
    approach = Demonstration(sweep.samples[:int(0.4 * len(sweep))].copy(), 'sweep', 'synthetic')
    made = chain([approach, push], pauses=[1.0])
    result = replay(LiveRecogniser(classifier), made.demo)
    scores = score(result.timeline, made.demo, made.labels, made.boundaries)
    assert [s.label for s in scores] == ['sweep', 'push']
    assert scores[1].delay < 0.5 * (scores[1].span[1] - scores[1].span[0]), 'the push was not named'


def test_the_label_on_show_gives_way_when_the_part_may_not_have_it(classifier):
    """A part shown as a label it may no longer have (it touches a part of that label) is renamed."""
    from types import SimpleNamespace

    from lfd_actions.live.alignments import nearest
    tracker = LiveRecogniser(classifier)._tracker
    stored = tracker.stored
    lift, push = stored.labels.index('lift'), stored.labels.index('push')
    prefix = np.where(stored.label_of == lift, 1.0, np.where(stored.label_of == push, 1.05, 2.0))
    part = SimpleNamespace(start=5, prefix=prefix, where=np.zeros(len(stored), dtype=np.int64),
                           nearest=lambda k, exclude=-1: nearest(prefix, k, stored.label_of, exclude))
    tracker._shown[5] = 'lift'
    assert tracker._named(part, -1).label == 'lift'
    assert tracker._named(part, lift).label == 'push'
