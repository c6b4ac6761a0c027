"""A goal's result: each primitive's part of the recording, the whole, the errors, the message."""
import math

import numpy as np
import pytest

from lfd_actions.dataset import Demonstration
from lfd_actions.perform.performer import Outcome
from lfd_actions.perform.primitive import Plan
from lfd_actions.perform.results import goal_result
from lfd_actions.perform.tracking import Tracking


def recording(n=100, rate=10.0):
    """n samples at ``rate`` Hz from t = 0; the tool moves along x."""
    samples = np.zeros((n, 32))
    samples[:, 0] = np.arange(n) / rate
    samples[:, 25] = np.linspace(0.3, 0.5, n)
    samples[:, 31] = 1.0
    return Demonstration(samples, 'x', 'recording')


def plan(label, scale=1.0):
    times = np.array([0.0, 0.01])
    return Plan(label, 'test', times, np.zeros((2, 3)), np.zeros((2, 3)), np.tile([0.0, 0.0, 0.0, 1.0], (2, 1)),
                np.zeros((2, 3)), np.zeros((2, 2)), [], scale=scale)


def performed(label, start, end, errors, scale=1.0):
    return Outcome(label, True, 'performed', start, end, plan(label, scale), Tracking(start, end, errors=errors))


def test_performed_parts_are_counted_in_the_whole_from_the_first_to_the_last():
    outcomes = [performed('lift', 1.0, 2.0, [0.001, 0.003]),
                Outcome('push', False, 'beyond the reach', 2.0, 2.0),
                performed('sweep', 3.0, 4.5, [0.002], scale=0.7)]
    result = goal_result(outcomes, recording())
    assert [p.label for p in result.parts] == ['lift', 'push', 'sweep']
    assert result.whole.label == 'lift|sweep' and len(result.whole) == 36  # samples 10 .. 45
    lift, push, sweep = result.parts
    assert (lift.start_index, lift.end_index) == (0, 11)
    assert (sweep.start_index, sweep.end_index) == (20, 36)
    assert (push.start_index, push.end_index, push.scale) == (0, 0, 0.0)
    assert sweep.scale == 0.7 and lift.seconds == pytest.approx(1.0)
    assert [index for index, _ in result.performed] == [0, 2]
    np.testing.assert_array_equal(result.performed[1][1].samples,
                                  result.whole.samples[sweep.start_index:sweep.end_index])
    assert result.tracking_error_max == pytest.approx(0.003)
    assert result.tracking_error_rms == pytest.approx(math.sqrt((0.001 ** 2 + 0.003 ** 2 + 0.002 ** 2) / 3))
    assert not result.success and result.message == 'push: beyond the reach'


def test_a_goal_performed_whole_says_so():
    result = goal_result([performed('lift', 1.0, 2.0, [0.001]), performed('push', 2.0, 3.0, [0.001])],
                         recording())
    assert result.success and result.message == 'performed lift, push'


def test_a_part_too_short_to_be_a_demonstration_keeps_the_recordings_indices():
    result = goal_result([performed('lift', 1.0, 2.0, []), performed('push', 5.0, 5.05, [])], recording())
    assert [index for index, _ in result.performed] == [0]
    assert (result.parts[1].start_index, result.parts[1].end_index) == (50, 51)
    assert result.whole.label == 'lift' and result.tracking_error_rms == 0.0


def test_without_a_recording_there_is_no_whole_and_no_part():
    result = goal_result([performed('lift', 1.0, 2.0, [0.002])], None)
    assert result.whole is None and result.performed == []
    assert (result.parts[0].start_index, result.parts[0].end_index) == (0, 0)
    assert result.success and result.tracking_error_max == pytest.approx(0.002)


def test_no_primitive_is_no_success():
    result = goal_result([], recording())
    assert not result.success and result.parts == [] and result.whole is None
