"""The teleop's configuration: driver generations, their topics and constants, and bad settings."""
import pytest

from lfd_actions.teleop.config import TeleopSettings, configure


def test_kinova_finger_constants_and_topics():
    config = configure(_values(driver='kinova'))
    assert (config.settings.finger_open, config.settings.finger_closed) == (0.0, 6800.0)
    assert config.settings.rate == 100.0 and not config.warnings
    assert config.velocity_topic == 'm1n6s200_driver/in/cartesian_velocity'
    assert config.fingers_action == 'm1n6s200_driver/fingers_action/finger_positions'
    assert config.home_service == 'm1n6s200_driver/in/home_arm'
    assert config.finger_position_topic == 'm1n6s200_driver/out/finger_position'


def _values(**overrides):
    values = dict(driver='jaco', prefix='', rate=0.0, scale=0.6, deadzone=0.2,
                  max_linear_speed=0.6, max_angular_speed=0.6, max_linear_acceleration=1.5,
                  max_angular_acceleration=1.5, joy_timeout=0.25, mode_hold=1.0, base_speed=0.4,
                  base_turn=0.4, finger_open=-1.0, finger_closed=-1.0, finger_step=600.0,
                  finger_step_interval=0.2)
    values.update(overrides)
    return values


def test_jaco_is_the_default_driver_and_prefix_rate_and_fingers_are_parameters():
    config = configure(_values())
    assert config.velocity_topic == 'mico_arm_driver/in/cartesian_velocity'
    assert config.fingers_action == 'mico_arm_driver/fingers/finger_positions'
    assert config.settings.rate == 40.0
    assert (config.settings.finger_open, config.settings.finger_closed) == (100.0, 7200.0)
    config = configure(_values(prefix='/left_arm_driver/', rate=50, finger_closed=6000.0))
    assert config.velocity_topic == '/left_arm_driver/in/cartesian_velocity'
    assert config.settings.rate == 50.0 and config.settings.finger_closed == 6000.0


def test_a_guard_takes_commands_fingers_and_home_while_the_driver_reports_fingers():
    config = configure(_values(driver='kinova', guard='command_guard/'))
    assert config.guarded and config.settings.rate == 100.0
    assert config.velocity_topic == 'command_guard/cartesian_velocity'
    assert config.fingers_action == 'command_guard/finger_positions'
    assert config.home_service == 'command_guard/home_arm'
    assert config.finger_position_topic == 'm1n6s200_driver/out/finger_position'
    assert not configure(_values(guard='')).guarded


def test_kinova_at_another_rate_than_100_hz_is_warned_about():
    config = configure(_values(driver='kinova', rate=40.0))
    assert config.settings.rate == 40.0
    assert 'needs exactly 100 Hz' in config.warnings[0]


@pytest.mark.parametrize('field, value, message', [
    ('rate', 0.0, 'rate must be > 0'),
    ('deadzone', 1.0, r'deadzone must be in \[0, 1\)'),
    ('max_linear_speed', 0.0, 'max_linear_speed must be > 0'),
    ('max_angular_acceleration', -1.0, 'max_angular_acceleration must be >= 0'),
    ('finger_step_interval', 0.0, 'finger_step_interval must be > 0'),
])
def test_bad_settings_are_refused_naming_the_field(field, value, message):
    with pytest.raises(ValueError, match=message):
        TeleopSettings(**{field: value})
