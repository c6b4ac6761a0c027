"""benchmarks/bench_assist.py --rows: folds pooled, the users split by how they play, folds drawn from them."""
import importlib.util
import json
import os
import sys

import pytest

from lfd_actions.study.simulated_user import draw_profile

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..')
TASKS = ('place_in_bowl', 'stack_three')


@pytest.fixture(scope='module')
def bench():
    folder = os.path.join(ROOT, 'benchmarks')
    sys.path.insert(0, folder)  # its `figures` module
    try:
        spec = importlib.util.spec_from_file_location('bench_assist', os.path.join(folder, 'bench_assist.py'))
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.path.remove(folder)


def _row(kind, task, number, assist, seconds, effort, success=True, **extra):
    row = {'kind': kind, 'task': task, 'number': number, 'assist': assist, 'success': success,
           'seconds': seconds, 'input_effort': effort, 'path_length': 1.0, 'drift': 0.0, 'grasps': 1,
           'sim_s': seconds, 'cpu_s': 1.0, 'log': []}
    row.update(extra)
    return row


def _fold(path, users, effort_kept):
    """A bench --output of ``users``: blend halves each user's time and keeps ``effort_kept`` of the effort."""
    rows = []
    for task in TASKS:
        for u in users:
            seconds, effort = 40.0 + u % 7, 20.0 + u % 5
            rows += [_row('user', task, u, 'none', seconds, effort),
                     _row('user', task, u, 'blend', seconds / 2, effort * effort_kept)]
        for s in range(3):
            rows += [_row('scripted', task, s, 'none', 12.0, 16.0), _row('scripted', task, s, 'blend', 11.5, 15.5)]
    rows += [_row('change', 'stack_three', u, 'blend', 50.0, 20.0, after_turn_s=0.0, pulled_before=0.5)
             for u in users[:2]]
    rows.append(_row('nobody', 'place_in_bowl', 0, 'blend', 30.0, 0.0, success=False, sim_s=31.0))
    with open(path, 'w', encoding='utf-8') as handle:
        json.dump({'machine': {'cpus': 2}, 'wall_s': 10.0, 'trials': rows}, handle)
    return str(path)


def test_several_rows_files_pool_their_users_and_split_them_by_how_they_play(bench, tmp_path, capsys):
    first = _fold(tmp_path / 'a.json', list(range(1, 21)), 0.5)
    second = _fold(tmp_path / 'b.json', list(range(21, 41)), 0.5)
    out = tmp_path / 'pooled.json'
    assert bench.main(['--rows', first, second, '--output', str(out)]) == 0
    figures = json.loads(out.read_text())
    for task in TASKS:
        assert figures['table'][f'{task}/simulated users/none']['done'] == 40
        assert figures[f'targets_{task}']['effort_lower_percent'] == pytest.approx(50.0)
        # the scripted operator, the goal change and nobody come from the first file alone
        assert figures['table'][f'{task}/scripted operator/none']['trials'] == 3
    two = sum(draw_profile(u).axes == 2 for u in range(1, 41))
    assert 0 < two < 40
    assert figures['by_play']['place_in_bowl/2']['seconds']['pairs'] == two
    assert figures['by_play']['place_in_bowl/1']['seconds']['pairs'] == 40 - two
    text = capsys.readouterr().out
    assert f'place_in_bowl, users playing two axes at once: {two} users, {two} pairs: time 50.0% lower' in text
    assert 'goal change (block_3, then block_1), 2 users' in text


def test_the_same_user_in_two_files_is_refused_with_the_reason(bench, tmp_path, capsys):
    first = _fold(tmp_path / 'a.json', list(range(1, 21)), 0.5)
    again = _fold(tmp_path / 'b.json', list(range(15, 35)), 0.5)
    with pytest.raises(SystemExit):
        bench.main(['--rows', first, again])
    assert 'user 15 (place_in_bowl, none) is in' in capsys.readouterr().err


def test_drawn_folds_meet_a_target_as_often_as_the_users_carry_it(bench, tmp_path):
    users = list(range(1, 31))
    halved = tmp_path / 'halved.json'
    bench.main(['--rows', _fold(tmp_path / 'a.json', users, 0.5), '--draws', '40', '--output', str(halved)])
    draws = json.loads(halved.read_text())['draws']
    assert draws['place_in_bowl'] == {'time': 1.0, 'effort': 1.0, 'success': 1.0, 'all': 1.0}
    # effort only 10% lower for everyone: no fold of 20 meets the 30% target, the time target still
    tenth = tmp_path / 'tenth.json'
    assert bench.main(['--rows', _fold(tmp_path / 'b.json', users, 0.9), '--draws', '40',
                       '--output', str(tenth)]) == 1
    draws = json.loads(tenth.read_text())['draws']
    assert draws['stack_three']['effort'] == 0.0 and draws['stack_three']['time'] == 1.0
    assert draws['stack_three']['all'] == 0.0
