"""rosrun lfd_actions export_dataset, as docs/recording.md gives it: bags and the real files, read back.

Each dataset is read back with pyarrow (and its videos with PyAV) and every
value compared with its source: the bag's messages, or the dataset file's
numbers, through the plain reference of test/unit/export_reference.py.
"""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'unit'))
from export_reference import expected_episode  # noqa: E402

from capture_bags import CAMERA, expected_capture, read_capture, write_capture  # noqa: E402

REAL_FILES = ('test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv')


def export(*arguments):
    return subprocess.run(['rosrun', 'lfd_actions', 'export_dataset', *arguments], capture_output=True,
                          text=True, timeout=300)


def tables(root):
    import pyarrow.parquet as pq
    data = pq.read_table(os.path.join(root, 'data', 'chunk-000', 'file-000.parquet')).to_pydict()
    episodes = pq.read_table(os.path.join(root, 'meta', 'episodes', 'chunk-000', 'file-000.parquet')).to_pylist()
    info = json.load(open(os.path.join(root, 'meta', 'info.json')))
    return info, {k: np.array(v) for k, v in data.items()}, episodes


def test_a_capture_bag_with_commands_and_a_camera_reads_back_equal(ros_workspace, tmp_path):
    import av
    from lfd_actions.export.lerobot_schema import check_dataset
    bag = str(tmp_path / 'capture_2026-12-24-10-00-00.bag')
    write_capture(bag)
    out = str(tmp_path / 'dataset')
    done = export(bag, '--format', 'lerobot', '-o', out, '--task', 'lift the block')
    assert done.returncode == 0, done.stderr
    assert 'action: commands' in done.stdout and '1 camera(s) as video' in done.stdout
    info, data, episodes = tables(out)
    assert info['lfd_actions']['action_source'] == 'commands' and episodes[0]['tasks'] == ['lift the block']
    index, state, action, images = expected_capture(bag)
    assert data['sample_index'].tolist() == index.tolist()
    assert np.array_equal(data['observation.state'], state.astype(np.float32))
    assert np.array_equal(data['action'], action.astype(np.float32))
    assert data['action'][:, 0].max() == np.float32(0.04) and data['action'][-1, 0] == 0  # stopped after 0.25 s
    assert data['action'][-1, 6] == np.float32(7200 * 0.7 / 5000) != data['action'][0, 6]  # the goal, once sent
    key = 'observation.images.xtion_camera'
    assert info['features'][key]['shape'] == [48, 64, 3] and info['features'][key]['info']['video.fps'] == 40
    video = os.path.join(out, 'videos', key, 'chunk-000', 'file-000.mp4')
    with av.open(video) as container:
        frames = [f.to_ndarray(format='rgb24') for f in container.decode(video=0)]
    assert len(frames) == len(index) == episodes[0]['length']
    assert all(np.array_equal(a, b) for a, b in zip(frames, images))  # lossless: every pixel
    raw = read_capture(bag)
    assert images[0].tobytes() == raw[CAMERA]['values'][0].tobytes()  # the episode starts at the first image
    assert check_dataset(out) == []


def test_a_bag_without_arm_topics_is_refused_and_nothing_is_written(ros_workspace, tmp_path):
    bag = str(tmp_path / 'camera_only.bag')
    write_capture(bag, arm=False, commands=False)
    out = tmp_path / 'dataset'
    done = export(bag, '-o', str(out), '--task', 'lift')
    assert done.returncode == 1
    assert 'no arm topics' in done.stderr and 'xtion_camera/rgb/image_raw (sensor_msgs/Image)' in done.stderr
    assert 'nothing written' in done.stderr and 'Traceback' not in done.stderr
    assert os.listdir(str(tmp_path)) == ['camera_only.bag']
    done = export(str(tmp_path / 'missing.bag'), '-o', str(out), '--task', 'lift')
    assert done.returncode == 1 and 'cannot read the bag' in done.stderr and not out.exists()


def test_a_bag_and_a_dataset_file_go_together_with_the_states_differences(ros_workspace, tmp_path):
    bag = str(tmp_path / 'arm.bag')
    write_capture(bag, camera=False)
    csv = os.path.join(os.environ['LFD_ACTIONS_ROOT'], 'data', 'default_demonstrations.csv') \
        if 'LFD_ACTIONS_ROOT' in os.environ else None
    if csv is None:
        pytest.skip('needs LFD_ACTIONS_ROOT (./env.sh sets it)')
    done = export(bag, csv, '-o', str(tmp_path / 'mixed'), '--task', 'demonstrate')
    assert done.returncode == 0, done.stderr
    assert 'action: state' in done.stdout  # the file holds no commands, so neither episode uses them
    info, data, episodes = tables(str(tmp_path / 'mixed'))
    assert len(episodes) == 81 and info['lfd_actions']['sources'][0] == bag
    camera = str(tmp_path / 'cam.bag')
    write_capture(camera)
    done = export(camera, csv, '-o', str(tmp_path / 'no'), '--task', 'x')
    assert done.returncode == 1 and 'cameras differ' in done.stderr and not (tmp_path / 'no').exists()


def test_the_real_demonstrations_read_back_equal(ros_workspace, real_data, tmp_path):
    from lfd_actions.dataset import read_dataset
    paths = [os.path.join(real_data, name) for name in REAL_FILES]
    out = str(tmp_path / 'real')
    done = export(*paths, '--format', 'lerobot', '-o', out)
    assert done.returncode == 0, done.stderr
    info, data, episodes = tables(out)
    demos = [d for path in paths for d in read_dataset(path).demonstrations]
    assert len(episodes) == len(demos) == 103 and info['total_tasks'] == 4
    for e, d in zip(episodes, demos):
        rows = slice(e['dataset_from_index'], e['dataset_to_index'])
        held, state, action = expected_episode(d.samples, 40)
        assert data['sample_index'][rows].tolist() == held.tolist(), d.source
        assert np.array_equal(data['observation.state'][rows], state.astype(np.float32)), d.source
        np.testing.assert_allclose(data['action'][rows], action.astype(np.float32), rtol=2e-6, atol=2e-6)
        assert e['tasks'] == [d.label] and info['lfd_actions']['sources'][e['episode_index']] == d.source
