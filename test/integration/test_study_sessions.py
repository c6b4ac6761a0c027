"""Whole trials in-process, through the pad: scripted operator -> Joy -> teleop -> arm -> detector.

One trial of each kind here (in test/integration: a few seconds of CPU each, so they run once,
not again under Python 3.8); the benchmark (benchmarks/bench_study.py) runs ten seeded trials of
each task and layout.
"""
import os

import pytest

from lfd_actions.arm.scene import connect, disconnect
from lfd_actions.study.session import run_session
from lfd_actions.study.tasks import task
from lfd_actions.teleop.joy_layout import load_layout

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
URDF = os.path.join(ROOT, 'urdf', 'mico.urdf')
WIRED = os.path.join(ROOT, 'config', 'xbox360.config.yaml')
KINOVA_JOYSTICK = os.path.join(ROOT, 'config', 'kinova_joystick.config.yaml')


@pytest.fixture
def client():
    client = connect()
    yield client
    disconnect(client)


@pytest.mark.parametrize('name, layout, seed', [
    ('place_in_bowl', WIRED, 11), ('stack_three', WIRED, 12), ('place_in_bowl', KINOVA_JOYSTICK, 13)],
    ids=['place_in_bowl-xbox360', 'stack_three-xbox360', 'place_in_bowl-kinova_joystick'])
def test_the_scripted_operator_does_the_task_through_the_pad(client, name, layout, seed):
    result = run_session(client, URDF, task(name), load_layout(layout), 'scripted', seed=seed,
                         time_limit=90.0)
    assert result.outcome.success, (result.verdict, result.operator_log)
    assert 5.0 < result.outcome.seconds < 90.0
    assert result.grasps == (2 if name == 'stack_three' else 1)
    assert (result.mode_changes > 0) == (layout == KINOVA_JOYSTICK)
    assert result.path_length > 0.3


def test_nobody_at_the_pad_never_succeeds(client):
    result = run_session(client, URDF, task('place_in_bowl'), load_layout(WIRED), 'none', seed=11,
                         time_limit=8.0)
    assert not result.outcome.success and result.outcome.seconds == 8.0
    assert result.outcome.inputs == 0 and result.grasps == 0


def test_nobody_at_the_pad_with_assistance_on_the_arm_does_not_move(client):
    result = run_session(client, URDF, task('place_in_bowl'), load_layout(WIRED), 'none', seed=11,
                         time_limit=8.0, assist='blend')
    assert not result.outcome.success and result.outcome.inputs == 0
    assert result.drift < 0.001 and result.input_effort == 0.0 and result.assist == 'blend'


def test_a_simulated_user_does_the_task_with_assistance_and_its_effort_is_counted(client):
    result = run_session(client, URDF, task('place_in_bowl'), load_layout(WIRED), 'simulated_user', seed=5,
                         user=5, time_limit=120.0, assist='blend', trace=True)
    assert result.outcome.success, (result.verdict, result.operator_log)
    assert 0.0 < result.input_effort < result.outcome.seconds * 3
    assisted = [share for _, goal, share in result.trace if goal]
    assert assisted and max(assisted) > 0.5  # the assistance took a share
    assert {goal for _, goal, _ in result.trace if goal} <= {'grasp block_1', 'place block_1 in bowl'}
