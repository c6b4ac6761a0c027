"""study_plan: every task with every controller, orders rotated across participants."""
from collections import Counter

import pytest

from lfd_actions.study.plan import main, plan

TASKS = ['place_in_bowl', 'stack_three', 'pour']
CONTROLLERS = ['xbox360', 'kinova_joystick']


def test_every_participant_does_every_task_with_every_controller_once():
    steps = plan(6, TASKS, CONTROLLERS)
    assert len(steps) == 6 * 3 * 2
    for participant in {s[0] for s in steps}:
        mine = [(task, controller) for p, _, task, controller in steps if p == participant]
        assert sorted(mine) == sorted((t, c) for t in TASKS for c in CONTROLLERS)


def test_controller_and_task_orders_are_balanced():
    steps = plan(6, TASKS, CONTROLLERS)
    first = Counter(controller for _, step, _, controller in steps if step == 1)
    assert first == {'xbox360': 3, 'kinova_joystick': 3}
    first_task = Counter(task for _, step, task, _ in steps if step == 1)
    assert first_task == {t: 2 for t in TASKS}
    # within a task, each controller comes first for half the participants
    for task in TASKS:
        leading = Counter(next(c for p2, _, t, c in steps if p2 == p and t == task)
                          for p in {s[0] for s in steps})
        assert leading == {'xbox360': 3, 'kinova_joystick': 3}


@pytest.mark.parametrize('arguments, message', [
    (['--participants', '0', '--controllers', 'a', 'b'], 'at least 1'),
    (['--participants', '2', '--controllers', 'a'], 'two or more distinct'),
    (['--participants', '2', '--controllers', 'a', 'a'], 'two or more distinct'),
    (['--participants', '2', '--tasks', 'juggle', '--controllers', 'a', 'b'], "unknown task 'juggle'"),
])
def test_bad_arguments_are_refused(arguments, message, capsys):
    assert main(arguments) == 2
    assert message in capsys.readouterr().err


def test_the_cli_prints_rows_commands_and_an_imbalance(capsys):
    assert main(['--participants', '3', '--tasks', 'place_in_bowl', '--controllers', 'xbox360',
                 'kinova_joystick']) == 0
    out, err = capsys.readouterr()
    assert out.splitlines() == ['participant,step,task,controller', 'P01,1,place_in_bowl,xbox360',
                                'P01,2,place_in_bowl,kinova_joystick', 'P02,1,place_in_bowl,kinova_joystick',
                                'P02,2,place_in_bowl,xbox360', 'P03,1,place_in_bowl,xbox360',
                                'P03,2,place_in_bowl,kinova_joystick']
    assert 'not balanced' in err
    assert main(['--participants', '2', '--tasks', 'pour', '--controllers', 'xbox360', 'kinova_joystick',
                 '--commands', '--trials', '/data/t.csv']) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == ('roslaunch lfd_actions study.launch task:=pour controller:=xbox360 participant:=P01 '
                      'trials:=/data/t.csv operator:=pad')
