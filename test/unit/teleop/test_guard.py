"""The command guard's rules: fresh commands pass, a late backlog and stale requests do not."""
import pytest

from lfd_actions.teleop.guard import ZERO, CommandGuard, GuardSettings

PUSH = (0.1, 0.0, 0.0, 0.0, 0.0, 0.0)
PERIOD = 0.025  # s: the 2016 driver's 40 Hz


def stream(guard, start, seconds, velocity=PUSH, latency=0.002, period=PERIOD, offset=0.0):
    """Commands sent from ``start`` for ``seconds`` arriving ``latency`` later; their verdicts.

    ``offset``: how far the sender's clock is behind the robot's.
    """
    verdicts = []
    count = int(round(seconds / period))
    for i in range(count):
        sent = start + i * period
        verdicts.append(guard.on_command(sent - offset, sent + latency, velocity))
    return verdicts


def backlog(guard, sent_from, sent_to, arrival, velocity=PUSH, period=PERIOD):
    """Commands sent over [sent_from, sent_to) that all arrive at ``arrival``."""
    verdicts = []
    sent = sent_from
    while sent < sent_to - 1e-9:
        verdicts.append(guard.on_command(sent, arrival, velocity))
        sent += period
        arrival += 1e-5
    return verdicts


def test_a_fresh_stream_is_forwarded_after_its_pace_is_seen():
    guard = CommandGuard()
    verdicts = stream(guard, 100.0, 1.0)
    held = [v for v in verdicts if v.command is None]
    # resume_span 0.1 s at 40 Hz: the first four wait, everything after passes unchanged
    assert len(held) == 4 and all('resuming' in v.refused and v.routine for v in held)
    assert guard.refused == 0                       # routine, not counted as refusals
    assert all(v.command == PUSH and not v.refused for v in verdicts[4:])


def test_a_late_backlog_after_an_outage_is_refused_and_the_arm_gets_zero():
    guard = CommandGuard()
    stream(guard, 100.0, 1.0)                       # the operator drives; the link then drops
    late = backlog(guard, 101.0, 103.0, arrival=106.0)
    assert late[0].command == ZERO                  # moving when the backlog came: one zero
    assert all(v.command is None for v in late[1:])
    assert all(v.refused and not v.routine for v in late)
    assert 'sent 5.00 s ago' in late[0].refused
    assert guard.clock_offset is None               # a backlog, not a clock fault


def test_the_pace_rule_alone_refuses_a_backlog_that_arrives_at_once():
    guard = CommandGuard(GuardSettings(check_stamps=False))
    stream(guard, 100.0, 1.0)
    late = backlog(guard, 101.0, 103.0, arrival=106.0)
    assert all(v.command in (None, ZERO) for v in late)
    assert any('backlog' in v.refused for v in late)
    # the operator comes back after the backlog: paced commands pass again
    fresh = stream(guard, 110.0, 0.5)
    assert fresh[-1].command == PUSH


def test_the_pace_rule_alone_can_be_fooled_by_a_trickle_the_age_rule_is_not():
    # A weak link coming back: chunks of 8 commands every 0.2 s, all 3 s late.
    def trickle(guard):
        verdicts = []
        sent, arrival = 101.0, 104.0
        for _chunk in range(10):
            for i in range(8):
                verdicts.append(guard.on_command(sent, arrival + i * 1e-4, PUSH))
                sent += PERIOD
            arrival += 0.2
        return verdicts

    pace_only = CommandGuard(GuardSettings(check_stamps=False))
    stream(pace_only, 100.0, 1.0)
    assert any(v.command == PUSH for v in trickle(pace_only))
    both = CommandGuard()
    stream(both, 100.0, 1.0)
    assert not any(v.command == PUSH for v in trickle(both))


def test_stopped_commands_end_in_one_zero():
    guard = CommandGuard()
    stream(guard, 100.0, 0.5)
    last_arrival = 100.0 + 19 * PERIOD + 0.002
    assert guard.tick(last_arrival + 0.1).command is None
    stopped = guard.tick(last_arrival + 0.25)
    assert stopped.command == ZERO and 'no fresh command' in stopped.refused
    assert guard.tick(last_arrival + 0.5).command is None      # once


def test_a_zero_is_forwarded_and_nothing_follows():
    guard = CommandGuard()
    stream(guard, 100.0, 0.5)
    assert guard.on_command(100.5, 100.502, ZERO).command == ZERO
    assert guard.tick(101.5).command is None                    # already at rest


@pytest.mark.parametrize('offset, side', [(2.0, 'behind'), (-1.5, 'ahead of')])
def test_a_clock_offset_is_reported_as_such(offset, side):
    guard = CommandGuard()
    verdicts = stream(guard, 100.0, 2.0, offset=offset)
    assert all(v.command is None for v in verdicts)
    assert guard.clock_offset == pytest.approx(offset, abs=0.01)
    assert f'seems {abs(offset):.2f} s {side}' in verdicts[-1].refused
    assert 'chrony' in verdicts[-1].refused


def test_an_offset_within_the_tolerance_is_no_fault():
    guard = CommandGuard()
    verdicts = stream(guard, 100.0, 1.0, offset=0.15)
    assert verdicts[-1].command == PUSH and guard.clock_offset is None


def test_out_of_order_repeated_and_bad_commands_are_refused():
    guard = CommandGuard()
    stream(guard, 100.0, 0.5)
    repeated = guard.on_command(100.475, 100.53, PUSH)
    assert repeated.command == ZERO and 'out of order' in repeated.refused
    assert 'finite' in guard.on_command(100.6, 100.6, (float('nan'),) + PUSH[1:]).refused
    assert 'finite' in guard.on_command(100.6, 100.6, PUSH[:3]).refused


def test_a_clock_set_back_starts_a_new_stream_instead_of_refusing_it():
    guard = CommandGuard()
    stream(guard, 100.0, 1.0, offset=-1.5)          # the sender's clock 1.5 s ahead: refused
    assert guard.clock_offset == pytest.approx(-1.5, abs=0.01)
    fixed = stream(guard, 101.0, 0.5)               # chrony steps it back: paced again, then on
    assert fixed[-1].command == PUSH and guard.clock_offset is None


def test_requests_are_judged_by_age():
    guard = CommandGuard()
    assert guard.fresh_request(100.0, 100.05) == ''
    assert 'sent 3.00 s ago' in guard.fresh_request(100.0, 103.0)
    assert 'in the future' in guard.fresh_request(103.0, 100.0)
    assert 'no stamp' in guard.fresh_request(0.0, 100.0)
    assert CommandGuard(GuardSettings(check_stamps=False)).fresh_request(100.0, 103.0) == ''


def test_settings_are_checked():
    with pytest.raises(ValueError, match='max_age'):
        GuardSettings(max_age=0)
    with pytest.raises(ValueError, match='both off'):
        GuardSettings(check_stamps=False, check_pace=False)
