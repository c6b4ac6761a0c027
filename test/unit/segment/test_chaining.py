"""Chaining primitives into one recording: no jumps, truth by construction."""
import numpy as np
import pytest

from lfd_actions.classify.features import TOOL_VELOCITY, features_from_samples
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration
from lfd_actions.segment.chaining import chain, random_chains, trim_rest
from lfd_actions.segment.motion import analyse_motion


@pytest.fixture(scope='module')
def primitives():
    rng = np.random.default_rng(5)
    return [make_demonstration(label, rng) for label in ('lift', 'sweep', 'grasp', 'push')]


def steps(samples, columns):
    return np.abs(np.diff(samples[:, columns], axis=0))


def test_the_arm_never_jumps_at_a_join(primitives):
    made = chain(primitives, pauses=[0.0, 1.0, 0.0])
    samples = made.demo.samples
    inside = max(steps(p.samples, slice(25, 28)).max() for p in primitives)
    assert steps(samples, slice(25, 28)).max() <= 1.5 * inside      # tool position, m
    inside = max(steps(p.samples, slice(1, 19, 3)).max() for p in primitives)
    assert steps(samples, slice(1, 19, 3)).max() <= 1.5 * inside    # arm joints, rad
    inside = max(steps(p.samples, slice(2, 26, 3)).max() for p in primitives)
    assert steps(samples, slice(2, 26, 3)).max() <= 1.5 * inside    # joint velocities
    quaternions = samples[:, 28:32]
    dots = np.abs(np.sum(quaternions[1:] * quaternions[:-1], axis=1))
    assert dots.min() > 0.999                                        # orientation
    assert np.all(np.diff(made.demo.times) > 0)


def test_labels_parts_and_boundaries_come_from_the_construction(primitives):
    made = chain(primitives, pauses=[0.0, 1.0, 0.0])
    assert made.demo.label == 'lift|sweep|grasp|push'
    assert made.labels == ['lift', 'sweep', 'grasp', 'push']
    times = made.demo.times
    assert len(made.boundaries) == 3 and len(made.parts) == 4
    for (end_previous, start_next), (a, _), (_, b) in zip(made.boundaries, made.parts[1:],
                                                          made.parts[:-1]):
        assert end_previous == times[b - 1] and start_next == times[a]
    pause = made.boundaries[1][1] - made.boundaries[1][0]
    transition = made.boundaries[0][1] - made.boundaries[0][0]
    assert pause == pytest.approx(1.0 + transition, abs=0.05)


def test_each_part_looks_as_it_did_alone(primitives):
    made = chain(primitives)
    for original, (a, b) in zip(primitives, made.parts):
        alone = features_from_samples(original.samples)
        there = features_from_samples(made.demo.samples[a:b])
        # Rates divide by time steps, which a shift of the clock (1.5e9 s)
        # rounds differently: about 1e-7 s of 0.025.
        rates = np.zeros(alone.shape[1], dtype=bool)
        rates[TOOL_VELOCITY] = True
        assert there[:, ~rates] == pytest.approx(alone[:, ~rates], abs=1e-9)
        assert there[:, rates] == pytest.approx(alone[:, rates], rel=1e-4, abs=1e-6)


def test_a_part_moved_to_another_azimuth_turns_with_the_base(primitives):
    push = primitives[3]
    first = primitives[0].samples.copy()
    first[:, 26] *= -1.0  # a lift on the other side of the base
    made = chain([Demonstration(first, 'lift'), push])
    a, b = made.parts[1]
    moved = made.demo.samples[a:b, 25:28]
    start_angle = np.arctan2(moved[0, 1], moved[0, 0])
    travel = moved[-1] - moved[0]
    original = push.samples[-1, 25:28] - push.samples[0, 25:28]
    relative = np.arctan2(original[1], original[0]) - np.arctan2(push.samples[0, 26], push.samples[0, 25])
    assert np.arctan2(travel[1], travel[0]) - start_angle == pytest.approx(relative, abs=1e-6)
    assert abs(start_angle - np.arctan2(push.samples[0, 26], push.samples[0, 25])) > 1.0
    assert np.linalg.norm(travel) == pytest.approx(np.linalg.norm(original), rel=1e-6)


def test_a_stale_first_sample_is_dropped_before_joining(primitives):
    stale = primitives[1].samples.copy()
    stale = np.concatenate([stale[:1], stale])
    stale[0, 0] -= 30.0
    stale[0, 25:28] += 0.5
    made = chain([primitives[0], Demonstration(stale, 'sweep')])
    assert len(made.demo) == len(primitives[0]) + len(primitives[1]) + (
        made.parts[1][0] - made.parts[0][1])


def test_chaining_needs_single_labels_and_matching_pauses(primitives):
    with pytest.raises(ValueError, match='one label'):
        chain([Demonstration(primitives[0].samples, 'lift|push')])
    with pytest.raises(ValueError, match='pauses'):
        chain(primitives[:2], pauses=[1.0, 2.0])
    with pytest.raises(ValueError, match='nothing to chain'):
        chain([])


def test_trim_rest_cuts_the_rest_at_both_ends(primitives):
    lift = primitives[0]
    trimmed = trim_rest(lift)
    assert len(trimmed) < len(lift) and trimmed.label == 'lift'
    assert analyse_motion(trimmed).moving.mean() > 0.95
    assert analyse_motion(lift).moving.mean() < 0.9


def test_random_chains_are_seeded_and_repeat_labels_unless_told_not_to(primitives):
    first = random_chains(primitives, 5, 4, np.random.default_rng(1), repeats=False)
    second = random_chains(primitives, 5, 4, np.random.default_rng(1), repeats=False)
    assert [c.demo.label for c in first] == [c.demo.label for c in second]
    for made in first:
        assert all(a != b for a, b in zip(made.labels[:-1], made.labels[1:]))
        assert len(made.labels) == 4
    drawn = random_chains(primitives, 30, 3, np.random.default_rng(2))
    assert any(a == b for made in drawn for a, b in zip(made.labels[:-1], made.labels[1:]))
    assert all(len(made.sources) == 3 for made in drawn)
