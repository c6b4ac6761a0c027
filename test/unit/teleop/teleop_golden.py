"""The Joy stream behind ``data/teleop_commands_51b319a.json.gz`` and what the teleop made of it.

``record(layout_path)`` plays a seeded stream of pad readings (sticks,
triggers, bumpers, the D-pad, Guide, A/B/X/Y, the Back+Start chord, gaps
longer than the Joy timeout) through ``TeleopCore`` and lists, tick by
tick, every command it gave. The file was written by the TeleopCore of
commit 51b319a (before assistance existed):

    ./env.sh python test/unit/teleop/teleop_golden.py \
        | gzip -n > test/unit/teleop/data/teleop_commands_51b319a.json.gz

``test_assist_none.py`` replays its inputs through today's chain and asks
for the very same commands.
"""
import json
import os
import random
import sys

from lfd_actions.teleop.config import TeleopSettings
from lfd_actions.teleop.core import TeleopCore
from lfd_actions.teleop.joy_layout import load_layout

CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'config')
RUNS = (('xbox360', 0), ('xbox360', 3), ('xbox360_wireless', 1), ('kinova_joystick', 2))
TICK = 0.025


def stream(seed: int, n_axes: int, n_buttons: int, ticks: int = 1200):
    """(time, reading or None, finger counts or None) per tick: Joy at 20 Hz with gaps."""
    rng = random.Random(seed)
    out, reading, hold, gap = [], None, 0, 0
    for tick in range(ticks):
        now = round(tick * TICK, 6)
        if hold == 0:
            hold = rng.randint(4, 40)
            gap = rng.randint(12, 40) if rng.random() < 0.08 else 0
            axes = [0.0] * n_axes
            for index in range(n_axes):
                if rng.random() < 0.35:
                    axes[index] = round(rng.uniform(-1.0, 1.0), 3)
            if n_axes > 5 and rng.random() < 0.7:   # triggers rest at +1 once touched
                axes[2] = axes[2] if rng.random() < 0.3 else 1.0
                axes[5] = axes[5] if rng.random() < 0.3 else 1.0
            buttons = [1 if rng.random() < 0.12 else 0 for _ in range(n_buttons)]
            if rng.random() < 0.25:                 # a rest
                axes, buttons = [0.0] * n_axes, [0] * n_buttons
            elif rng.random() < 0.06:               # Back + Start, everything else centred
                axes = [0.0] * n_axes
                axes[2] = axes[5] = 1.0             # triggers at rest
                buttons = [0] * n_buttons
                buttons[6] = buttons[7] = 1
                hold, gap = 60, 0
            reading = (axes, buttons)
        hold -= 1
        joy = None
        if gap > 0:
            gap -= 1
        elif tick % 2 == 0:
            joy = reading
        fingers = round(rng.uniform(0.0, 7000.0), 1) if rng.random() < 0.05 else None
        out.append((now, joy, fingers))
    return out


def commands_record(commands) -> dict:
    return {'arm': None if commands.arm is None else list(commands.arm),
            'base': None if commands.base is None else list(commands.base),
            'fingers': commands.fingers, 'home': commands.home, 'mode': commands.mode,
            'control_mode': commands.control_mode, 'log': [list(line) for line in commands.log]}


def record(name: str, seed: int) -> dict:
    layout = load_layout(os.path.join(CONFIG, f'{name}.config.yaml'))
    n_axes, n_buttons = (6, 15) if name == 'xbox360_wireless' else (8, 11)
    core = TeleopCore(layout, TeleopSettings(rate=1.0 / TICK))
    inputs, outputs = stream(seed, n_axes, n_buttons), []
    for now, joy, fingers in inputs:
        if fingers is not None:
            core.set_finger_position(fingers)
        problems = core.on_joy(joy[0], joy[1], now) if joy is not None else []
        outputs.append({'problems': problems, **commands_record(core.tick(now))})
    return {'layout': name, 'seed': seed, 'inputs': inputs, 'outputs': outputs}


if __name__ == '__main__':
    json.dump({'commit': '51b319a', 'tick': TICK,
               'runs': [record(name, seed) for name, seed in RUNS]}, sys.stdout)
