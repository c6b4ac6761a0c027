"""Repeats and grasps: two parts of one label where the arm rests between them, one
part where it never does, and a grasp (open, hold, close) always one part."""
import pytest

from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.synthetic import FINGERS_CLOSED, FINGERS_OPEN
from lfd_actions.segment.motion import analyse_motion
from lfd_actions.segment.options import SegmentationOptions
from lfd_actions.segment.segmentation import segment_and_classify

from motion_recordings import FORWARD, OPENING, STILL, UP, grasp, lift, recording, stored_primitives


@pytest.fixture(scope='module')
def classifier():
    return KNeighborsDTW().fit(stored_primitives())


def labels(classifier, pieces, **options):
    demo = recording([(0.5, STILL, 0)] + pieces + [(0.5, STILL, 0)], noise=0.0001, seed=99)
    return segment_and_classify(classifier, demo, SegmentationOptions(**options)).labels


def test_two_lifts_with_a_pause_between_are_two_parts(classifier):
    pieces = [lift(), (0.8, STILL, 0), lift()]
    assert labels(classifier, pieces) == ['lift', 'lift']
    # The old rule, kept as an option: neighbours never share a label.
    found = labels(classifier, pieces, allow_repeats=False)
    assert all(a != b for a, b in zip(found[:-1], found[1:]))


def test_two_lifts_with_an_instant_of_rest_between_are_two_parts(classifier):
    # The stick let go and pushed again: the arm stops for 0.1 s, no pause.
    demo = recording([(0.5, STILL, 0), lift(), (0.1, STILL, 0), lift(), (0.5, STILL, 0)],
                     noise=0.0001, seed=99)
    motion = analyse_motion(demo)
    assert motion.pauses == []
    assert any(abs(stop - 100) <= 4 for stop in motion.stops)
    assert segment_and_classify(classifier, demo).labels == ['lift', 'lift']


def test_a_lift_that_slows_without_stopping_is_one_part(classifier):
    # As long as two lifts, but the arm never comes to rest: one lift.
    demo = recording([(0.5, STILL, 0), lift(), (0.3, UP * 0.3, 0), lift(), (0.5, STILL, 0)],
                     noise=0.0001, seed=99)
    motion = analyse_motion(demo)
    assert motion.pauses == [] and motion.stops == []
    assert segment_and_classify(classifier, demo).labels == ['lift']


def test_a_grasp_with_a_long_hold_stays_one_part(classifier):
    # Held open four and fifteen times as long as any stored grasp; the second so long that the
    # whole is more than max_stretch times any stored grasp: still one grasp.
    assert labels(classifier, grasp(hold=2.5)) == ['grasp']
    assert labels(classifier, grasp(hold=9.0)) == ['grasp']


def test_two_grasps_in_a_row_are_two_parts(classifier):
    assert labels(classifier, grasp() + [(0.8, STILL, 0)] + grasp()) == ['grasp', 'grasp']


def test_a_grasp_between_arm_motions_is_one_part(classifier):
    assert labels(classifier, [lift()] + grasp(hold=9.0) + [(2.0, FORWARD, 0)]) == \
        ['lift', 'grasp', 'push']


def test_opening_and_closing_with_an_arm_motion_between_are_no_grasp():
    rest = [(0.5, STILL, 0)]
    demo = recording(rest + [(0.8, STILL, OPENING), lift(), (0.8, STILL, -OPENING)] + rest)
    assert analyse_motion(demo).grasps == []
    together = recording(rest + grasp() + rest)
    assert len(analyse_motion(together).grasps) == 1


def test_a_closing_alone_then_a_grasp_are_two_parts(classifier):
    # The recording starts with the hand open: it closes (the end of a grasp), then a whole grasp.
    demo = recording([(0.5, STILL, 0), (0.8, STILL, -OPENING), (0.8, STILL, 0)] + grasp()
                     + [(0.5, STILL, 0)], noise=0.0001, seed=99)
    demo.samples[:, 19:25:3] += FINGERS_OPEN - FINGERS_CLOSED   # the hand starts open
    motion = analyse_motion(demo)
    assert len(motion.grasps) == 1 and motion.grasps[0][0] > 60
    assert [c for c in motion.candidates if 60 <= c <= motion.grasps[0][0]]


def test_two_grasps_with_no_rest_between_are_two_parts(classifier):
    # A grasp's end is a boundary even where the hand opens again at once (no pause, no stop).
    assert labels(classifier, grasp() + grasp()) == ['grasp', 'grasp']
    assert labels(classifier, grasp() + [(0.1, STILL, 0)] + grasp()) == ['grasp', 'grasp']


def test_a_finger_motion_that_turns_back_is_two_motions():
    # The hand closes and opens again at once: a closing, then an opening.
    demo = recording([(0.5, STILL, 0), (0.8, STILL, OPENING), (0.6, STILL, 0), (0.8, STILL, -OPENING),
                      (0.8, STILL, OPENING), (0.6, STILL, 0), (0.8, STILL, -OPENING), (0.5, STILL, 0)])
    motion = analyse_motion(demo)
    assert len(motion.grasps) == 2
    (_, first_end), (second_start, _) = motion.grasps
    assert abs(first_end - 108) <= 4 and first_end <= second_start
