"""The teleop's command shaping: deadzone, acceleration limit, mode switch and output gate on their own."""
import pytest

from lfd_actions.teleop.shaping import (AccelerationLimiter, ModeSwitch, OutputGate, apply_deadzone,
                                        limit_growth)


@pytest.mark.parametrize('deadzone', [0.0, 0.1, 0.2, 0.5])
def test_deadzone_starts_motion_smoothly_from_its_edge(deadzone):
    assert apply_deadzone(deadzone, deadzone) == 0.0
    assert apply_deadzone(-deadzone * 0.99, deadzone) == 0.0
    assert apply_deadzone(1.0, deadzone) == 1.0 and apply_deadzone(-1.0, deadzone) == -1.0
    # continuous at the edge and monotone beyond it
    just_above = apply_deadzone(deadzone + 1e-6, deadzone)
    assert 0 < just_above < 1e-5
    values = [apply_deadzone(deadzone + (1 - deadzone) * k / 20, deadzone) for k in range(21)]
    assert values == sorted(values) and values[10] == pytest.approx(0.5)


def test_a_reversal_stops_at_once_then_speeds_up_from_zero():
    assert limit_growth(0.6, -0.6, 0.05) == pytest.approx(-0.05)
    assert limit_growth(-0.2, 0.3, 0.05) == pytest.approx(0.05)
    assert limit_growth(0.2, 0.6, 0.05) == pytest.approx(0.25)
    assert limit_growth(0.2, 0.1, 0.05) == 0.1
    assert limit_growth(0.2, 0.0, 0.05) == 0.0
    limiter = AccelerationLimiter((1.0, 0.0))        # second component: no limit
    assert limiter.step((1.0, 1.0), 0.1) == pytest.approx((0.1, 1.0))


def test_mode_switch_state_machine():
    switch = ModeSwitch(hold=1.0)
    assert switch.update(True, True, 0.0) is None
    assert switch.update(True, True, 0.99) is None and switch.mode == 'arm'
    assert switch.update(True, True, 1.0) == 'switched' and switch.mode == 'base'
    assert switch.update(True, True, 5.0) is None and switch.mode == 'base'   # once per hold
    assert switch.update(False, True, 5.1) is None
    assert switch.update(True, False, 6.0) is None
    assert switch.update(True, False, 7.0) == 'refused'                      # said once
    assert switch.update(True, False, 7.5) is None and switch.mode == 'base'
    assert switch.update(True, True, 7.6) == 'switched' and switch.mode == 'arm'
    assert switch.update(False, True, 8.0) is None
    assert switch.update(True, True, 8.1) is None                            # timer restarts
    assert switch.update(True, True, 9.05) is None
    assert switch.update(True, True, 9.1) == 'switched'


def test_output_gate():
    gate = OutputGate(2)
    assert gate.fresh((0.0, 0.0)) is None and gate.stale() is None
    assert gate.fresh((1.0, 0.0)) == (1.0, 0.0)
    assert gate.fresh((0.0, 0.0)) == (0.0, 0.0)
    assert gate.fresh((0.0, 0.0)) is None
    assert gate.stale() == (0.0, 0.0) and gate.stale() == (0.0, 0.0)
