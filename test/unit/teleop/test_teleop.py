"""The teleop's pure core: Joy readings to driver commands, and its safety rules."""
import math
import random

import pytest

from lfd_actions.teleop.config import TeleopSettings
from lfd_actions.teleop.core import ARM_ZERO, TeleopCore
from lfd_actions.teleop.joy_layout import layout_from_dict, load_layout
from lfd_actions.teleop.shaping import clamp_norm
from pads import WIRED, WIRELESS, wired, wireless


RATE = 40.0


PERIOD = 1.0 / RATE


NO_RAMP = dict(max_linear_acceleration=0.0, max_angular_acceleration=0.0)


class Clock:
    """Drives a core: Joy arrives, then a tick one period later."""

    def __init__(self, core):
        self.core = core
        self.now = 0.0
        self.problems = []

    def step(self, reading=None):
        if reading is not None:
            self.problems += self.core.on_joy(*reading, self.now)
        self.now += PERIOD
        return self.core.tick(self.now)

    def hold(self, reading, seconds):
        """Repeat ``reading`` (as a pad's autorepeat does) for ``seconds``; every tick's commands."""
        return [self.step(reading) for _ in range(int(round(seconds * RATE)))]

    def silence(self, seconds):
        return [self.step() for _ in range(int(round(seconds * RATE)))]


def core_for(path=WIRED, **settings):
    return TeleopCore(load_layout(path), TeleopSettings(rate=RATE, **settings))


def arm_after(reading, path=WIRED, **settings):
    clock = Clock(core_for(path, **{**NO_RAMP, **settings}))
    return clock.step(reading).arm


MAPPINGS = [
    # (controls, expected arm twist: linear x y z, angular x y z), lab layout, scale 0.6
    ({'left_y': 1.0}, (0.6, 0, 0, 0, 0, 0)),
    ({'left_y': -1.0}, (-0.6, 0, 0, 0, 0, 0)),
    ({'left_x': 1.0}, (0, 0.6, 0, 0, 0, 0)),
    ({'left_x': -0.6}, (0, -0.3, 0, 0, 0, 0)),            # (0.6 - 0.2) / 0.8 = 0.5
    ({'lt': -1.0}, (0, 0, 0.6, 0, 0, 0)),                  # LT fully pressed: up
    ({'rt': -1.0}, (0, 0, -0.6, 0, 0, 0)),                 # RT fully pressed: down
    ({'lt': -1.0, 'rt': -1.0}, None),                      # both: cancel
    ({'lt': 0.2}, (0, 0, 0.15, 0, 0, 0)),                  # press 0.4 -> (0.4 - 0.2) / 0.8
    ({'right_y': 1.0}, (0, 0, 0, 0.6, 0, 0)),
    ({'right_x': -1.0}, (0, 0, 0, 0, -0.6, 0)),
    ({'_buttons': ('lb',)}, (0, 0, 0, 0, 0, -0.6)),
    ({'_buttons': ('rb',)}, (0, 0, 0, 0, 0, 0.6)),
    ({'_buttons': ('lb', 'rb')}, None),
    # linear and angular at the same time, no mode switching: the study's point
    ({'left_y': 1.0, 'right_y': -1.0}, (0.6, 0, 0, -0.6, 0, 0)),
    ({'left_x': 0.6, 'lt': -1.0, '_buttons': ('rb',)}, (0, 0.3 * 0.6 / math.hypot(0.3, 0.6),
                                                         0.6 * 0.6 / math.hypot(0.3, 0.6),
                                                         0, 0, 0.6)),
    # the norm of the linear part is clamped to 0.6 m/s, direction kept
    ({'left_y': 1.0, 'left_x': 1.0}, (0.6 / math.sqrt(2), 0.6 / math.sqrt(2), 0, 0, 0, 0)),
    ({'left_y': 0.15, 'right_x': -0.19}, None),            # inside the deadzone
    ({'_buttons': ('a', 'b', 'x', 'y')}, None),             # deliberately unmapped
]


