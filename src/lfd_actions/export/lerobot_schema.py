"""Does a directory hold a LeRobot v3.0 dataset its reader can load? ``check_dataset`` says what is wrong.

Written from the reader's side (what ``lerobot`` 0.4's ``LeRobotDataset``
reads and how), independently of the writer: it reads the files back with
pyarrow and checks info.json's keys and features, the tasks and subtasks
tables, the episodes table and its indices into the data files, every data
file's columns and types against the features, the frames' indices and
timestamps, the videos' presence and frame counts (with PyAV, where
installed), and the statistics' shapes. An empty list: nothing found wrong.
"""
from __future__ import annotations

import glob
import json
import os
from typing import Dict, List

import numpy as np

DTYPES = ('float32', 'float64', 'int64', 'int32', 'int16', 'int8', 'uint8', 'bool', 'string', 'image', 'video')
INFO_KEYS = {'codebase_version': str, 'total_episodes': int, 'total_frames': int, 'total_tasks': int,
             'chunks_size': int, 'data_files_size_in_mb': int, 'video_files_size_in_mb': int, 'fps': int,
             'splits': dict, 'data_path': str, 'features': dict}
DEFAULTS = {'timestamp': 'float32', 'frame_index': 'int64', 'episode_index': 'int64', 'index': 'int64',
            'task_index': 'int64'}
EPISODE_COLUMNS = ('episode_index', 'tasks', 'length', 'data/chunk_index', 'data/file_index',
                   'dataset_from_index', 'dataset_to_index', 'meta/episodes/chunk_index',
                   'meta/episodes/file_index')
VIDEO_COLUMNS = ('chunk_index', 'file_index', 'from_timestamp', 'to_timestamp')
STATISTICS = ('min', 'max', 'mean', 'std', 'count')
TIMESTAMP_TOLERANCE = 1e-4  # s, the reader's default tolerance_s


def check_dataset(root: str, decode_videos: bool = True) -> List[str]:
    """Problems of the dataset in ``root`` (see the module docstring); ``decode_videos``:
    count each video's frames too (with PyAV), else only see that the files are there."""
    import pyarrow.parquet as pq
    problems: List[str] = []
    try:
        with open(os.path.join(root, 'meta', 'info.json'), encoding='utf-8') as handle:
            info = json.load(handle)
    except (OSError, ValueError) as error:
        return [f'meta/info.json: {error}']
    problems += _info_problems(info)
    if problems:
        return problems
    features = info['features']
    videos = [k for k, f in features.items() if f['dtype'] == 'video']
    tasks = _indexed(pq, root, 'meta/tasks.parquet', 'task', problems)
    if tasks is not None and len(tasks) != info['total_tasks']:
        problems.append(f'meta/tasks.parquet: {len(tasks)} tasks, info.json says {info["total_tasks"]}')
    subtasks = None
    if 'subtask_index' in features:
        subtasks = _indexed(pq, root, 'meta/subtasks.parquet', 'subtask', problems)
    episode_files = sorted(glob.glob(os.path.join(root, 'meta', 'episodes', '*', '*.parquet')))
    if not episode_files:
        return problems + ['meta/episodes: no parquet file']
    episodes = pq.read_table(episode_files).to_pylist() if len(episode_files) > 1 else \
        pq.read_table(episode_files[0]).to_pylist()
    problems += _episode_problems(info, episodes, videos, tasks)
    if problems:
        return problems
    problems += _data_problems(pq, root, info, episodes, tasks, subtasks)
    problems += _video_problems(root, info, episodes, videos, decode_videos)
    problems += _stats_problems(root, features)
    return problems


