"""Segmentation: boundary proposals on signals with known change points, the
joint segment-and-label search, its limits, no-motion input, determinism."""
import numpy as np
import pytest

from helpers import primitive
from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.distance import DistanceWeights, cost_matrix
from lfd_actions.classify.dtw import dtw_reference
from lfd_actions.classify.features import FeatureOptions, features_from_samples
from lfd_actions.classify.synthetic import FINGERS_CLOSED, FINGERS_OPEN, make_demonstration
from lfd_actions.dataset import Demonstration
from lfd_actions.parameters import resolve
from lfd_actions.segment.chaining import chain, trim_rest
from lfd_actions.segment.motion import analyse_motion, hysteresis, runs, window_speed
from lfd_actions.segment.open_dtw import (open_end_costs, open_end_costs_slope, open_end_distances,
                                          stack_features)
from lfd_actions.segment.options import SEGMENTATION_PARAMETERS, SegmentationOptions
from lfd_actions.segment.segmentation import Segmentation, _label_costs, segment_and_classify

from motion_recordings import FORWARD, RATE, SIDE, STILL, UP, recording


def near(found, expected, samples):
    return any(abs(f - expected) <= samples for f in found)


# ---------------------------------------------------------------------------
# Motion analysis and proposals


def test_hysteresis_needs_the_high_threshold_to_start_and_the_low_one_to_stop():
    high = np.array([0, 0, 1, 0, 0, 0, 0, 1, 0], dtype=bool)
    low = np.array([1, 0, 1, 1, 1, 0, 0, 1, 1], dtype=bool)
    assert hysteresis(high, low).tolist() == [False, False, True, True, True, False, False, True, True]


def test_runs_cover_the_mask():
    assert runs(np.array([1, 1, 0, 1], dtype=bool)) == [(0, 2, True), (2, 3, False), (3, 4, True)]
    assert runs(np.zeros(0, dtype=bool)) == []


def test_window_speed_of_a_steady_motion_is_its_speed():
    times = np.arange(20) / RATE
    positions = np.outer(times, [0.03, 0.04, 0.0])
    assert np.allclose(window_speed(positions, times, 3), 0.05)


@pytest.mark.parametrize('noise', [0.0, 0.0005])
def test_pauses_are_found_where_the_motion_stops(noise):
    demo = recording([(1.0, STILL, 0), (2.0, UP, 0), (1.0, STILL, 0), (2.0, FORWARD, 0),
                      (1.0, STILL, 0)], noise=noise)
    motion = analyse_motion(demo)
    assert len(motion.pauses) == 1
    start, stop = motion.pauses[0]
    # the motion stops at 3 s and starts again at 4 s (120 and 160 samples)
    assert abs(start - 120) <= 4 and abs(stop - 160) <= 4
    assert near(motion.candidates, 120, 4) and near(motion.candidates, 160, 4)
    assert not motion.moving[:30].any() and motion.moving[50:110].all()


def test_a_turn_without_a_stop_is_a_candidate():
    # up for 2 s, then straight on sideways at the same speed: no pause, a 90 degree turn
    demo = recording([(0.5, STILL, 0), (2.0, UP, 0), (2.0, SIDE, 0), (0.5, STILL, 0)])
    motion = analyse_motion(demo)
    assert motion.pauses == []
    assert near(motion.candidates, 100, 6)


def test_a_dip_in_speed_is_a_candidate():
    # forward, slow down to 30% for 0.3 s, forward again: no turn, no pause
    demo = recording([(0.5, STILL, 0), (2.0, FORWARD, 0), (0.3, FORWARD * 0.3, 0),
                      (2.0, FORWARD, 0), (0.5, STILL, 0)])
    motion = analyse_motion(demo)
    assert motion.pauses == []
    assert near(motion.candidates, 106, 8)


def test_gripper_changes_are_candidates():
    rate = (FINGERS_OPEN - FINGERS_CLOSED) / 1.0
    # The hand opens, the arm lifts, the hand closes: no grasp, every change a candidate.
    demo = recording([(1.0, STILL, 0), (1.0, STILL, rate), (1.0, UP, 0), (1.0, STILL, -rate),
                      (1.0, STILL, 0)])
    motion = analyse_motion(demo)
    assert motion.grasps == []
    for change in (40, 80, 120, 160):
        assert near(motion.candidates, change, 4), change


