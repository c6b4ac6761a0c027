"""Control modes (the Kinova joystick's scheme on the pad): one mode at a time, a button to step."""
import pytest

from lfd_actions.teleop.config import TeleopSettings
from lfd_actions.teleop.core import TeleopCore
from lfd_actions.teleop.joy_layout import ACTION_TARGETS, load_layout, layout_from_dict
from pads import KINOVA_JOYSTICK, WIRED, wired

RATE = 40.0
PERIOD = 1.0 / RATE
NO_RAMP = dict(max_linear_acceleration=0.0, max_angular_acceleration=0.0)


class Clock:
    def __init__(self, core):
        self.core, self.now = core, 0.0

    def step(self, reading):
        self.core.on_joy(*reading, self.now)
        self.now += PERIOD
        return self.core.tick(self.now)

    def press_a(self):
        """A pressed for one tick and released: the commands of both ticks."""
        return [self.step(wired('a')), self.step(wired())]


def kinova_core(**settings):
    return TeleopCore(load_layout(KINOVA_JOYSTICK), TeleopSettings(rate=RATE, **{**NO_RAMP, **settings}))


def test_the_kinova_joystick_layout_has_three_modes_and_a_button():
    layout = load_layout(KINOVA_JOYSTICK)
    assert layout.modes == ('translation', 'wrist', 'fingers')
    assert [(e.kind, e.index) for e in layout.entries_for('next_mode')] == [('button', 0)]
    assert {e.target for e in layout.entries if e.mode == 'translation'} == {
        'linear_x', 'linear_y', 'linear_z'}
    assert {e.target for e in layout.entries if e.mode == 'wrist'} == {
        'angular_x', 'angular_y', 'angular_z'}
    assert {e.target for e in layout.entries if e.mode == 'fingers'} == {
        'fingers_step_close', 'fingers_step_open'}
    assert 'next_mode' in ACTION_TARGETS


def test_one_stick_drives_translation_then_wrist_then_fingers():
    clock = Clock(kinova_core())
    clock.step(wired())
    assert clock.core.control_mode == 'translation'
    assert clock.step(wired(left_y=1.0)).arm == pytest.approx((0.6, 0, 0, 0, 0, 0))
    assert clock.step(wired(right_x=1.0)).arm == pytest.approx((0, 0, 0.6, 0, 0, 0))
    clock.step(wired())
    changes = [c.control_mode for c in clock.press_a()]
    assert changes == ['wrist', None] and clock.core.control_mode == 'wrist'
    assert clock.step(wired(left_y=1.0)).arm == pytest.approx((0, 0, 0, 0, 0.6, 0))
    assert clock.step(wired(right_x=-1.0)).arm == pytest.approx((0, 0, 0, 0, 0, -0.6))
    clock.step(wired())
    clock.press_a()
    assert clock.core.control_mode == 'fingers'
    clock.core.set_finger_position(3000.0)
    commands = [clock.step(wired(left_y=1.0)) for _ in range(10)]
    assert [c.fingers for c in commands if c.fingers is not None] == [3600.0, 4200.0]
    assert all(not c.arm or not any(c.arm) for c in commands)  # the stick moves no arm here
    clock.step(wired())
    clock.press_a()
    assert clock.core.control_mode == 'translation'  # after the last, the first


def test_a_mode_change_with_the_stick_deflected_is_refused_and_said():
    clock = Clock(kinova_core())
    clock.step(wired())
    commands = [clock.step(wired('a', left_y=1.0)), clock.step(wired(left_y=1.0))]
    assert clock.core.control_mode == 'translation'
    assert any('refused' in text for c in commands for _, text in c.log)
    assert commands[-1].arm == pytest.approx((0.6, 0, 0, 0, 0, 0))  # still translating
    clock.step(wired())
    clock.press_a()
    assert clock.core.control_mode == 'wrist'  # a fresh press, centred, works


def test_a_held_mode_button_steps_once():
    clock = Clock(kinova_core())
    clock.step(wired())
    for _ in range(20):
        clock.step(wired('a'))
    assert clock.core.control_mode == 'wrist'


def test_layouts_without_modes_ignore_next_mode_and_keep_their_mapping():
    core = TeleopCore(load_layout(WIRED), TeleopSettings(rate=RATE, **NO_RAMP))
    clock = Clock(core)
    clock.step(wired())
    assert core.control_mode == '' and load_layout(WIRED).modes == ()
    assert clock.step(wired(left_y=1.0, right_y=1.0)).arm == pytest.approx((0.6, 0, 0, 0.6, 0, 0))


@pytest.mark.parametrize('data, message', [
    ({'modes': ['a', 'b'], 'mapping': [{'axis': 0, 'target': 'linear_x', 'mode': 'a'}]},
     'need a next_mode entry'),
    ({'modes': ['a'], 'mapping': [{'axis': 0, 'target': 'linear_x', 'mode': 'c'},
                                  {'button': 0, 'target': 'next_mode'}]}, "unknown mode 'c'"),
    ({'mapping': [{'axis': 0, 'target': 'linear_x', 'mode': 'a'}]}, "unknown mode 'a'.*none"),
    ({'modes': 'ab', 'mapping': [{'button': 0, 'target': 'next_mode'}]}, 'list of distinct'),
    ({'modes': ['a', 'a'], 'mapping': [{'button': 0, 'target': 'next_mode'}]}, 'list of distinct'),
    ({'mapping': [{'axis': 0, 'target': 'linear_x', 'mode': 3}]}, 'mode must be the name'),
])
def test_bad_modes_are_refused_naming_the_problem(data, message):
    with pytest.raises(ValueError, match=message):
        layout_from_dict(data, source='test.yaml')


def test_layouts_are_found_by_name_and_an_unknown_one_names_the_choices():
    from lfd_actions.teleop.joy_layout import layout_names, layout_path
    from pads import CONFIG
    assert layout_names(CONFIG) == ['kinova_joystick', 'xbox360', 'xbox360_wireless']
    assert layout_path(CONFIG, 'kinova_joystick').endswith('config/kinova_joystick.config.yaml')
    with pytest.raises(ValueError, match="unknown layout 'ps4' .choices: kinova_joystick, xbox360, "
                                         "xbox360_wireless"):
        layout_path(CONFIG, 'ps4')
