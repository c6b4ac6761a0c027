#!/usr/bin/env python3
"""LeRobot's own reader on an export_dataset directory: every frame compared with what it must hold.

Runs in .venv-lerobot (lerobot 0.4.4; requirements-lerobot.txt), never in
the project's venv, offline (HF_HUB_OFFLINE=1, a local root):

    lerobot_reader.py check DIR EXPECTED.npz   # LeRobotDataset(root=DIR)[i] for every frame i
    lerobot_reader.py write DIR OUT            # the same frames written by LeRobot's own writer, timed

``check``: EXPECTED.npz (written by bench_export.py from the sources, not
from the export) holds per frame ``state``, ``action``, ``sample_index``,
``episode_index``, ``task``, and where they apply ``subtask`` and
``image.<key>`` (uint8 height x width x 3). Every value read through the
reader must be equal (float32 for state and action, the pixels exactly),
but an action computed from the state (``action_tolerance`` in the file:
the reference computes it by other arithmetic) within that tolerance.
Prints one JSON line; exit status 1 when anything differs.

``write``: the peer of the export's timing: LeRobot's LeRobotDataset.create,
add_frame for every frame and save_episode, on frames already computed
(read from DIR), so it does less than export_dataset does.
"""
import json
import os
import sys
import time

os.environ.setdefault('HF_HUB_OFFLINE', '1')

import numpy as np  # noqa: E402


def load(root, backend='pyav'):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    return LeRobotDataset('local/' + os.path.basename(os.path.abspath(root)), root=root, video_backend=backend)


def check(root, expected_path):
    import lerobot
    started = time.perf_counter()
    dataset = load(root)
    loaded = time.perf_counter() - started
    expected = np.load(expected_path, allow_pickle=False)
    count = len(expected['state'])
    differences = {}
    images = [k for k in expected.files if k.startswith('image.')]
    # The state's differences are computed (here by other arithmetic): equal within this; copies exactly.
    tolerance = float(expected['action_tolerance']) if 'action_tolerance' in expected.files else 0.0

    def differ(name, index, got, want):
        differences.setdefault(name, []).append(int(index))
        if len(differences[name]) == 1:
            print(f'frame {index} {name}: read {got!r}, want {want!r}', file=sys.stderr)

    if len(dataset) != count:
        differ('frames', -1, len(dataset), count)
    started = time.perf_counter()
    for i in range(min(count, len(dataset))):
        item = dataset[i]
        for name, key in (('state', 'observation.state'), ('action', 'action')):
            got, want = item[key].numpy(), expected[name][i].astype(np.float32)
            same = np.array_equal(got, want) if name == 'state' or not tolerance else \
                np.allclose(got, want, rtol=tolerance, atol=tolerance)
            if got.dtype != np.float32 or not same:
                differ(name, i, got, expected[name][i])
        for name in ('sample_index', 'episode_index'):
            if int(item[name]) != int(expected[name][i]):
                differ(name, i, int(item[name]), int(expected[name][i]))
        if abs(float(item['timestamp']) - float(expected['timestamp'][i])) > 1e-6:
            differ('timestamp', i, float(item['timestamp']), float(expected['timestamp'][i]))
        if item['task'] != str(expected['task'][i]):
            differ('task', i, item['task'], str(expected['task'][i]))
        if 'subtask' in expected.files and item.get('subtask') != str(expected['subtask'][i]):
            differ('subtask', i, item.get('subtask'), str(expected['subtask'][i]))
        for key in images:
            pixels = np.round(item[key[len('image.'):]].numpy() * 255).astype(np.uint8).transpose(1, 2, 0)
            if not np.array_equal(pixels, expected[key][i]):
                differ(key, i, f'{np.abs(pixels.astype(int) - expected[key][i]).max()} levels off', 'equal')
    read = time.perf_counter() - started
    backends = ['pyav']
    if images and torchcodec_state() == 'loads':  # LeRobot's default decoder, where FFmpeg's libraries are
        backends.append('torchcodec')
        again = load(root, 'torchcodec')
        for i in range(min(count, len(again))):
            item = again[i]
            for key in images:
                pixels = np.round(item[key[len('image.'):]].numpy() * 255).astype(np.uint8).transpose(1, 2, 0)
                if not np.array_equal(pixels, expected[key][i]):
                    differ(key + ' (torchcodec)', i, 'differs', 'equal')
    checked = ['state', f'action (within {tolerance:g})' if tolerance else 'action', 'sample_index',
               'episode_index', 'timestamp', 'task']
    checked += (['subtask'] if 'subtask' in expected.files else []) + images
    print(json.dumps({'lerobot': lerobot.__version__, 'episodes': dataset.num_episodes, 'frames': len(dataset),
                      'checked': checked, 'differing': {k: len(v) for k, v in differences.items()},
                      'load_seconds': round(loaded, 3), 'read_seconds': round(read, 3),
                      'video_backends': backends if images else [], 'torchcodec': torchcodec_state()}))
    return 1 if differences else 0


def torchcodec_state():
    """Whether LeRobot's default video decoder loads here (it needs FFmpeg's shared libraries)."""
    try:
        import torchcodec.decoders  # noqa: F401
        return 'loads'
    except Exception as error:  # RuntimeError naming the FFmpeg versions it tried
        return f'does not load ({str(error).splitlines()[0][:80]})'


def write(root, out):
    import pyarrow.parquet as pq
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    info = json.load(open(os.path.join(root, 'meta', 'info.json')))
    data = pq.read_table(os.path.join(root, 'data', 'chunk-000', 'file-000.parquet')).to_pydict()
    tasks = pq.read_table(os.path.join(root, 'meta', 'tasks.parquet')).column('__index_level_0__').to_pylist()
    features = {k: dict(v, shape=tuple(v['shape'])) for k, v in info['features'].items()
                if k in ('observation.state', 'action')}
    started = time.perf_counter()
    peer = LeRobotDataset.create('local/peer', fps=info['fps'], features=features, root=out, use_videos=False)
    episode = data['episode_index']
    for i in range(len(episode)):
        peer.add_frame({'observation.state': np.array(data['observation.state'][i], dtype=np.float32),
                        'action': np.array(data['action'][i], dtype=np.float32),
                        'task': tasks[data['task_index'][i]]})
        if i + 1 == len(episode) or episode[i + 1] != episode[i]:
            peer.save_episode()
    peer.finalize()
    print(json.dumps({'seconds': round(time.perf_counter() - started, 3), 'frames': len(episode)}))
    return 0


if __name__ == '__main__':
    mode, *rest = sys.argv[1:]
    sys.exit(check(*rest) if mode == 'check' else write(*rest))