def test_a_grasp_is_one_event_never_cut_inside():
    # The hand opens, holds open with the arm still, and closes: one grasp.
    rate = (FINGERS_OPEN - FINGERS_CLOSED) / 1.0
    demo = recording([(1.0, STILL, 0), (1.0, STILL, rate), (1.0, STILL, 0), (1.0, STILL, -rate),
                      (1.0, STILL, 0)])
    motion = analyse_motion(demo)
    assert len(motion.grasps) == 1
    start, stop = motion.grasps[0]
    assert abs(start - 40) <= 4 and abs(stop - 160) <= 4
    assert near(motion.candidates, 40, 4) and near(motion.candidates, 160, 4)
    assert not [c for c in motion.candidates if start < c < stop]


def test_two_grasps_in_a_row_stay_two_events():
    rate = (FINGERS_OPEN - FINGERS_CLOSED) / 1.0
    grasp = [(0.8, STILL, rate), (0.6, STILL, 0), (0.8, STILL, -rate)]
    demo = recording([(1.0, STILL, 0)] + grasp + [(0.6, STILL, 0)] + grasp + [(1.0, STILL, 0)])
    motion = analyse_motion(demo)
    assert len(motion.grasps) == 2
    (_, first_end), (second_start, _) = motion.grasps
    between = [c for c in motion.candidates if first_end <= c <= second_start]
    assert between and set(between) <= set(motion.rest_candidates)


def test_short_motions_and_short_pauses_do_not_count():
    blip = recording([(1.0, STILL, 0), (0.1, UP, 0), (1.0, STILL, 0)])
    assert not analyse_motion(blip).moving.any()
    hesitation = recording([(0.5, STILL, 0), (1.0, UP, 0), (0.15, STILL, 0), (1.0, UP, 0),
                            (0.5, STILL, 0)])
    motion = analyse_motion(hesitation)
    assert motion.pauses == []
    assert motion.moving[30:80].all()


def test_a_stale_first_sample_is_skipped():
    demo = recording([(1.0, STILL, 0), (2.0, UP, 0), (1.0, STILL, 0)], stale=True)
    motion = analyse_motion(demo)
    assert motion.first == 1
    assert not motion.moving[0] and motion.tool_speed[0] == 0.0


# ---------------------------------------------------------------------------
# Open-ended DTW equals the classifier's distance


def test_open_end_costs_equal_dtw_of_every_prefix():
    rng = np.random.default_rng(3)
    stored = features_from_samples(make_demonstration('lift', rng).samples)[:30]
    query = features_from_samples(make_demonstration('push', rng).samples)[:40]
    weights = DistanceWeights().as_array()
    costs = open_end_costs(stored, query, weights, 40)
    for e in (1, 7, 25, 40):
        assert costs[e - 1] == pytest.approx(dtw_reference(query[:e], stored), rel=1e-9)


def slope_reference(stored, recording):
    """Sakoe-Chiba P=1 over the full matrix, in plain numpy: the last row."""
    local = cost_matrix(stored, recording)
    m, n = local.shape
    total = np.full((m, n), np.inf)
    total[0, 0] = 2 * local[0, 0]
    for i in range(1, m):
        for j in range(1, n):
            steps = [total[i - 1, j - 1] + 2 * local[i, j]]
            if j >= 2:
                steps.append(total[i - 1, j - 2] + 2 * local[i, j - 1] + local[i, j])
            if i >= 2:
                steps.append(total[i - 2, j - 1] + 2 * local[i - 1, j] + local[i, j])
            total[i, j] = min(steps)
    return total[m - 1]


def test_slope_constrained_open_end_costs_match_the_reference():
    rng = np.random.default_rng(6)
    stored = features_from_samples(make_demonstration('lift', rng).samples)[:20]
    query = features_from_samples(make_demonstration('sweep', rng).samples)[:50]
    costs = open_end_costs_slope(stored, query, DistanceWeights().as_array(), 50)
    expected = slope_reference(stored, query)
    assert np.array_equal(np.isfinite(costs), np.isfinite(expected))
    # reachable last columns: from (m - 1) / 2 to 2 (m - 1), m = 20
    assert np.flatnonzero(np.isfinite(costs))[[0, -1]].tolist() == [10, 38]
    finite = np.isfinite(expected)
    assert costs[finite] == pytest.approx(expected[finite], rel=1e-9)


def test_open_end_sample_cost_is_the_distance_of_distance_py():
    rng = np.random.default_rng(4)
    a = features_from_samples(make_demonstration('sweep', rng).samples)[:1]
    b = features_from_samples(make_demonstration('grasp', rng).samples)[:1]
    b[0, 0] += 7.0  # a joint angle more than pi away: the wrapped difference counts
    weights = DistanceWeights().as_array()
    assert open_end_costs(b, a, weights, 1)[0] == pytest.approx(cost_matrix(a, b)[0, 0], rel=1e-12)


