"""A task taught in-process and learned as the user learns it: the scripted operator's demonstration through
the pad, ``rosrun lfd_actions learn_task`` on it, the program performed on a layout the demonstration did
not see (and its base-frame replay missing there), and learn_task's and perform's refusals of bad input.

One demonstration for the module (a few seconds of CPU); the benchmark (benchmarks/bench_tasks.py) runs
twenty layouts at each spread, and test/ros/task.test the same chain through ROS.
"""
import dataclasses
import json
import os
import shutil
import subprocess

import pytest

from lfd_actions.arm.scene import connect, disconnect
from lfd_actions.dataset import append_demonstration, read_dataset
from lfd_actions.perform.library import Library
from lfd_actions.study.tasks import spread_scene, task
from lfd_actions.task.program import load_program
from lfd_actions.task.simulated import demonstrate, perform_trial
from lfd_actions.teleop.joy_layout import load_layout

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
URDF = os.path.join(ROOT, 'urdf', 'mico.urdf')
DEFAULT = os.path.join(ROOT, 'data', 'default_demonstrations.csv')


def rosrun(*arguments, timeout=300):
    return subprocess.run(['rosrun', 'lfd_actions', *arguments], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """The scripted operator's place_in_bowl through the pad on the task's own scene, as a dataset file."""
    folder = tmp_path_factory.mktemp('task')
    client = connect()
    try:
        result, demo = demonstrate(client, URDF, task('place_in_bowl'),
                                   load_layout(os.path.join(ROOT, 'config', 'xbox360.config.yaml')), 0)
    finally:
        disconnect(client)
    assert result.outcome.success, result.verdict
    path = str(folder / 'demos.csv')
    append_demonstration(path, demo)
    return path


def moved_layout(spread, seed):
    chosen = task('place_in_bowl')
    return dataclasses.replace(chosen, scene=spread_scene(chosen, spread, seed))


def test_learned_and_performed_where_the_objects_now_stand_and_the_base_replay_misses(ros_workspace, recorded):
    folder = os.path.dirname(recorded)
    program, replay = os.path.join(folder, 'place.yaml'), os.path.join(folder, 'replay.yaml')
    learned = rosrun('learn_task', recorded, '--task', 'place_in_bowl', '-o', program, '--json')
    assert learned.returncode == 0, learned.stderr
    report = json.loads(learned.stdout)
    assert report['program'] == program and report['learned_from'] == [f'{recorded}:1']
    assert [s['fingers'] for s in report['steps'] if s['fingers'] != 'none'] == ['close', 'open']
    assert rosrun('learn_task', recorded, '--task', 'place_in_bowl', '-o', replay, '--frames', 'base').returncode == 0
    library = Library(read_dataset(DEFAULT).demonstrations)
    # seed 104 at spread 0.08: the block stands 8 cm from where it was demonstrated
    layout = moved_layout(0.08, 104)
    client = connect()
    try:
        performed = perform_trial(client, URDF, layout, 104, load_program(program), library)
        replayed = perform_trial(client, URDF, layout, 104, load_program(replay), library)
    finally:
        disconnect(client)
    assert performed.outcome.success, (performed.verdict, [s.message for s in performed.steps])
    assert performed.performed and performed.outcome.seconds < 30.0
    assert not replayed.outcome.success  # where the hand was, the block is not
    assert replayed.verdict.startswith('block_1 is not inside the rim')


def test_learn_task_refuses_bad_input_with_one_line_and_writes_nothing(ros_workspace, recorded, tmp_path):
    program = tmp_path / 'p.yaml'
    program.write_text('kept\n')
    blind = tmp_path / 'blind.csv'
    shutil.copy(recorded, blind)  # the dataset without its objects
    cases = [
        ((recorded, '--task', 'stack_three'), "no demonstration of 'stack_three' in", 'labels there: place_in_bowl'),
        ((str(blind), '--task', 'place_in_bowl'), 'blind.csv:1: the demonstration watched no objects', ''),
        (('/no/such.csv', '--task', 'place_in_bowl'), 'no such file', ''),
    ]
    for arguments, expected, also in cases:
        result = rosrun('learn_task', *arguments, '-o', str(program))
        assert result.returncode == 1, (arguments, result.stderr)
        assert result.stderr.startswith('learn_task: ') and expected in result.stderr and also in result.stderr
        assert result.stderr.strip().count('\n') == 0, result.stderr
        assert program.read_text() == 'kept\n'
    result = rosrun('learn_task', recorded, '--task', 'place_in_bowl', '-o', str(tmp_path / 'no' / 'p.yaml'))
    assert result.returncode == 1 and 'no such directory' in result.stderr
    assert rosrun('learn_task', recorded, '-o', str(program)).returncode == 2  # no --task


def test_perform_refuses_a_program_that_does_not_parse_before_sending_anything(ros_workspace, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('task: t\nsteps:\n- label: lift\n  frame: base\n'
                   '  goal: {position: [0, 0], orientation: [0, 0, 0, 1]}\n')
    result = rosrun('perform', '--task', str(bad), timeout=300)
    assert result.returncode == 1
    assert result.stderr.strip() == f'perform: {bad}:5: step 1: goal position must be 3 numbers, got 2'
    both = rosrun('perform', 'lift', '--task', str(bad), timeout=300)
    assert both.returncode == 2 and 'not both' in both.stderr
