"""Teleoperation with a game pad: the pad read, its layout, and Joy readings turned into driver commands.

``joystick`` reads the Linux joystick device, ``joy_layout`` maps a pad's
axes and buttons to targets (YAML under ``config/``), ``config`` resolves
the ``xbox_teleop`` node's parameters for a driver generation, ``shaping``
holds the safety rules that shape commands (deadzone, clamps, acceleration
limit, mode switch, output gate) and ``core`` is the teleop's state.
``guard`` is the robot side's rules for a remote operator's commands
(``command_guard``).

The names below are imported from their modules when first used.
"""
from .._exports import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    'config': ('BASE_TOPIC', 'Configuration', 'TeleopSettings', 'configure'),
    'core': ('ARM_ZERO', 'BASE_ZERO', 'Commands', 'TeleopCore'),
    'guard': ('CommandGuard', 'GuardSettings', 'Verdict'),
    'joy_layout': ('Entry', 'Layout', 'layout_from_dict', 'load_layout'),
    'joystick': ('JoystickReader', 'JoystickState'),
    'shaping': ('AccelerationLimiter', 'ModeSwitch', 'OutputGate', 'apply_deadzone', 'clamp_norm'),
})