def _reading(pad, controls):
    controls = dict(controls)
    buttons = controls.pop('_buttons', ())
    return pad(*buttons, **controls)


@pytest.mark.parametrize('controls, expected', MAPPINGS)
@pytest.mark.parametrize('pad, path', [(wired, WIRED), (wireless, WIRELESS)],
                         ids=['wired', 'wireless'])
def test_joy_inputs_map_to_twists_on_both_layouts(pad, path, controls, expected):
    arm = arm_after(_reading(pad, controls), path)
    if expected is None:
        assert arm is None
    else:
        assert arm == pytest.approx(expected, abs=1e-12)


def test_deadzone_and_scale_are_configurable():
    assert arm_after(wired(left_y=0.3), deadzone=0.2)[0] == pytest.approx(0.6 * 0.125)
    assert arm_after(wired(left_y=0.3), deadzone=0.4) is None
    assert arm_after(wired(left_y=1.0), scale=0.3)[0] == pytest.approx(0.3)
    assert arm_after(wired(right_y=0.6), scale=0.3)[3] == pytest.approx(0.15)


def test_speed_clamps_bound_the_norms_in_m_per_s_and_rad_per_s():
    arm = arm_after(wired(left_y=1.0, left_x=-0.6, lt=-1.0), max_linear_speed=0.2)
    assert math.sqrt(sum(v * v for v in arm[:3])) == pytest.approx(0.2)
    assert arm[0] / arm[2] == pytest.approx(1.0) and arm[1] / arm[0] == pytest.approx(-0.5)
    arm = arm_after(wired('rb', right_y=1.0), max_angular_speed=0.3, scale=1.0)
    assert arm[3:] == pytest.approx((0.3 / math.sqrt(2), 0, 0.3 / math.sqrt(2)))
    assert clamp_norm((0.0, 0.0), 1.0) == (0.0, 0.0)
    assert clamp_norm((3.0, 4.0), 10.0) == (3.0, 4.0)


def test_acceleration_limit_ramps_up_a_push():
    clock = Clock(core_for(max_linear_acceleration=1.5))
    speeds = [c.arm[0] for c in clock.hold(wired(left_y=1.0), 0.5)]
    step = 1.5 * PERIOD
    assert speeds[0] == pytest.approx(step)
    assert all(b - a <= step + 1e-12 for a, b in zip([0.0] + speeds, speeds))
    assert speeds[round(0.6 / 1.5 * RATE) - 1] == pytest.approx(0.6)
    assert speeds[-1] == pytest.approx(0.6)


def test_acceleration_limit_never_delays_a_stop_or_a_slow_down():
    clock = Clock(core_for(max_linear_acceleration=0.5))
    clock.hold(wired(left_y=1.0), 2.0)
    assert clock.step(wired(left_y=0.6)).arm[0] == pytest.approx(0.3)   # slower at once
    assert clock.step(wired()).arm == ARM_ZERO                            # stop at once


def test_angular_acceleration_is_limited_separately():
    clock = Clock(core_for(max_linear_acceleration=0.0, max_angular_acceleration=0.6))
    arm = clock.step(wired(left_y=1.0, right_y=1.0)).arm
    assert arm[0] == pytest.approx(0.6) and arm[3] == pytest.approx(0.6 * PERIOD)


def test_triggers_that_read_zero_before_their_first_touch_do_not_move_the_arm():
    clock = Clock(core_for(**NO_RAMP))
    untouched = wired(triggers_touched=False)
    assert all(c.arm is None for c in clock.hold(untouched, 0.5))
    # touching only the left trigger: the right one still counts as at rest
    lt_half = wired(triggers_touched=False, lt=-0.5)
    assert clock.step(lt_half).arm[2] == pytest.approx(0.6 * (0.75 - 0.2) / 0.8)
    # once touched, 0 is a half press
    assert clock.step(wired(triggers_touched=False)).arm[2] == pytest.approx(0.6 * 0.375)


