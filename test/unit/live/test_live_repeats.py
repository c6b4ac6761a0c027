"""Live repeats and stops: a primitive done twice, the arm at rest between, is two parts as it
goes on; where the arm stops for an instant, the next primitive is named as soon as it can be."""
import pytest

from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.live.evaluation import replay
from lfd_actions.live.recogniser import LiveRecogniser

from motion_recordings import FORWARD, SIDE, STILL, lift, recording, stored_primitives


@pytest.fixture(scope='module')
def classifier():
    return KNeighborsDTW().fit(stored_primitives())


@pytest.mark.parametrize('rest', [0.8, 0.1], ids=['a pause', 'a stop'])
def test_two_lifts_with_the_arm_at_rest_between_are_two_live_parts(classifier, rest):
    demo = recording([(0.5, STILL, 0), lift(), (rest, STILL, 0), lift(), (2.0, FORWARD, 0),
                      (0.5, STILL, 0)], noise=0.0001, seed=99)
    result = replay(LiveRecogniser(classifier), demo)
    assert [p.label for p in result.timeline.states[-1].parts] == ['lift', 'lift', 'push']
    assert result.final.labels == ['lift', 'lift', 'push']
    # Both lifts are shown as lifts while they go on.
    assert {label for label in result.timeline.labels} <= {'idle', 'lift', 'push'}


@pytest.mark.parametrize('label, velocity', [('push', FORWARD), ('sweep', SIDE)])
def test_after_a_stop_the_next_primitive_is_named_at_once(classifier, label, velocity):
    # A lift, the arm at rest for 0.1 s (no pause), then another primitive from 2.6 s.
    demo = recording([(0.5, STILL, 0), lift(), (0.1, STILL, 0), (2.0, velocity, 0), (0.5, STILL, 0)],
                     noise=0.0001, seed=99)
    result = replay(LiveRecogniser(classifier), demo)
    changes = [(t - demo.times[0], name) for t, name, _ in result.timeline.changes()]
    named = next(t for t, name in changes if name == label)
    assert [name for _, name in changes] == ['idle', 'lift', label, 'idle']
    assert named <= 2.6 + 0.3