def _info_problems(info: dict) -> List[str]:
    problems = []
    for key, kind in INFO_KEYS.items():
        if not isinstance(info.get(key), kind) or (kind is int and isinstance(info.get(key), bool)):
            problems.append(f'info.json: {key} must be {kind.__name__}, got {info.get(key)!r}')
    if problems:
        return problems
    if info['codebase_version'] != 'v3.0':
        problems.append(f'info.json: codebase_version {info["codebase_version"]!r}, the reader wants v3.0')
    if 'robot_type' not in info:
        problems.append('info.json: robot_type missing (null is allowed)')
    for template in ('{chunk_index', '{file_index'):
        if template not in info['data_path']:
            problems.append(f'info.json: data_path lacks {template}}}')
    features = info['features']
    for name, dtype in DEFAULTS.items():
        spec = features.get(name)
        if not spec or spec.get('dtype') != dtype or list(spec.get('shape', [])) != [1]:
            problems.append(f'info.json: feature {name} must be {dtype} of shape [1], got {spec!r}')
    for name, spec in features.items():
        if '/' in name:
            problems.append(f'info.json: feature name {name!r} holds "/"')
        if not isinstance(spec, dict) or spec.get('dtype') not in DTYPES:
            problems.append(f'info.json: feature {name} has no known dtype: {spec!r}')
            continue
        shape = spec.get('shape')
        if not isinstance(shape, list) or not shape or not all(isinstance(s, int) and s > 0 for s in shape):
            problems.append(f'info.json: feature {name} shape {shape!r} is not a list of sizes')
            continue
        names = spec.get('names')
        if spec['dtype'] == 'video':
            if len(shape) != 3 or names != ['height', 'width', 'channels']:
                problems.append(f'info.json: video {name} must be (height, width, channels), got {shape} {names}')
            if not isinstance(info.get('video_path'), str) or '{video_key}' not in info['video_path']:
                problems.append(f'info.json: video {name} but video_path is {info.get("video_path")!r}')
            fps = (spec.get('info') or {}).get('video.fps')
            if fps != info['fps']:
                problems.append(f'info.json: video {name} at {fps} fps, the dataset at {info["fps"]}')
        elif names is not None and (not isinstance(names, list) or len(names) != shape[0]):
            problems.append(f'info.json: feature {name} has {shape[0]} values but names {names!r}')
    return problems


def _indexed(pq, root: str, relative: str, kind: str, problems: List[str]):
    """The texts of tasks.parquet or subtasks.parquet in index order, as pandas reads them; None if broken."""
    path = os.path.join(root, relative)
    if not os.path.exists(path):
        problems.append(f'{relative}: missing')
        return None
    table = pq.read_table(path)
    pandas = json.loads((table.schema.metadata or {}).get(b'pandas', b'{}'))
    index_columns = pandas.get('index_columns') or []
    column = f'{kind}_index'
    if column not in table.column_names or len(index_columns) != 1 or index_columns[0] not in table.column_names:
        problems.append(f'{relative}: needs a {column} column and the texts as the pandas index '
                        f'(columns {table.column_names}, index {index_columns})')
        return None
    indices = table.column(column).to_pylist()
    texts = table.column(index_columns[0]).to_pylist()
    if indices != list(range(len(indices))):
        problems.append(f'{relative}: {column} must be 0, 1, ... in row order (the reader takes row i '
                        f'for index i), got {indices[:10]}')
    if len(set(texts)) != len(texts) or not all(isinstance(t, str) for t in texts):
        problems.append(f'{relative}: the texts must be distinct strings')
    return texts


def _episode_problems(info: dict, episodes: List[dict], videos: List[str], tasks) -> List[str]:
    problems = []
    wanted = list(EPISODE_COLUMNS) + [f'videos/{v}/{c}' for v in videos for c in VIDEO_COLUMNS]
    missing = [c for c in wanted if c not in episodes[0]]
    if missing:
        return [f'meta/episodes: columns missing: {", ".join(missing)}']
    if [e['episode_index'] for e in episodes] != list(range(info['total_episodes'])):
        problems.append(f'meta/episodes: episode_index must run 0..{info["total_episodes"] - 1}')
    start = 0
    for e in episodes:
        if e['dataset_from_index'] != start or e['dataset_to_index'] - e['dataset_from_index'] != e['length']:
            problems.append(f'episode {e["episode_index"]}: frames [{e["dataset_from_index"]}, '
                            f'{e["dataset_to_index"]}) do not follow on at {start} with length {e["length"]}')
        start = e['dataset_to_index']
        if tasks is not None and not all(t in tasks for t in e['tasks'] or []):
            problems.append(f'episode {e["episode_index"]}: tasks {e["tasks"]} not all in tasks.parquet')
    if start != info['total_frames']:
        problems.append(f'meta/episodes: {start} frames, info.json says {info["total_frames"]}')
    return problems


