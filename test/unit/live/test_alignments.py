"""The live alignments: the streaming kernel, incremental features, costs shared with -g."""
from dataclasses import replace
import numpy as np
import pytest

from helpers import primitive
from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.distance import DistanceWeights
from lfd_actions.classify.features import FeatureOptions, features_from_samples
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.live.alignments import Alignment, StoredSet, carried_end, start_features
from lfd_actions.segment.chaining import chain
from lfd_actions.segment.open_dtw import extend_columns, open_end_costs, stack_features
from lfd_actions.segment.options import SegmentationOptions
from lfd_actions.segment.segmentation import _label_costs


@pytest.fixture(scope='module')
def classifier():
    rng = np.random.default_rng(2016)
    return KNeighborsDTW().fit([primitive(label, rng) for label in ('lift', 'push', 'sweep', 'grasp') * 3])


def brute_prefix(stored, recording, weights, j, ratio):
    """min over stored prefixes of i + 1 rows within ``ratio`` of j + 1: cost and i."""
    best, where = np.inf, 0
    for i in range(stored.shape[0]):
        if (j + 1) <= ratio * (i + 1) and (i + 1) <= ratio * (j + 1):
            cost = open_end_costs(stored[:i + 1], recording, weights, j + 1)[j]
            if cost < best:
                best, where = cost, i
    return best, where


@pytest.mark.parametrize('ratio', [2.0, np.inf])
def test_extending_in_pieces_gives_every_prefix_its_cost(ratio):
    rng = np.random.default_rng(1)
    stored = [features_from_samples(make_demonstration(label, rng).samples[::8])
              for label in ('lift', 'push', 'grasp')]
    recording = features_from_samples(make_demonstration('sweep', rng).samples[::8])[:20]
    weights = DistanceWeights().as_array()
    features, lengths = stack_features(stored)
    columns = np.zeros(int(lengths.sum()))
    full = np.zeros((20, 3))
    prefix = np.zeros((20, 3))
    where = np.zeros((20, 3), dtype=np.int64)
    for a, b in ((0, 1), (1, 6), (6, 20)):
        extend_columns(features, lengths, columns, a, np.ascontiguousarray(recording[a:b]), weights,
                       ratio, full[a:b], prefix[a:b], where[a:b])
    for r, series in enumerate(stored):
        assert full[:, r] == pytest.approx(open_end_costs(series, recording, weights, 20), rel=1e-12)
        for j in (0, 3, 11, 19):
            cost, i = brute_prefix(series, recording, weights, j, ratio)
            assert prefix[j, r] == pytest.approx(cost, rel=1e-12)
            assert where[j, r] == i


@pytest.mark.parametrize('representation', ['travel', 'joints'])
def test_features_from_a_start_are_those_of_the_whole_computed_again(representation):
    rng = np.random.default_rng(2)
    samples = make_demonstration('sweep', rng).samples.copy()
    samples[:, 1] += np.linspace(0, 9.0, samples.shape[0])  # a joint that wraps past pi
    samples[:, 1] = (samples[:, 1] + np.pi) % (2 * np.pi) - np.pi
    options = FeatureOptions(representation=representation)
    incremental = start_features(samples[5], options)
    # The first piece is one sample: its rate comes from the sample after it.
    rows = np.vstack([incremental.rows(samples[a:b], samples[6])
                      for a, b in ((5, 6), (6, 30), (30, len(samples)))])
    expected = features_from_samples(samples[5:], replace(options, drop_stale_first=False))
    assert np.abs(rows - expected).max() < 1e-12


def test_a_stored_end_carried_to_a_start_elsewhere_keeps_its_direction():
    """A push taught at one azimuth, carried to a start a quarter turn round, goes outward there."""
    rng = np.random.default_rng(4)
    push = make_demonstration('push', rng).samples
    options = FeatureOptions()
    end = features_from_samples(push, options)[-1]
    start = push[0].copy()
    x, y = start[25], start[26]
    start[25], start[26] = -y, x                      # the same reach, 90 degrees round
    position, orientation = carried_end(start, end[16:19], end[19:23], options)
    taught = push[-1, 25:28] - push[0, 25:28]
    carried = position - start[25:28]
    turned = np.array([-taught[1], taught[0], taught[2]])
    assert np.linalg.norm(carried - turned) < 1e-9
    assert abs(np.linalg.norm(orientation) - 1.0) < 1e-12
    joints = FeatureOptions(representation='joints')
    end = features_from_samples(push, joints)[-1]
    position, _ = carried_end(start, end[16:19], end[19:23], joints)
    assert np.linalg.norm(position - start[25:28] - taught) < 1e-9


def test_a_part_costs_what_the_segmentation_charges_it(classifier):
    """The live recogniser and -g score a whole part alike: same table, same numbers."""
    rng = np.random.default_rng(9)
    demo = chain([primitive(label, rng) for label in ('lift', 'push', 'grasp')]).demo
    options = SegmentationOptions()
    nodes = [3, len(demo) // 3, len(demo) // 2, len(demo)]
    labels, table = _label_costs(classifier, demo, nodes, options, options.max_stretch)
    stored = StoredSet.of(classifier, options.search_stride)
    assert stored.labels == labels
    alignment = Alignment(stored, nodes[0], options.max_stretch, classifier.features)
    for stop in (nodes[1] + 1, nodes[2] - 2, len(demo)):  # in pieces, as samples come
        alignment.extend(demo.samples[:stop])
    for b in (1, 2, 3):
        if (0, b) in table:
            assert alignment.whole_cost(nodes[b]) == pytest.approx(table[(0, b)], rel=1e-9)


def test_a_lead_of_rest_goes_before_a_part_cut_in_mid_motion(classifier):
    rng = np.random.default_rng(3)
    demo = primitive('push', rng)
    stored = StoredSet.of(classifier, 1)
    plain = Alignment(stored, 4, 2.0, classifier.features)
    rested = Alignment(stored, 4, 2.0, classifier.features, lead=3)
    plain.extend(demo.samples)
    rested.extend(demo.samples)
    assert rested.rows == plain.rows + 3
    assert rested.samples == plain.samples + 3
    assert rested.whole_cost(len(demo)) is not None
    assert plain.travel == pytest.approx(rested.travel)
    assert plain.travel > 0.05
