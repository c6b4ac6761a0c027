"""Playing the pad: the readings the teleop turns back into the speeds and presses asked for."""
import pytest

from lfd_actions.study.pad import PadPlayer, pad_readings, parse_step
from lfd_actions.teleop.config import TeleopSettings
from lfd_actions.teleop.core import TeleopCore
from lfd_actions.teleop.joy_layout import load_layout
from pads import KINOVA_JOYSTICK, WIRED, WIRELESS

NO_RAMP = dict(max_linear_acceleration=0.0, max_angular_acceleration=0.0)


def played(path, fractions, presses=(), mode=''):
    """The arm twist the teleop makes of the player's reading (after a resting one)."""
    layout = load_layout(path)
    core = TeleopCore(layout, TeleopSettings(rate=40.0, **NO_RAMP))
    core.control_mode = mode or core.control_mode
    player = PadPlayer(layout)
    core.on_joy(*player.rest(), 0.0)
    core.tick(0.025)
    core.on_joy(*player.reading(fractions, presses, mode), 0.03)
    return core.tick(0.05)


@pytest.mark.parametrize('path', [WIRED, WIRELESS])
@pytest.mark.parametrize('fractions', [
    {'linear_x': 0.5}, {'linear_y': -0.2}, {'linear_z': 0.3}, {'linear_z': -1.0},
    {'angular_x': 0.25, 'angular_y': -0.7}, {'linear_x': 0.1, 'linear_y': 0.1, 'linear_z': -0.1}])
def test_axis_fractions_come_back_out_of_the_teleop(path, fractions):
    arm = played(path, fractions).arm
    names = ('linear_x', 'linear_y', 'linear_z', 'angular_x', 'angular_y', 'angular_z')
    assert arm == pytest.approx(tuple(0.6 * fractions.get(name, 0.0) for name in names), abs=1e-9)


def test_a_bumper_target_is_held_while_the_fraction_is_large_enough():
    assert played(WIRED, {'angular_z': 0.5}).arm == pytest.approx((0, 0, 0, 0, 0, 0.6))
    assert played(WIRED, {'angular_z': -0.5}).arm == pytest.approx((0, 0, 0, 0, 0, -0.6))
    assert played(WIRED, {'angular_z': 0.1}).arm is None  # too little to tap for: nothing


@pytest.mark.parametrize('path, fingers', [(WIRED, 7200.0), (WIRELESS, 7200.0)])
def test_presses_reach_the_teleop(path, fingers):
    assert played(path, {}, {'fingers_close'}).fingers == fingers
    assert played(path, {}, {'fingers_open'}).fingers == 100.0


def test_modes_limit_what_can_be_played():
    player = PadPlayer(load_layout(KINOVA_JOYSTICK))
    assert played(KINOVA_JOYSTICK, {'angular_z': 0.5}, mode='wrist').arm == pytest.approx((0, 0, 0, 0, 0, 0.3))
    with pytest.raises(ValueError, match='maps no angular_z in translation mode'):
        player.reading({'angular_z': 0.5}, mode='translation')
    assert player.maps('next_mode', 'fingers') and not player.maps('linear_x', 'wrist')


def test_the_rest_reading_is_no_input():
    from lfd_actions.study.trial import joy_active
    for path in (WIRED, WIRELESS, KINOVA_JOYSTICK):
        layout = load_layout(path)
        axes, buttons = PadPlayer(layout).rest()
        assert not joy_active(axes, buttons, layout.trigger_axes)
        assert joy_active(*PadPlayer(layout).reading({'linear_x': 0.3}, mode=layout.modes[0] if layout.modes
                                                      else ''), layout.trigger_axes)


@pytest.mark.parametrize('word, seconds, fractions, presses', [
    ('linear_z:3', 3.0, {'linear_z': 1.0}, ()),
    ('linear_z=-1:2.5', 2.5, {'linear_z': -1.0}, ()),
    ('linear_x=0.5,linear_z=0.25:2', 2.0, {'linear_x': 0.5, 'linear_z': 0.25}, ()),
    ('fingers_open:2', 2.0, {}, ('fingers_open',)),
    ('home,linear_y=-0.3:1', 1.0, {'linear_y': -0.3}, ('home',)),
    ('rest:0.5', 0.5, {}, ()),
])
def test_a_typed_step_names_targets_and_a_time(word, seconds, fractions, presses):
    step = parse_step(word)
    assert (step.seconds, step.fractions, step.presses) == (seconds, fractions, presses)


@pytest.mark.parametrize('word, message', [
    ('linear_z', 'a step is TARGET'),
    (':3', 'a step is TARGET'),
    ('linear_z:soon', "'soon' is not a number of seconds"),
    ('linear_z:0', 'more than 0'),
    ('linear_z:900', 'at most 600'),
    ('linear_z=2:1', 'from -1 to 1'),
    ('linear_z=fast:1', "'fast' is not a fraction"),
    ('fingers_open=0.5:1', 'takes no fraction'),
    ('lift:1', "unknown target 'lift'"),
    ('deadman:1', "unknown target 'deadman'"),
])
def test_a_bad_step_says_what_is_wrong(word, message):
    with pytest.raises(ValueError, match=message):
        parse_step(word)


def test_typed_steps_play_through_the_teleop_for_their_time():
    layout = load_layout(WIRED)
    player = PadPlayer(layout)
    readings = pad_readings(player, [parse_step('linear_z:3'), parse_step('rest:1'),
                                     parse_step('fingers_close:0.5')], rate=20.0)
    assert len(readings) == 60 + 20 + 10
    core = TeleopCore(layout, TeleopSettings(rate=20.0, **NO_RAMP))
    outputs = []
    for tick, reading in enumerate(readings):
        core.on_joy(*reading, tick * 0.05)
        outputs.append(core.tick(tick * 0.05 + 0.01))
    assert all(o.arm == pytest.approx((0, 0, 0.6, 0, 0, 0)) for o in outputs[1:60])
    assert outputs[60].arm == pytest.approx((0,) * 6) and all(o.arm is None for o in outputs[61:80])
    assert outputs[80].fingers == 7200.0


def test_a_step_the_layout_cannot_play_is_refused():
    player = PadPlayer(load_layout(KINOVA_JOYSTICK))
    with pytest.raises(ValueError, match='maps no angular_z in translation mode'):
        pad_readings(player, [parse_step('angular_z:1')], rate=20.0, mode='translation')