@pytest.fixture(scope='module')
def classifier():
    rng = np.random.default_rng(2016)
    train = [primitive(label, rng) for label in ('lift', 'push', 'sweep', 'grasp') * 6]
    return KNeighborsDTW().fit(train)


def test_open_end_distances_are_the_classifiers_for_a_part_featurised_from_its_start(classifier):
    rng = np.random.default_rng(8)
    demo = chain([primitive(label, rng) for label in ('push', 'lift')]).demo
    start = 30
    options = FeatureOptions(drop_stale_first=False)
    rows = features_from_samples(demo.samples[start:], options)
    stacked, lengths = stack_features([p.features for p in classifier.stored_])
    distances = open_end_distances(stacked, lengths, rows, classifier.weights.as_array(),
                                   rows.shape[0], np.inf)
    for end in (start + 10, (start + len(demo)) // 2, len(demo)):
        part = classifier.prepare(demo.sliced(start, end))
        expected = [classifier.distance(part, s) for s in classifier.stored_]
        assert distances[:, end - start - 1] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize('part_cost', ['raw', 'per_sample'])
def test_a_part_costs_its_distance_times_the_lengths_its_part_cost_names(classifier, part_cost):
    rng = np.random.default_rng(9)
    demo = chain([primitive(label, rng) for label in ('lift', 'push')]).demo
    nodes = [0, len(demo) // 2, len(demo)]
    options = SegmentationOptions(part_cost=part_cost, search_stride=1)
    labels, table = _label_costs(classifier, demo, nodes, options, np.inf)
    for a, b in ((0, 1), (0, 2), (1, 2)):
        part = classifier.prepare(demo.sliced(nodes[a], nodes[b]))
        n = nodes[b] - nodes[a]
        for label, cost in zip(labels, table[(a, b)]):
            expected = min(classifier.distance(part, s) * (n + (len(s) if part_cost == 'raw' else n))
                           for s in classifier.stored_ if s.demo.label == label)
            assert cost == pytest.approx(expected, rel=1e-9)


# ---------------------------------------------------------------------------
# Segment and classify


def test_a_chain_of_primitives_is_segmented_and_named(classifier):
    rng = np.random.default_rng(11)
    made = chain([primitive(label, rng) for label in ('lift', 'grasp', 'sweep')],
                 pauses=[1.0, 1.0])
    # the premise: cut where they were joined, the parts are classified right
    assert [classifier.classify(made.demo.sliced(a, b)).label for a, b in made.parts] \
        == ['lift', 'grasp', 'sweep']
    result = segment_and_classify(classifier, made.demo)
    assert result.labels == ['lift', 'grasp', 'sweep']
    assert result.note == ''
    for (lo, hi), (end, start) in zip(made.boundaries, result.boundaries):
        assert lo - 0.5 <= start and end <= hi + 0.5
    for segment in result:
        assert 0 < segment.confidence <= 1 and segment.start < segment.end
        assert segment.start_time == made.demo.times[segment.start]
        assert segment.end_time == made.demo.times[segment.end - 1]


def test_segmentation_is_deterministic(classifier):
    rng = np.random.default_rng(12)
    made = chain([primitive(label, rng) for label in ('push', 'lift', 'grasp')])
    first = segment_and_classify(classifier, made.demo)
    second = segment_and_classify(classifier, made.demo)
    assert first.segments == second.segments


def test_no_movement_gives_zero_segments_and_says_so(classifier):
    demo = recording([(3.0, STILL, 0)], noise=0.0002)
    result = segment_and_classify(classifier, demo)
    assert isinstance(result, Segmentation) and len(result) == 0
    assert 'no movement' in result.note


def test_a_single_sample_gives_zero_segments(classifier):
    demo = recording([(1.0, UP, 0)])
    result = segment_and_classify(classifier, demo.sliced(0, 1))
    assert len(result) == 0 and 'too short' in result.note


def test_parts_respect_the_minimum_length_and_the_maximum_count(classifier):
    rng = np.random.default_rng(13)
    made = chain([primitive(label, rng) for label in ('sweep', 'push', 'lift', 'grasp')])
    long_parts = segment_and_classify(classifier, made.demo, SegmentationOptions(min_segment=3.0))
    assert all(s.end_time - s.start_time >= 3.0 - 1e-9 for s in long_parts)
    one = segment_and_classify(classifier, made.demo, SegmentationOptions(max_segments=1))
    assert len(one) == 1
    two = segment_and_classify(classifier, made.demo, SegmentationOptions(max_segments=2))
    assert 1 <= len(two) <= 2


def test_a_recording_shorter_than_the_minimum_part_is_one_part(classifier):
    rng = np.random.default_rng(14)
    demo = primitive('push', rng)
    result = segment_and_classify(classifier, demo, SegmentationOptions(min_segment=60.0,
                                                                        max_segment=60.0))
    assert len(result) == 1


def test_motion_method_cuts_at_pauses(classifier):
    rng = np.random.default_rng(15)
    made = chain([primitive(label, rng) for label in ('lift', 'push')], pauses=[1.5])
    result = segment_and_classify(classifier, made.demo, SegmentationOptions(method='motion'))
    assert len(result) == 2


def test_empty_classifier_and_bad_values_are_refused(classifier):
    with pytest.raises(ValueError, match='empty'):
        segment_and_classify(KNeighborsDTW(), recording([(1.0, UP, 0)]))
    demo = recording([(1.0, UP, 0)])
    demo.samples[3, 26] = np.nan
    with pytest.raises(ValueError, match='NaN'):
        segment_and_classify(classifier, demo)


@pytest.mark.parametrize('field, value, message', [
    ('tool_speed_stop', 0.5, 'tool_speed_start must be'),
    ('min_segment', -1.0, 'min_segment must be'),
    ('max_segments', 0, 'max_segments must be'),
    ('max_stretch', 0.5, 'max_stretch must be'),
    ('method', 'magic', 'method must be'),
    ('part_cost', 'mean', 'part_cost must be'),
    ('speed_window', 0.0, 'speed_window must be'),
])
def test_options_are_checked(field, value, message):
    with pytest.raises(ValueError, match=message):
        SegmentationOptions(**{field: value})


def test_parameter_table_gives_the_options_defaults():
    values = resolve(SEGMENTATION_PARAMETERS, lambda name, default: default)
    assert SegmentationOptions.from_parameters(values) == SegmentationOptions()
    assert {p.name for p in SEGMENTATION_PARAMETERS} == set(SegmentationOptions().__dataclass_fields__)


def test_trim_rest_keeps_the_motion():
    demo = recording([(1.0, STILL, 0), (2.0, UP, 0), (1.0, STILL, 0)])
    trimmed = trim_rest(demo)
    assert abs(len(trimmed) - 80) <= 6
    assert analyse_motion(trimmed).moving[2:-2].all()


def test_docs_document_the_parameters_with_the_codes_defaults():
    from docs_tables import table_in
    from lfd_actions.parameters import readme_table
    assert table_in('segmentation.md', 'segmentation-parameters') == readme_table(SEGMENTATION_PARAMETERS)


@pytest.mark.parametrize('settings', [{'method': 'bins'}, {'band': 0.3}])
def test_other_classifier_settings_score_parts_one_by_one(settings):
    rng = np.random.default_rng(17)
    stored = KNeighborsDTW(**settings).fit([primitive(label, rng) for label in
                                            ('lift', 'push', 'sweep', 'grasp') * 3])
    made = chain([primitive(label, rng) for label in ('grasp', 'lift')], pauses=[1.0])
    result = segment_and_classify(stored, made.demo)
    assert 1 <= len(result) <= 2 and result.note == ''


@pytest.mark.parametrize('length', [2, 3, 5, 12, 80])
@pytest.mark.parametrize('method', ['joint', 'motion'])
def test_every_input_gets_a_result(classifier, length, method):
    rng = np.random.default_rng(length)
    samples = rng.normal(size=(length, 32))
    samples[:, 0] = 1.5e9 + np.cumsum(rng.uniform(0.01, 0.5, size=length))
    samples[:, 28:32] /= np.linalg.norm(samples[:, 28:32], axis=1, keepdims=True)
    options = SegmentationOptions(method=method, min_segment=0.0)
    result = segment_and_classify(classifier, Demonstration(samples), options)
    assert len(result) > 0 or result.note
    for segment in result:
        assert segment.end - segment.start >= 2


def test_the_vote_takes_k_neighbours_when_asked(classifier):
    rng = np.random.default_rng(18)
    made = chain([primitive(label, rng) for label in ('push', 'grasp')], pauses=[1.0])
    assert all(s.confidence == 1.0 for s in segment_and_classify(classifier, made.demo, k=1))
    # every stored primitive voting: six of each label, so no part is unanimous
    everyone = segment_and_classify(classifier, made.demo, k=len(classifier))
    assert everyone.segments and all(s.confidence < 1.0 for s in everyone)
