"""assist: none leaves the teleop's commands as they were before assistance existed.

``data/teleop_commands_51b319a.json.gz`` holds a seeded Joy stream over the three layouts and
the commands the TeleopCore of commit 51b319a gave for it (``teleop_golden.py``, with the Y
presses that now toggle assistance). Today's chain, TeleopCore and then an ``Assistant`` with
mode 'none', must give the very same commands, tick by tick, while the assistant is told the
hand's pose and a scene with blocks all the while.
"""
import gzip
import json
import os

import numpy as np
import pytest

from lfd_actions.arm.scene import ObjectState
from lfd_actions.assist.assistant import AssistSettings, Assistant
from lfd_actions.study.goals import goals_from_objects
from lfd_actions.teleop.config import TeleopSettings
from lfd_actions.teleop.core import TeleopCore
from lfd_actions.teleop.joy_layout import load_layout
from teleop_golden import CONFIG, commands_record

GOLDEN = os.path.join(os.path.dirname(__file__), 'data', 'teleop_commands_51b319a.json.gz')
with gzip.open(GOLDEN, 'rt', encoding='utf-8') as handle:
    RECORDED = json.load(handle)
BLOCK = ObjectState(np.array([0.48, -0.06, 0.025]), np.array([0.0, 0.0, 0.0, 1.0]), np.zeros(3), np.zeros(3))


def replay(run, mode='none'):
    layout = load_layout(os.path.join(CONFIG, f'{run["layout"]}.config.yaml'))
    core = TeleopCore(layout, TeleopSettings(rate=1.0 / RECORDED['tick']))
    assistant = Assistant(AssistSettings(mode=mode), goals_from_objects)
    outputs, toggles = [], 0
    for now, joy, fingers in run['inputs']:
        if fingers is not None:
            core.set_finger_position(fingers)
        assistant.set_hand([0.3, -0.1, 0.2], np.eye(3), now)
        assistant.set_objects({'block_1': BLOCK}, now)
        problems = core.on_joy(joy[0], joy[1], now) if joy is not None else []
        commands = core.tick(now)
        if commands.assist_toggle:
            toggles += 1
            assistant.toggle()
        commands.arm = assistant.step(commands.arm, now, RECORDED['tick']).arm
        outputs.append({'problems': problems, **commands_record(commands)})
    return outputs, toggles


@pytest.mark.parametrize('index', range(len(RECORDED['runs'])),
                         ids=[f'{r["layout"]}-{r["seed"]}' for r in RECORDED['runs']])
def test_assist_none_gives_the_commands_of_before(index):
    run = RECORDED['runs'][index]
    outputs, toggles = replay(run)
    assert toggles > 0  # Y was pressed: the button exists and does nothing
    for tick, (got, expected) in enumerate(zip(outputs, run['outputs'])):
        assert got == expected, f'tick {tick} of {run["layout"]} (seed {run["seed"]})'
    assert len(outputs) == len(run['outputs'])


def test_the_comparison_sees_blending():
    # The golden stream with a block ahead of a held stick: with assistance on the commands
    # differ from the recorded ones, so the comparison above can fail.
    run = dict(RECORDED['runs'][1])
    reading = [[0.0, 0.6, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11]  # left stick up: +x
    run['inputs'] = [(now, reading if tick % 2 == 0 else None, None)
                     for tick, (now, _, _) in enumerate(run['inputs'][:200])]
    none, _ = replay(run)
    blended, _ = replay(run, mode='blend')
    moving = [tick for tick, out in enumerate(none) if out['arm'] and any(out['arm'])]
    assert moving and all(none[t]['arm'][1] == 0.0 for t in moving)  # straight +x
    assert any(blended[t]['arm'] != none[t]['arm'] for t in moving)
