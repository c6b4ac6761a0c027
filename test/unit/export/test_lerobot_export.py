"""export_dataset on dataset files: read back with pyarrow, every value compared with its source.

The command is run as ``lfd_actions.export.command.main`` (the node only adds
a bag reader); ``export_reference`` works out each frame from the source.
"""
import json
import os

import numpy as np
import pytest

pa = pytest.importorskip('pyarrow', reason='pyarrow is in requirements.txt (and requirements-py38.txt)')
import pyarrow.parquet as pq  # noqa: E402

from export_reference import expected_episode  # noqa: E402
from lfd_actions.classify.synthetic import make_demonstration  # noqa: E402
from lfd_actions.dataset import Demonstration, read_dataset, write_dataset  # noqa: E402
from lfd_actions.export.command import main  # noqa: E402
from lfd_actions.export.lerobot_schema import check_dataset  # noqa: E402

LABELS = ('lift', 'push', 'sweep', 'grasp')


@pytest.fixture
def source(tmp_path):
    rng = np.random.default_rng(3)
    demos = [make_demonstration(LABELS[i % 4], rng) for i in range(9)]
    samples = demos[2].samples.copy()
    samples[0, 0] -= 20.0  # a stale first sample, as most real ones have
    demos[2] = Demonstration(samples, demos[2].label)
    path = tmp_path / 'demos.csv'
    write_dataset(str(path), demos)
    return str(path)


def read_back(root):
    info = json.load(open(os.path.join(root, 'meta', 'info.json')))
    data = pq.read_table(os.path.join(root, 'data', 'chunk-000', 'file-000.parquet'))
    episodes = pq.read_table(os.path.join(root, 'meta', 'episodes', 'chunk-000', 'file-000.parquet'))
    tasks = pq.read_table(os.path.join(root, 'meta', 'tasks.parquet'))
    return info, data, episodes.to_pylist(), tasks


def column(table, name):
    values = table.column(name).to_pylist()
    return np.array(values)


def test_every_value_reads_back_equal_to_its_source(source, tmp_path, capsys):
    out = str(tmp_path / 'lerobot')
    assert main([source, '--format', 'lerobot', '-o', out, '--fps', '30']) == 0
    assert 'exported 9 episodes' in capsys.readouterr().out
    info, data, episodes, tasks = read_back(out)
    demos = read_dataset(source).demonstrations
    task_names = column(tasks, '__index_level_0__').tolist()
    assert column(tasks, 'task_index').tolist() == list(range(len(task_names)))
    assert info['fps'] == 30 and info['total_episodes'] == 9 and info['lfd_actions']['action_source'] == 'state'
    assert info['total_frames'] == data.num_rows == sum(e['length'] for e in episodes)
    assert data.schema.field('observation.state').type == pa.list_(pa.float32(), 15)
    state, action = column(data, 'observation.state'), column(data, 'action')
    for e, d in zip(episodes, demos):
        rows = slice(e['dataset_from_index'], e['dataset_to_index'])
        held, expected_state, expected_action = expected_episode(d.samples, 30)
        assert e['length'] == len(held) and e['tasks'] == [d.label]
        assert column(data, 'sample_index')[rows].tolist() == held.tolist()
        assert np.array_equal(state[rows], expected_state.astype(np.float32))  # exact, in float32
        np.testing.assert_allclose(action[rows], expected_action.astype(np.float32), rtol=2e-6, atol=1e-6)
        assert column(data, 'frame_index')[rows].tolist() == list(range(len(held)))
        assert np.array_equal(column(data, 'timestamp')[rows], (np.arange(len(held)) / 30).astype(np.float32))
        assert set(column(data, 'episode_index')[rows]) == {e['episode_index']}
        assert {task_names[t] for t in column(data, 'task_index')[rows]} == {d.label}
    assert episodes[2]['length'] < (demos[2].times[-1] - demos[2].times[0]) * 30  # the stale sample dropped
    assert column(data, 'index').tolist() == list(range(data.num_rows))
    assert check_dataset(out) == []


