"""The simulator's pacing: real time kept, and falling behind said once, with how far."""
import math

import pytest

from lfd_actions.arm.pacing import RealTimePacer

STEP = 0.005  # simulated seconds per step


def run(pacer, seconds, step_cost, clock):
    """Steps costing ``step_cost`` wall seconds each, sleeping as told; the messages said."""
    said = []
    end = clock['wall'] + seconds
    while clock['wall'] < end:
        clock['wall'] += step_cost
        clock['sim'] += STEP
        report = pacer.step(clock['wall'], clock['sim'])
        clock['wall'] += report.sleep
        if report.message:
            said.append((clock['wall'], report.message))
    return said


@pytest.fixture
def clock():
    return {'wall': 100.0, 'sim': 0.0}


def test_a_fast_simulation_sleeps_to_real_time_and_says_nothing(clock):
    pacer = RealTimePacer(1.0)
    assert run(pacer, 5.0, 0.001, clock) == []
    assert clock['sim'] == pytest.approx(5.0, abs=0.01)
    pacer2, clock2 = RealTimePacer(2.0), {'wall': 0.0, 'sim': 0.0}
    run(pacer2, 5.0, 0.001, clock2)
    assert clock2['sim'] == pytest.approx(10.0, abs=0.02)


def test_falling_behind_is_said_once_within_a_second_with_how_far(clock):
    pacer = RealTimePacer(1.0)
    run(pacer, 2.0, 0.001, clock)
    slowed = clock['wall']
    said = run(pacer, 5.0, 2 * STEP, clock)  # half real time, for 5 s
    assert len(said) == 1, said
    when, message = said[0]
    assert when - slowed <= 1.0
    quoted = float(message.split('falling behind real time: ')[1].split('x')[0])
    assert quoted < 0.95 and 's of simulated time short over the last 1.0 s' in message, message
    assert pacer.lost > 2.0 and pacer.episodes == 1


def test_just_under_the_slack_is_found_too(clock):
    pacer = RealTimePacer(1.0)
    run(pacer, 2.0, 0.001, clock)
    slowed = clock['wall']
    said = run(pacer, 3.0, STEP / 0.93, clock)  # 0.93x: 7% slow
    assert len(said) == 1 and said[0][0] - slowed <= 1.2, said


def test_it_says_when_it_keeps_up_again_and_again_when_it_falls_behind(clock):
    pacer = RealTimePacer(1.0)
    run(pacer, 1.0, 0.001, clock)
    first = run(pacer, 2.0, 2 * STEP, clock)
    back = run(pacer, 7.0, 0.001, clock)
    second = run(pacer, 2.0, 3 * STEP, clock)
    assert len(first) == 1 and len(second) == 1 and pacer.episodes == 2
    assert len(back) == 1 and 'keeping up with real time again (at worst 0.5' in back[0][1]


def test_busy_on_and_off_is_one_warning_not_one_a_second(clock):
    pacer = RealTimePacer(1.0)
    run(pacer, 1.0, 0.001, clock)
    said = []
    for _ in range(6):  # a second slow, two on time, over and over
        said += run(pacer, 1.0, 2 * STEP, clock) + run(pacer, 2.0, 0.001, clock)
    assert len(said) == 1 and pacer.episodes == 1, said


def test_a_stall_is_said_and_not_followed_by_a_long_burst(clock):
    pacer = RealTimePacer(1.0, max_debt=0.2)
    run(pacer, 2.0, 0.001, clock)
    clock['wall'] += 0.6  # the window's drawing held the stepping thread
    before = clock['sim']
    said = run(pacer, 0.05, 0.0001, clock)  # very fast steps: how far do they run in 50 ms?
    assert clock['sim'] - before == pytest.approx(0.05 + 0.2, abs=0.01)  # 0.2 s made up, not 0.6
    assert pacer.lost == pytest.approx(0.4, abs=0.01)
    said += run(pacer, 1.0, 0.001, clock)
    assert said and 'falling behind' in said[0][1]


def test_as_fast_as_possible_never_sleeps_nor_warns(clock):
    pacer = RealTimePacer(0.0)
    assert run(pacer, 1.0, 0.01, clock) == []
    assert pacer.step(clock['wall'], clock['sim']).sleep == 0.0


def test_a_pause_is_no_delay_after_a_restart(clock):
    pacer = RealTimePacer(1.0)
    run(pacer, 1.0, 0.001, clock)
    clock['wall'] += 5.0  # paused: simulated time stood still
    pacer.restart(clock['wall'], clock['sim'])
    assert run(pacer, 2.0, 0.001, clock) == []
    with pytest.raises(ValueError, match='0 or more'):
        RealTimePacer(-1.0)


def test_a_factor_asked_on_the_way_holds_from_then_on(clock):
    pacer = RealTimePacer(4.0)
    run(pacer, 2.0, 0.0002, clock)
    assert clock['sim'] == pytest.approx(8.0, abs=0.02)
    # behind at 4x (steps cost more than 4x allows), then asked for 2x: on time again, no warning
    said = run(pacer, 2.0, 0.0016, clock)
    assert said and 'falling behind' in said[0][1] and pacer.step(clock['wall'], clock['sim']).behind
    wall, sim = clock['wall'], clock['sim']
    pacer.set_factor(2.0, wall, sim)
    assert pacer.factor == 2.0 and not pacer.step(clock['wall'], clock['sim']).behind
    assert run(pacer, 3.0, 0.0016, clock) == []
    assert (clock['sim'] - sim) / (clock['wall'] - wall) == pytest.approx(2.0, rel=0.01)
    for bad in (-2.0, math.nan):
        with pytest.raises(ValueError, match='0 or more'):
            pacer.set_factor(bad, clock['wall'], clock['sim'])
    assert pacer.factor == 2.0