def test_untouched_trigger_state_starts_afresh_after_a_joy_gap():
    # after a gap the pad may have been re-plugged: its triggers read 0 again
    clock = Clock(core_for(**NO_RAMP))
    clock.hold(wired(lt=0.5), 0.2)
    clock.silence(0.5)
    assert all(c.arm is None for c in clock.hold(wired(triggers_touched=False), 0.2))


def test_release_sends_one_zero_then_nothing():
    clock = Clock(core_for())
    clock.hold(wired(left_y=1.0), 0.5)
    released = clock.hold(wired(), 1.0)
    assert released[0].arm == ARM_ZERO
    assert all(c.arm is None for c in released[1:])


def test_nothing_is_published_before_motion():
    clock = Clock(core_for())
    assert clock.silence(0.5)[-1].arm is None
    assert all(c.arm is None and c.base is None for c in clock.hold(wired(), 1.0))


def test_no_joy_for_the_timeout_commands_zero_until_fresh_input():
    clock = Clock(core_for(joy_timeout=0.25))
    clock.hold(wired(left_y=1.0), 0.5)
    gap = clock.silence(1.0)
    # the last Joy arrived one tick before the gap: fresh up to 0.225 s after it,
    # stale (zero on every tick) from 0.275 s on
    assert all(c.arm[0] > 0 for c in gap[:8])
    assert all(c.arm == ARM_ZERO for c in gap[10:])
    warnings = [text for c in gap for level, text in c.log if level == 'warn']
    assert warnings == ['no Joy message for 0.25 s: commanding zero until fresh input']
    back = clock.hold(wired(), 0.5)
    assert ('info', 'Joy input is back') in back[0].log
    assert all(c.arm is None for c in back)
    moving = clock.step(wired(left_y=1.0)).arm
    assert 0 < moving[0] < 0.1                                      # ramping from zero again


def test_the_timeout_is_measured_on_arrival():
    # A driver repeating an old message (same content, old stamp) still counts as fresh.
    core = core_for(**NO_RAMP)
    reading = wired(left_y=1.0)
    for k in range(40):                       # 8 s of messages, each 0.2 s after the last
        core.on_joy(*reading, k * 0.2)
        assert core.tick(k * 0.2 + 0.2).arm[0] > 0
    assert core.tick(40 * 0.2 + 0.3).arm == ARM_ZERO


def test_shutdown_sends_zero_to_what_was_commanded():
    clock = Clock(core_for())
    assert clock.core.shutdown().arm is None
    clock.hold(wired(left_y=1.0), 0.2)
    stop = clock.core.shutdown()
    assert stop.arm == ARM_ZERO and stop.base is None


@pytest.mark.parametrize('seed', range(5))
def test_all_zero_input_never_keeps_a_moving_arm_moving(seed):
    rng = random.Random(seed)
    clock = Clock(core_for())
    moving = False
    for _ in range(400):
        if rng.random() < 0.4:
            reading = wired()
        else:
            reading = wired(*rng.sample(['lb', 'rb', 'a', 'back'], rng.randint(0, 2)),
                            left_y=rng.uniform(-1, 1), left_x=rng.uniform(-1, 1),
                            right_y=rng.uniform(-1, 1), lt=rng.uniform(-1, 1))
        commands = clock.step(reading)
        if reading == wired():
            # neutral input: either a zero (if it was moving) or nothing at all
            assert commands.arm in (None, ARM_ZERO)
            assert commands.arm == (ARM_ZERO if moving else None)
            moving = False
        elif commands.arm is not None:
            moving = any(commands.arm)


def enter_base(clock, pad=wired):
    commands = clock.hold(pad('back', 'start'), 1.1)
    assert [c.mode for c in commands if c.mode] == ['base']
    clock.hold(pad(), 0.1)
    return commands


