"""The teleop's configuration: which driver it commands, where, and with what gains and limits.

``configure`` turns the ``xbox_teleop`` node's parameter values into a
``Configuration``: the driver generation's topics, fingers action and home
service under its namespace (the facts of ``lfd_actions.drivers``), and the
``TeleopSettings`` that ``core`` uses.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Tuple

from ..drivers import JACO, DriverFacts, driver_facts

BASE_TOPIC = 'cmd_vel'
# What command_guard offers under its node name (the robot side of a remote operator).
GUARD_VELOCITY_TOPIC = 'cartesian_velocity'
GUARD_FINGERS_ACTION = 'finger_positions'
GUARD_HOME_SERVICE = 'home_arm'
# The node's bound on ~deadzone: above it a stick would move the arm in its last 5 % only.
# TeleopSettings itself needs only deadzone < 1 (the shaping rescales by 1 - deadzone).
MAX_DEADZONE = 0.95


@dataclass(frozen=True)
class TeleopSettings:
    """Gains and limits of the teleop (SI units; fingers in the driver's raw counts)."""

    rate: float = JACO.command_rate
    scale: float = 0.6
    deadzone: float = 0.2
    max_linear_speed: float = 0.6
    max_angular_speed: float = 0.6
    max_linear_acceleration: float = 1.5
    max_angular_acceleration: float = 1.5
    joy_timeout: float = 0.25
    mode_hold: float = 1.0
    base_speed: float = 0.4
    base_turn: float = 0.4
    finger_open: float = JACO.finger_open
    finger_closed: float = JACO.finger_closed
    finger_step: float = 600.0
    finger_step_interval: float = 0.2

    def __post_init__(self):
        for name in ('rate', 'joy_timeout', 'finger_step_interval', 'max_linear_speed',
                     'max_angular_speed'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)!r}')
        for name in ('scale', 'max_linear_acceleration', 'max_angular_acceleration', 'mode_hold',
                     'base_speed', 'base_turn', 'finger_step'):
            if not getattr(self, name) >= 0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)!r}')
        if not 0 <= self.deadzone < 1:
            raise ValueError(f'deadzone must be in [0, 1), got {self.deadzone!r}')


@dataclass(frozen=True)
class Configuration:
    """Everything the node needs, resolved from its parameters."""

    settings: TeleopSettings
    driver: DriverFacts
    velocity_topic: str
    fingers_action: str
    home_service: str
    finger_position_topic: str
    warnings: Tuple[str, ...] = ()
    guarded: bool = False


def configure(values: Dict[str, object]) -> Configuration:
    """The configuration from a node's parameter values (``lfd_actions.parameters.resolve``).

    ``prefix`` '' means the driver's own node name, ``rate`` 0 its rate, and
    negative ``finger_open``/``finger_closed`` its finger constants. A
    ``guard`` (the name of a command_guard node) takes the commands, finger
    goals and home requests instead of the driver; the finger position is
    still read from the driver.
    """
    driver = driver_facts(values['driver'])
    prefix = str(values['prefix']) or driver.node_name
    rate = float(values['rate']) or driver.command_rate
    warnings = []
    if driver.exact_command_rate and rate != driver.command_rate:
        warnings.append(f'~rate is {rate:g} Hz, but the {driver.generation} driver needs exactly '
                        f'{driver.command_rate:g} Hz: faster fills its command buffer (the arm keeps '
                        'moving after you stop), slower makes it stutter')
    finger_open = float(values['finger_open'])
    finger_closed = float(values['finger_closed'])
    settings = TeleopSettings(
        rate=rate,
        finger_open=driver.finger_open if finger_open < 0 else finger_open,
        finger_closed=driver.finger_closed if finger_closed < 0 else finger_closed,
        **{name: float(values[name]) for name in (
            'scale', 'deadzone', 'max_linear_speed', 'max_angular_speed',
            'max_linear_acceleration', 'max_angular_acceleration', 'joy_timeout', 'mode_hold',
            'base_speed', 'base_turn', 'finger_step', 'finger_step_interval')})
    prefix = prefix.rstrip('/')
    guard = str(values.get('guard', '')).rstrip('/')
    if guard:
        targets = (f'{guard}/{GUARD_VELOCITY_TOPIC}', f'{guard}/{GUARD_FINGERS_ACTION}',
                   f'{guard}/{GUARD_HOME_SERVICE}')
    else:
        targets = (f'{prefix}/{driver.velocity_topic}', f'{prefix}/{driver.fingers_action}',
                   f'{prefix}/{driver.home_service}')
    return Configuration(settings=settings, driver=driver, velocity_topic=targets[0],
                         fingers_action=targets[1], home_service=targets[2],
                         finger_position_topic=f'{prefix}/{driver.finger_topic}',
                         warnings=tuple(warnings), guarded=bool(guard))