def _data_problems(pq, root: str, info: dict, episodes: List[dict], tasks, subtasks) -> List[str]:
    features = info['features']
    columns = [k for k, f in features.items() if f['dtype'] != 'video']
    problems = []
    files = sorted({(e['data/chunk_index'], e['data/file_index']) for e in episodes})
    tables = {}
    for chunk, number in files:
        relative = info['data_path'].format(chunk_index=chunk, file_index=number)
        path = os.path.join(root, relative)
        if not os.path.exists(path):
            problems.append(f'{relative}: missing (episodes point at it)')
            continue
        table = pq.read_table(path)
        if sorted(table.column_names) != sorted(columns):
            problems.append(f'{relative}: columns {sorted(table.column_names)}, features {sorted(columns)}')
            continue
        problems += [f'{relative}: {p}' for p in _type_problems(table, features)]
        tables[(chunk, number)] = table
    on_disk = sorted(glob.glob(os.path.join(root, 'data', '*', '*.parquet')))
    if len(on_disk) != len(files):
        problems.append(f'data: {len(on_disk)} parquet files, the episodes use {len(files)} (the reader loads all)')
    if problems:
        return problems
    fps = info['fps']
    for e in episodes:
        table = tables[(e['data/chunk_index'], e['data/file_index'])]
        index = table.column('index').to_numpy()
        rows = np.flatnonzero(table.column('episode_index').to_numpy() == e['episode_index'])
        expected = np.arange(e['dataset_from_index'], e['dataset_to_index'])
        if rows.size != e['length'] or not np.array_equal(index[rows], expected):
            problems.append(f'episode {e["episode_index"]}: its rows do not hold index {expected[:1]}..')
            continue
        frames = table.column('frame_index').to_numpy()[rows]
        if not np.array_equal(frames, np.arange(e['length'])):
            problems.append(f'episode {e["episode_index"]}: frame_index does not run 0..{e["length"] - 1}')
        stamps = table.column('timestamp').to_numpy()[rows].astype(np.float64)
        if np.max(np.abs(stamps - frames / fps)) > TIMESTAMP_TOLERANCE:
            problems.append(f'episode {e["episode_index"]}: timestamps are not frame_index / {fps}')
        if tasks is not None:
            task = set(table.column('task_index').to_numpy()[rows].tolist())
            if not task <= set(range(len(tasks))) or {tasks[t] for t in task} - set(e['tasks']):
                problems.append(f'episode {e["episode_index"]}: task_index {sorted(task)} not its tasks')
        if subtasks is not None:
            inside = table.column('subtask_index').to_numpy()[rows]
            if inside.min() < 0 or inside.max() >= len(subtasks):
                problems.append(f'episode {e["episode_index"]}: subtask_index outside subtasks.parquet')
    return problems


def _type_problems(table, features: Dict[str, dict]) -> List[str]:
    import pyarrow as pa
    problems = []
    for name in table.column_names:
        spec, kind = features[name], table.schema.field(name).type
        shape = spec['shape']
        if shape == [1]:
            if str(kind) != {'float32': 'float', 'float64': 'double'}.get(spec['dtype'], spec['dtype']):
                problems.append(f'{name} is {kind}, the feature {spec["dtype"]}')
        elif len(shape) == 1:
            if not pa.types.is_fixed_size_list(kind) or kind.list_size != shape[0] or \
                    str(kind.value_type) != {'float32': 'float', 'float64': 'double'}.get(spec['dtype'], spec['dtype']):
                problems.append(f'{name} is {kind}, the feature {spec["dtype"]}[{shape[0]}]')
        if table.column(name).null_count:
            problems.append(f'{name} holds nulls')
    return problems


def _video_problems(root: str, info: dict, episodes: List[dict], videos: List[str],
                    decode: bool) -> List[str]:
    problems = []
    av = None
    if decode:
        try:
            import av
        except ImportError:
            pass
    for key in videos:
        for e in episodes:
            relative = info['video_path'].format(video_key=key, chunk_index=e[f'videos/{key}/chunk_index'],
                                                 file_index=e[f'videos/{key}/file_index'])
            path = os.path.join(root, relative)
            if not os.path.exists(path):
                problems.append(f'{relative}: missing (episode {e["episode_index"]})')
                continue
            span = e[f'videos/{key}/to_timestamp'] - e[f'videos/{key}/from_timestamp']
            if abs(span - e['length'] / info['fps']) > TIMESTAMP_TOLERANCE:
                problems.append(f'episode {e["episode_index"]}: {key} spans {span} s for {e["length"]} frames')
            if av is not None:
                with av.open(path) as container:
                    count = sum(1 for _ in container.decode(video=0))
                if count < e['length']:
                    problems.append(f'{relative}: {count} frames, episode {e["episode_index"]} has {e["length"]}')
    return problems


def _stats_problems(root: str, features: Dict[str, dict]) -> List[str]:
    try:
        with open(os.path.join(root, 'meta', 'stats.json'), encoding='utf-8') as handle:
            stats = json.load(handle)
    except (OSError, ValueError) as error:
        return [f'meta/stats.json: {error}']
    problems = []
    for name, spec in features.items():
        if name not in stats:
            problems.append(f'meta/stats.json: no statistics of {name}')
            continue
        shape = (3, 1, 1) if spec['dtype'] == 'video' else tuple(spec['shape'])
        for statistic in STATISTICS:
            value = np.asarray(stats[name].get(statistic))
            want = (1,) if statistic == 'count' else shape
            if value.shape != want:
                problems.append(f'meta/stats.json: {name} {statistic} has shape {value.shape}, not {want}')
    return problems