def test_back_and_start_held_toggle_base_mode_and_the_base_needs_the_deadman():
    clock = Clock(core_for(**NO_RAMP))
    held = clock.hold(wired('back'), 1.5) + clock.hold(wired('start'), 1.5)
    assert all(c.mode is None for c in held)                        # one alone does nothing
    commands = enter_base(clock)
    assert any('base mode' in text for c in commands for _, text in c.log)
    assert clock.core.mode == 'base'
    # left stick without the deadman: nothing moves
    assert all(c.base is None and c.arm is None for c in clock.hold(wired(left_y=1.0), 0.3))
    # with the deadman (RB): the base drives, the arm stays still
    driving = clock.hold(wired('rb', left_y=1.0, left_x=-0.6), 0.3)
    assert driving[-1].base == pytest.approx((0.4, -0.2)) and all(c.arm is None for c in driving)
    released = clock.hold(wired(left_y=1.0), 0.3)                   # deadman let go
    assert released[0].base == (0.0, 0.0) and all(c.base is None for c in released[1:])
    # and back to arm mode
    back = clock.hold(wired('back', 'start'), 1.1)
    assert [c.mode for c in back if c.mode] == ['arm']
    clock.hold(wired(), 0.1)
    assert clock.step(wired(left_y=1.0)).arm[0] == pytest.approx(0.6)


def test_base_speeds_are_configurable_and_clamped():
    clock = Clock(core_for(base_speed=0.2, base_turn=0.5, **NO_RAMP))
    enter_base(clock)
    assert clock.step(wired('rb', left_y=1.0, left_x=1.0)).base == pytest.approx((0.2, 0.5))


def test_entering_base_mode_with_a_deflected_stick_is_refused_until_centred():
    clock = Clock(core_for(**NO_RAMP))
    commands = clock.hold(wired('back', 'start', right_x=0.8), 1.5)
    refusals = [text for c in commands for level, text in c.log if level == 'warn']
    assert len(refusals) == 1 and 'refused' in refusals[0]
    assert clock.core.mode == 'arm'
    # still holding Back+Start, sticks centred: now it switches
    assert clock.step(wired('back', 'start')).mode == 'base'


def test_a_pressed_trigger_also_refuses_the_switch():
    clock = Clock(core_for(**NO_RAMP))
    clock.hold(wired('back', 'start', lt=-1.0), 1.5)
    assert clock.core.mode == 'arm'


def test_base_mode_stops_the_arm_and_ignores_fingers_and_home():
    clock = Clock(core_for(**NO_RAMP))
    enter_base(clock)
    commands = clock.hold(wired('guide', dpad_y=-1.0), 0.2)
    assert not any(c.home or c.fingers is not None for c in commands)


def test_stale_input_in_base_mode_commands_zero_on_the_base():
    clock = Clock(core_for(**NO_RAMP))
    enter_base(clock)
    clock.hold(wired('rb', left_y=1.0), 0.2)
    gap = clock.silence(0.6)
    assert gap[-1].base == (0.0, 0.0) and gap[-1].arm is None


@pytest.mark.parametrize('pad, path, up, down', [
    (wired, WIRED, {'dpad_y': 1.0}, {'dpad_y': -1.0}),
    (wireless, WIRELESS, {'_buttons': ('dpad_up',)}, {'_buttons': ('dpad_down',)})],
    ids=['wired', 'wireless'])
def test_d_pad_up_opens_and_down_closes_fully_once_per_press(pad, path, up, down):
    clock = Clock(core_for(path))
    clock.step(pad())
    goals = [c.fingers for c in clock.hold(_reading(pad, down), 0.5) if c.fingers is not None]
    assert goals == [7200.0]
    clock.step(pad())
    goals = [c.fingers for c in clock.hold(_reading(pad, up), 0.5) if c.fingers is not None]
    assert goals == [100.0]


@pytest.mark.parametrize('pad, path, left, right', [
    (wired, WIRED, {'dpad_x': 1.0}, {'dpad_x': -1.0}),
    (wireless, WIRELESS, {'_buttons': ('dpad_left',)}, {'_buttons': ('dpad_right',)})],
    ids=['wired', 'wireless'])