def test_the_layout_is_what_the_reader_expects(source, tmp_path):
    out = str(tmp_path / 'lerobot')
    main([source, '-o', out])
    info, data, episodes, tasks = read_back(out)
    assert info['codebase_version'] == 'v3.0'
    assert info['data_path'] == 'data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet'
    assert info['video_path'] is None and info['splits'] == {'train': '0:9'}
    assert list(info['features'])[-5:] == ['timestamp', 'frame_index', 'episode_index', 'index', 'task_index']
    assert info['features']['observation.state']['names'][-1] == 'tool_qw'
    assert {'episode_index', 'tasks', 'length', 'data/chunk_index', 'data/file_index', 'dataset_from_index',
            'dataset_to_index', 'meta/episodes/chunk_index', 'meta/episodes/file_index',
            'stats/observation.state/mean', 'stats/action/q99'} <= set(episodes[0])
    pandas = json.loads(tasks.schema.metadata[b'pandas'])
    assert pandas['index_columns'] == ['__index_level_0__']
    stats = json.load(open(os.path.join(out, 'meta', 'stats.json')))
    state = column(data, 'observation.state').astype(np.float64)
    np.testing.assert_allclose(stats['observation.state']['mean'], state.mean(axis=0), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(stats['observation.state']['std'], state.std(axis=0), rtol=1e-6, atol=1e-12)
    assert stats['observation.state']['max'] == state.max(axis=0).tolist()
    assert stats['index']['count'] == [data.num_rows]


def break_it(root, how):
    """A copy of a good dataset, broken one way."""
    meta = os.path.join(root, 'meta')
    info_path = os.path.join(meta, 'info.json')
    info = json.load(open(info_path))
    data_path = os.path.join(root, 'data', 'chunk-000', 'file-000.parquet')
    if how == 'version':
        info['codebase_version'] = 'v2.1'
    elif how == 'feature':
        info['features']['observation.state']['shape'] = [14]
    elif how == 'frames':
        info['total_frames'] += 1
    elif how in ('column', 'timestamps', 'task order'):
        table = pq.read_table(data_path if how != 'task order' else os.path.join(meta, 'tasks.parquet'))
        if how == 'column':
            table = table.drop(['action'])
        elif how == 'timestamps':
            stamps = np.array(table.column('timestamp').to_pylist(), dtype=np.float32) * 1.01
            table = table.set_column(table.column_names.index('timestamp'), 'timestamp', pa.array(stamps))
        else:
            table = table.set_column(0, 'task_index', pa.array(list(range(table.num_rows))[::-1]))
        pq.write_table(table, data_path if how != 'task order' else os.path.join(meta, 'tasks.parquet'))
    elif how == 'stats':
        os.remove(os.path.join(meta, 'stats.json'))
    json.dump(info, open(info_path, 'w'))


@pytest.mark.parametrize('how, found', [
    ('version', 'codebase_version'), ('feature', 'observation.state'), ('frames', 'frames'),
    ('column', 'columns'), ('timestamps', 'timestamps'), ('task order', 'row order'), ('stats', 'stats.json')])
def test_the_layout_check_finds_each_break(source, tmp_path, how, found):
    out = str(tmp_path / 'lerobot')
    main([source, '-o', out])
    break_it(out, how)
    problems = check_dataset(out)
    assert problems and any(found in p for p in problems), problems


def test_bad_input_is_a_clear_error_and_nothing_is_written(source, tmp_path, capsys):
    empty = tmp_path / 'empty.csv'
    empty.write_text('')
    out = tmp_path / 'out'
    assert main([str(empty), '-o', str(out)]) == 1
    assert 'holds no demonstration' in capsys.readouterr().err
    assert sorted(os.listdir(str(tmp_path))) == ['demos.csv', 'empty.csv']  # no DIR, no partial one

    out.mkdir()
    (out / 'keep.txt').write_text('mine')
    assert main([source, '-o', str(out)]) == 1
    assert 'exists and is not empty' in capsys.readouterr().err
    assert os.listdir(str(out)) == ['keep.txt'] and (out / 'keep.txt').read_text() == 'mine'

    unlabelled = tmp_path / 'group.csv'
    write_dataset(str(unlabelled), [Demonstration(d.samples, '') for d in read_dataset(source).demonstrations[:2]])
    assert main([str(unlabelled), '-o', str(tmp_path / 'new')]) == 1
    assert 'give their task with --task' in capsys.readouterr().err
    assert not (tmp_path / 'new').exists()
    assert main([str(unlabelled), '-o', str(tmp_path / 'new'), '--task', 'grasp then lift']) == 0
    info, _, episodes, _ = read_back(str(tmp_path / 'new'))
    assert episodes[0]['tasks'] == ['grasp then lift'] and info['total_tasks'] == 1

    assert main([source, '-o', str(tmp_path / 'c'), '--action', 'commands']) == 1
    assert 'hold no driver commands' in capsys.readouterr().err
    assert main([source, 'x.bag', '-o', str(tmp_path / 'd')]) == 1
    assert 'reading bags needs ROS' in capsys.readouterr().err
    assert not (tmp_path / 'c').exists() and not (tmp_path / 'd').exists()


def test_an_existing_empty_directory_is_filled(source, tmp_path):
    out = tmp_path / 'ready'
    out.mkdir()
    assert main([source, '-o', str(out)]) == 0
    assert check_dataset(str(out)) == []
