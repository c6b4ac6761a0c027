"""Joy readings of the two Xbox 360 pads, built by control name, for the teleop tests.

Readings follow the joy driver's convention: sticks +1 at left/up, triggers
+1 at rest and -1 fully pressed (0 before the first touch), D-pad axes +1 at
left/up on the wired pad, buttons 11-14 on the wireless one.
"""
import os

CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', 'config')
WIRED = os.path.join(CONFIG, 'xbox360.config.yaml')
WIRELESS = os.path.join(CONFIG, 'xbox360_wireless.config.yaml')
KINOVA_JOYSTICK = os.path.join(CONFIG, 'kinova_joystick.config.yaml')

AXES = {'left_x': 0, 'left_y': 1, 'lt': 2, 'right_x': 3, 'right_y': 4, 'rt': 5,
        'dpad_x': 6, 'dpad_y': 7}
BUTTONS = {'a': 0, 'b': 1, 'x': 2, 'y': 3, 'lb': 4, 'rb': 5, 'back': 6, 'start': 7, 'guide': 8,
           'left_click': 9, 'right_click': 10}
WIRELESS_DPAD = {'dpad_left': 11, 'dpad_right': 12, 'dpad_up': 13, 'dpad_down': 14}


def wired(*pressed, triggers_touched=True, **axes):
    """(axes, buttons) of the wired pad: 8 axes, 11 buttons. D-pad via dpad_x/dpad_y."""
    values = [0.0] * 8
    if triggers_touched:
        values[AXES['lt']] = values[AXES['rt']] = 1.0
    for name, value in axes.items():
        values[AXES[name]] = value
    buttons = [0] * 11
    for name in pressed:
        buttons[BUTTONS[name]] = 1
    return values, buttons


def wireless(*pressed, triggers_touched=True, **axes):
    """(axes, buttons) of the wireless pad: 6 axes, 15 buttons. D-pad via dpad_up etc."""
    values = [0.0] * 6
    if triggers_touched:
        values[AXES['lt']] = values[AXES['rt']] = 1.0
    for name, value in axes.items():
        values[AXES[name]] = value
    buttons = [0] * 15
    for name in pressed:
        buttons[BUTTONS.get(name, WIRELESS_DPAD.get(name))] = 1
    return values, buttons