def test_d_pad_left_and_right_step_the_fingers_while_held(pad, path, left, right):
    clock = Clock(core_for(path, finger_step_interval=0.2))
    clock.step(pad())
    clock.core.set_finger_position(3000.0)
    goals = [c.fingers for c in clock.hold(_reading(pad, left), 0.5) if c.fingers is not None]
    assert goals == [3600.0, 4200.0, 4800.0]                        # at 0, 0.2, 0.4 s
    clock.step(pad())
    clock.core.set_finger_position(4700.0)                          # where they really are
    goals = [c.fingers for c in clock.hold(_reading(pad, right), 0.3) if c.fingers is not None]
    assert goals == [4100.0, 3500.0]


def test_finger_steps_stop_at_the_ends_of_travel():
    clock = Clock(core_for(finger_step_interval=0.1))
    clock.step(wired())
    clock.core.set_finger_position(6500.0)
    goals = [c.fingers for c in clock.hold(wired(dpad_x=1.0), 1.0) if c.fingers is not None]
    assert goals == [7100.0, 7200.0]


def test_a_finger_step_with_the_position_unknown_is_refused_and_said():
    clock = Clock(core_for())
    clock.step(wired())
    commands = clock.hold(wired(dpad_x=1.0), 0.5)
    assert all(c.fingers is None for c in commands)
    warnings = [text for c in commands for level, text in c.log if level == 'warn']
    assert len(warnings) == 1 and 'finger position unknown' in warnings[0]
    # after a full close the goal is known, and steps go from there
    clock.step(wired())
    clock.step(wired(dpad_y=-1.0))
    clock.step(wired())
    assert clock.step(wired(dpad_x=-1.0)).fingers == 6600.0


def test_guide_homes_once_per_press():
    clock = Clock(core_for())
    clock.step(wired())
    homes = [c.home for c in clock.hold(wired('guide'), 1.0)]
    assert homes.count(True) == 1
    clock.hold(wired(), 0.1)
    assert [c.home for c in clock.hold(wired('guide'), 0.2)].count(True) == 1


def test_a_button_held_at_start_up_does_nothing_until_pressed_again():
    clock = Clock(core_for())
    assert not any(c.home for c in clock.hold(wired('guide'), 0.5))


def test_a_tap_between_two_ticks_still_counts():
    core = core_for()
    core.on_joy(*wired(), 0.0)
    core.on_joy(*wired('guide'), 0.01)
    core.on_joy(*wired(), 0.02)
    assert core.tick(0.025).home


def test_a_layout_the_pad_cannot_serve_is_reported_once_and_the_entry_ignored():
    clock = Clock(core_for(**NO_RAMP))
    six_axes = ([0.0, 1.0, 1.0, 0.0, 0.0, 1.0], [0] * 11)           # a pad without D-pad axes
    commands = clock.hold(six_axes, 0.5)
    assert len(clock.problems) == 2
    assert clock.problems[0].startswith('joystick has only 6 axes, but axis 7 was referenced')
    assert commands[-1].arm[0] == pytest.approx(0.6)                # the rest still works
    assert all(c.fingers is None for c in commands)


def test_an_out_of_range_trigger_entry_never_moves_the_arm():
    layout = layout_from_dict({'mapping': [{'axis': 9, 'target': 'linear_z', 'scale': -0.5,
                                            'offset': 0.5}], 'trigger_axes': [9]})
    clock = Clock(TeleopCore(layout, TeleopSettings(rate=RATE)))
    assert all(c.arm is None for c in clock.hold(wired(), 0.3))
    assert len(clock.problems) == 2                                 # the entry and trigger_axes


def test_a_non_finite_reading_counts_as_zero_and_is_reported_once():
    clock = Clock(core_for(**NO_RAMP))
    axes, buttons = wired(left_y=1.0)
    axes[0] = float('nan')
    commands = clock.hold((axes, buttons), 0.2)
    assert clock.problems == ['axis 0 read nan: taken as 0']
    assert commands[-1].arm == pytest.approx((0.6, 0, 0, 0, 0, 0))
