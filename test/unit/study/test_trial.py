"""A trial's clock: from the first input to success or the time limit."""
import pytest

from lfd_actions.study.trial import Outcome, TrialClock, joy_active


@pytest.mark.parametrize('axes, buttons, triggers, expected', [
    ([0.0] * 8, [0] * 11, (2, 5), False),
    ([0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11, (2, 5), False),   # triggers at rest
    ([0.0, 0.1, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11, (2, 5), False),   # inside the deadzone
    ([0.0, 0.5, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11, (2, 5), True),
    ([0.0, 0.0, -0.5, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11, (2, 5), True),   # LT pressed
    ([0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11, (), True),        # not a trigger: deflected
    ([0.0] * 8, [1] + [0] * 10, (2, 5), True),
])
def test_what_counts_as_an_input(axes, buttons, triggers, expected):
    assert joy_active(axes, buttons, triggers) is expected


def test_timed_from_the_first_input_to_when_success_began():
    clock = TrialClock(300.0)
    clock.ready(1.0)
    clock.joy(3.0, False)
    assert clock.outcome(50.0) is None
    clock.joy(5.0, True)
    clock.joy(5.05, True)
    clock.success(17.5)
    assert clock.outcome(18.5) == Outcome(12.5, True, 2)


def test_the_time_limit_counts_from_the_first_input():
    clock = TrialClock(10.0)
    clock.ready(0.0)
    clock.joy(4.0, True)
    assert clock.outcome(13.9) is None
    assert clock.outcome(14.0) == Outcome(10.0, False, 1)


def test_success_after_the_time_limit_is_a_failure():
    clock = TrialClock(10.0)
    clock.ready(0.0)
    clock.joy(1.0, True)
    clock.success(12.0)
    assert clock.outcome(13.0) == Outcome(10.0, False, 1)


def test_nobody_at_the_pad_ends_at_the_time_limit_from_ready():
    clock = TrialClock(5.0)
    assert clock.outcome(100.0) is None  # not ready yet
    clock.ready(2.0)
    assert clock.outcome(6.9) is None
    assert clock.outcome(7.0) == Outcome(5.0, False, 0)


def test_a_bad_time_limit_is_refused():
    with pytest.raises(ValueError, match='time_limit must be > 0'):
        TrialClock(0.0)


def test_input_effort_is_the_deflection_integrated_over_time():
    from lfd_actions.study.trial import InputEffort
    effort = InputEffort(trigger_axes=(2, 5), hold=0.25)
    rest = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0]
    assert effort.deflection(rest, [0, 0]) == 0.0
    assert effort.deflection([0.5, -0.25, 1.0, 0.0, 0.0, -1.0], [1, 0]) == pytest.approx(0.5 + 0.25 + 1.0 + 1.0)
    effort.add([0.5, 0.0, 1.0, 0.0, 0.0, 1.0], [0, 0], 0.0)   # half a stick for 1 s
    effort.add([0.5, 0.0, 1.0, 0.0, 0.0, 1.0], [0, 0], 0.05)
    for tick in range(2, 21):
        effort.add([0.5, 0.0, 1.0, 0.0, 0.0, 1.0], [0, 0], tick * 0.05)
    effort.add(rest, [0, 0], 1.05)
    assert effort.total(0.0, 2.0) == pytest.approx(0.5 * 1.05)
    assert effort.total(0.0, 0.5) == pytest.approx(0.25)           # up to the end asked
    effort.add([1.0, 0.0, 1.0, 0.0, 0.0, 1.0], [0, 0], 3.0)         # then the pad stops publishing
    assert effort.total(0.0, 10.0) == pytest.approx(0.525 + 0.25)   # held for ``hold`` only


def test_an_untouched_trigger_reading_0_is_at_rest():
    from lfd_actions.study.trial import InputEffort
    effort = InputEffort(trigger_axes=(2, 5))
    assert effort.deflection([0.0] * 6, []) == 0.0
    assert effort.deflection([0.0, 0.0, -1.0, 0.0, 0.0, 0.0], []) == 1.0  # LT pressed fully: touched
    assert effort.deflection([0.0] * 6, []) == pytest.approx(0.5)         # LT half pressed now


def test_an_operator_that_gives_up_fails_the_trial_at_once_unless_it_was_done():
    clock = TrialClock(300.0)
    clock.ready(0.0)
    clock.joy(1.0, True)
    assert clock.outcome(20.0) is None
    clock.abandon()
    assert clock.outcome(20.0) == Outcome(300.0, False, 1)
    done = TrialClock(300.0)
    done.ready(0.0)
    done.joy(1.0, True)
    done.success(15.0)
    done.abandon()
    assert done.outcome(16.0) == Outcome(14.0, True, 1)
    refused = TrialClock(60.0)  # a program refused before it moved: never started
    refused.ready(0.0)
    refused.abandon()
    assert refused.outcome(0.5) == Outcome(60.0, False, 0)
