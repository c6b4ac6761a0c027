"""The program file: written, read back, and every kind of bad file refused with its file, line and reason."""
import os

import numpy as np
import pytest

from lfd_actions.task import program as program_module
from lfd_actions.task.program import (Program, ProgramError, Step, dump_program, load_program, parse_program,
                                      save_program)

DOWN = np.array([1.0, 0.0, 0.0, 0.0])


def example() -> Program:
    path = np.array([[0.0, 0.3, -0.1, 0.2, 1, 0, 0, 0], [0.1, 0.3, -0.1, 0.18, 1, 0, 0, 0],
                     [0.2, 0.3, -0.1, 0.16, 1, 0, 0, 0], [0.3, 0.3, -0.1, 0.15, 1, 0, 0, 0]], float)
    return Program('place_in_bowl', [
        Step('push', 'block_1', np.array([0.0, 0.0, 0.125]), DOWN, 'none', 3.2, 0.02, 0.2,
             sources=['demos.csv:1 [0:157]'], path=path),
        Step('grasp', 'block_1', np.array([0.001, -0.002, 0.0288]), DOWN, 'close', 1.5),
        Step('sweep', 'bowl', np.array([0.0, 0.0, 0.15]), DOWN, 'none', 2.0, carries='block_1',
             held_at=np.array([0.0, 0.0, 0.03])),
        Step('grasp', 'base', np.array([0.4, 0.2, 0.1]), DOWN, 'open', 0.7),
    ], ["demos.csv:1", "it's here.csv:2"], fingers_at_start='open')


def test_a_program_written_reads_back_the_same():
    original = example()
    text = dump_program(original)
    read = parse_program(text, 'p.yaml')
    assert read.task == 'place_in_bowl' and read.learned_from == original.learned_from
    assert read.fingers_at_start == 'open' and parse_program(BY_HAND).fingers_at_start == 'none'
    assert read.objects == ['block_1', 'bowl'] == original.objects
    for got, wanted in zip(read.steps, original.steps):
        assert (got.label, got.frame, got.fingers, got.carries, got.sources) == \
            (wanted.label, wanted.frame, wanted.fingers, wanted.carries, wanted.sources)
        np.testing.assert_allclose(got.position, wanted.position, atol=1e-4)
        np.testing.assert_allclose(got.orientation, wanted.orientation, atol=1e-4)
        assert got.duration == pytest.approx(wanted.duration, abs=0.005)
        assert (got.tolerance, got.turn_tolerance) == pytest.approx((wanted.tolerance, wanted.turn_tolerance))
    np.testing.assert_allclose(read.steps[0].path, original.steps[0].path, atol=1e-4)
    np.testing.assert_allclose(read.steps[2].held_at, (0.0, 0.0, 0.03))
    assert read.steps[1].path is None and read.steps[1].line == text.splitlines().index('- label: grasp') + 1


BY_HAND = ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0.3, 0, 0.3], '
           'orientation: [0, 0, 0, 1.02]}\n')


def test_a_step_written_by_hand_takes_the_defaults():
    read = parse_program(BY_HAND)
    step = read.steps[0]
    assert (step.fingers, step.duration, step.path, step.carries) == ('none', 2.0, None, '')
    np.testing.assert_allclose(step.orientation, (0, 0, 0, 1))  # a norm near 1 is made 1
    assert step.line == 3


BAD = [
    ('task: [unclosed\n', 2, 'not YAML'),  # where the parser noticed: the end
    ('', None, 'empty'),
    ('- a list\n', 1, 'the program must be a mapping'),
    ('task: t\n', 1, "the program has no 'steps'"),
    ('task: t\nsteps: []\n', 2, 'the program has no steps'),
    ('task: t\nstep: []\n', 2, "unknown key 'step'"),
    ('task: [1]\nsteps: [x]\n', 1, 'task must be a name'),
    ('task: t\nsteps:\n- label: lift\n', 3, "step 1 has no 'frame'"),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0], orientation: [0, 0, 0, 1]}\n', 5,
     'step 1: goal position must be 3 numbers, got 2'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, .inf], orientation: [0, 0, 0, 1]}\n',
     5, 'goal position must be a finite number'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal:\n    position: [0, 0, 0]\n'
     '    orientation: [0, 0, 0, 0.5]\n',
     7, 'must be a unit quaternion'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0]}\n', 5,
     'goal needs position and orientation'),
    ('task: t\nsteps:\n- label: lift,push\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n',
     3, 'not a single token'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n'
     '  fingers: squeeze\n', 6, 'fingers must be none, open or close'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n'
     '  duration: 0\n', 6, 'duration must be a number > 0'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n'
     '  held_at: [0, 0, 0]\n', 6, 'held_at needs carries'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n'
     '  speed: 2\n', 6, "step 1: unknown key 'speed'"),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n'
     '  path: [[0, 0, 0, 0, 0, 0, 0, 1]]\n', 6, 'needs 4 rows or more'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n'
     '  path: [[0, 0, 0, 0, 0, 0, 0, 1], [0, 0, 0, 0, 0, 0, 0, 1], [1, 0, 0, 0, 0, 0, 0, 1],'
     ' [2, 0, 0, 0, 0, 0, 0, 1]]\n',
     6, 'its times must increase'),
    ('task: t\nsteps:\n- label: lift\n  frame: base\n  goal: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n'
     '  tolerance: {position: -1}\n', 6, 'tolerance position must be a number > 0'),
    ('task: t\nsteps:\n- label: lift\n  label: push\n', 4, "'label' given twice"),
    ('task: t\nfingers_at_start: half\nsteps: [x]\n', 2, 'fingers_at_start must be none, open or close'),
]


@pytest.mark.parametrize('text, line, why', BAD)
def test_a_bad_program_is_refused_with_its_file_line_and_reason(tmp_path, text, line, why):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ProgramError) as raised:
        load_program(str(path))
    error = raised.value
    assert why in error.reason, str(error)
    assert error.line == line and error.path == str(path)
    assert str(error).startswith(f'{path}:{line}: ' if line else f'{path}: ')


def test_a_missing_file_or_a_directory_is_refused(tmp_path):
    with pytest.raises(ProgramError, match='no such file'):
        load_program(str(tmp_path / 'none.yaml'))
    with pytest.raises(ProgramError, match='is a directory'):
        load_program(str(tmp_path))


def test_an_unknown_label_is_refused_at_its_steps_line(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text(dump_program(example()).replace('label: sweep', 'label: wave'))
    program = load_program(str(path))
    program.check_labels(['grasp', 'push', 'sweep', 'wave'])
    with pytest.raises(ProgramError) as raised:
        program.check_labels(['grasp', 'push', 'sweep'])
    assert raised.value.line == program.steps[2].line
    assert "step 3: no primitive 'wave' is known (labels: grasp, push, sweep)" in str(raised.value)


def test_saving_replaces_the_file_whole_or_not_at_all(tmp_path, monkeypatch):
    path = str(tmp_path / 'p.yaml')
    save_program(path, example())
    before = open(path).read()
    assert load_program(path).task == 'place_in_bowl'

    def broken(program):
        raise OSError(28, 'No space left on device')
    monkeypatch.setattr(program_module, 'dump_program', broken)
    with pytest.raises(OSError):
        save_program(path, example())
    assert open(path).read() == before
    assert os.listdir(tmp_path) == ['p.yaml']
