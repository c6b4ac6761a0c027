"""LeRobot's dataset layout, codebase version 3.0: paths, features, tables and statistics.

What the ``lerobot`` package's reader (``LeRobotDataset``, 0.4.x) expects,
written with pyarrow alone (``lerobot`` is never imported):

* ``meta/info.json``: ``codebase_version`` ``v3.0``, ``fps``, totals,
  ``splits``, ``data_path`` and ``video_path`` templates, and ``features``
  (each ``dtype``, ``shape``, ``names``; a video's ``info`` too);
* ``data/chunk-XXX/file-YYY.parquet``: one row per frame, a column per
  feature (vectors as fixed-size lists of float32), episodes one after the
  other, ``index`` counting frames across the dataset;
* ``meta/episodes/chunk-000/file-000.parquet``: one row per episode: its
  tasks, length, where its frames are (``data/chunk_index``,
  ``data/file_index``, ``dataset_from_index``, ``dataset_to_index``) and
  its videos (``videos/<key>/chunk_index``, ``file_index``,
  ``from_timestamp``, ``to_timestamp``), its statistics (``stats/<feature>/
  min`` ...), and ``meta/episodes/chunk_index``, ``file_index``;
* ``meta/tasks.parquet`` and ``meta/subtasks.parquet``: a ``task_index``
  (``subtask_index``) column and the text as the pandas index (pandas' own
  schema metadata names it), row i holding index i;
* ``meta/stats.json``: each feature's statistics over the whole dataset;
* ``videos/<key>/chunk-XXX/file-YYY.mp4``: here one file per episode.
"""
from __future__ import annotations

import json
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

CODEBASE_VERSION = 'v3.0'
CHUNKS_SIZE = 1000             # files per chunk folder
DATA_FILES_SIZE_IN_MB = 100    # a data file is closed before it grows past this
VIDEO_FILES_SIZE_IN_MB = 200
CHUNK_FILE = 'chunk-{chunk_index:03d}/file-{file_index:03d}'
DATA_PATH = 'data/' + CHUNK_FILE + '.parquet'
VIDEO_PATH = 'videos/{video_key}/' + CHUNK_FILE + '.mp4'
EPISODES_PATH = 'meta/episodes/' + CHUNK_FILE + '.parquet'
INFO_PATH = 'meta/info.json'
STATS_PATH = 'meta/stats.json'
TASKS_PATH = 'meta/tasks.parquet'
SUBTASKS_PATH = 'meta/subtasks.parquet'
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
STATISTICS = ('min', 'max', 'mean', 'std', 'count') + tuple(f'q{int(round(q * 100)):02d}' for q in QUANTILES)
# Every dataset has these, after its own features.
DEFAULT_FEATURES = {
    'timestamp': {'dtype': 'float32', 'shape': [1], 'names': None},
    'frame_index': {'dtype': 'int64', 'shape': [1], 'names': None},
    'episode_index': {'dtype': 'int64', 'shape': [1], 'names': None},
    'index': {'dtype': 'int64', 'shape': [1], 'names': None},
    'task_index': {'dtype': 'int64', 'shape': [1], 'names': None},
}
IMAGE_NAMES = ['height', 'width', 'channels']


def chunk_and_file(number: int) -> Tuple[int, int]:
    """The (chunk_index, file_index) of the ``number``-th file of a kind (from 0)."""
    return divmod(int(number), CHUNKS_SIZE)


def vector(names: Sequence[str]) -> dict:
    return {'dtype': 'float32', 'shape': [len(names)], 'names': list(names)}


def scalar(dtype: str = 'int64') -> dict:
    return {'dtype': dtype, 'shape': [1], 'names': None}


def video_feature(shape: Tuple[int, int, int], info: dict) -> dict:
    return {'dtype': 'video', 'shape': list(shape), 'names': list(IMAGE_NAMES), 'info': dict(info)}


def with_defaults(features: Dict[str, dict]) -> Dict[str, dict]:
    """The dataset's features followed by the default ones (which may not be redefined)."""
    clash = sorted(set(features) & set(DEFAULT_FEATURES))
    if clash:
        raise ValueError(f'features {", ".join(clash)} are LeRobot\'s own')
    bad = sorted(name for name in features if '/' in name)
    if bad:
        raise ValueError(f'feature names may not hold "/": {", ".join(bad)}')
    return {**features, **{k: dict(v) for k, v in DEFAULT_FEATURES.items()}}


def info(fps: int, features: Dict[str, dict], episodes: int, frames: int, tasks: int,
         robot_type: Optional[str], extra: Optional[Dict[str, object]] = None) -> dict:
    """``meta/info.json``'s content."""
    videos = any(f['dtype'] == 'video' for f in features.values())
    content = {
        'codebase_version': CODEBASE_VERSION,
        'robot_type': robot_type,
        'total_episodes': int(episodes),
        'total_frames': int(frames),
        'total_tasks': int(tasks),
        'chunks_size': CHUNKS_SIZE,
        'data_files_size_in_mb': DATA_FILES_SIZE_IN_MB,
        'video_files_size_in_mb': VIDEO_FILES_SIZE_IN_MB,
        'fps': int(fps),
        'splits': {'train': f'0:{int(episodes)}'},
        'data_path': DATA_PATH,
        'video_path': VIDEO_PATH if videos else None,
        'features': features,
    }
    content.update(extra or {})
    return content


# --- statistics -----------------------------------------------------------------------

def feature_stats(values: np.ndarray) -> Dict[str, np.ndarray]:
    """Statistics of (frames, dims) values per dimension: min, max, mean, std, count, quantiles."""
    values = np.asarray(values)
    as_float = values.astype(np.float64)
    result = {'min': values.min(axis=0), 'max': values.max(axis=0), 'mean': as_float.mean(axis=0),
              'std': as_float.std(axis=0), 'count': np.array([values.shape[0]])}
    for q, name in zip(QUANTILES, STATISTICS[5:]):
        result[name] = np.quantile(as_float, q, axis=0)
    return result


def image_stats(pixels: np.ndarray, frames: int) -> Dict[str, np.ndarray]:
    """Per-channel statistics, shape (3, 1, 1), of pixels (any count, 3) scaled to [0, 1]."""
    scaled = np.asarray(pixels, dtype=np.float64) / 255.0
    shaped = {name: value.reshape(3, 1, 1) for name, value in feature_stats(scaled).items() if name != 'count'}
    shaped['count'] = np.array([int(frames)])
    return shaped


def aggregate_stats(per_episode: List[Dict[str, np.ndarray]]) -> Dict[str, np.ndarray]:
    """One feature's statistics over episodes: exact min, max, mean, std and count, and the
    quantiles weighted by frames (as LeRobot aggregates them)."""
    counts = np.array([float(s['count'][0]) for s in per_episode])
    total = counts.sum()
    weights = counts.reshape((-1,) + (1,) * np.ndim(per_episode[0]['mean']))
    means = np.stack([s['mean'] for s in per_episode])
    mean = (means * weights).sum(axis=0) / total
    variance = ((np.stack([s['std'] for s in per_episode]) ** 2 + (means - mean) ** 2) * weights).sum(axis=0) / total
    result = {'min': np.min(np.stack([s['min'] for s in per_episode]), axis=0),
              'max': np.max(np.stack([s['max'] for s in per_episode]), axis=0),
              'mean': mean, 'std': np.sqrt(variance), 'count': np.array([int(total)])}
    for name in STATISTICS[5:]:
        result[name] = (np.stack([s[name] for s in per_episode]) * weights).sum(axis=0) / total
    return result


def stats_json(stats: Dict[str, Dict[str, np.ndarray]]) -> Dict[str, Dict[str, list]]:
    return {feature: {name: np.asarray(value).tolist() for name, value in values.items()}
            for feature, values in stats.items()}


# --- tables -----------------------------------------------------------------------------

def _pyarrow():
    import pyarrow as pa
    import pyarrow.parquet as pq
    return pa, pq


def hf_features(features: Dict[str, dict]) -> str:
    """The ``huggingface`` schema metadata of a data file (how the ``datasets`` package types its columns)."""
    described = {}
    for name, spec in features.items():
        if spec['dtype'] == 'video':
            continue
        value = {'dtype': spec['dtype'], '_type': 'Value'}
        described[name] = value if list(spec['shape']) == [1] else \
            {'feature': value, 'length': int(spec['shape'][0]), '_type': 'List'}
    return json.dumps({'info': {'features': described}})


def data_table(columns: Dict[str, np.ndarray], features: Dict[str, dict]):
    """A data file's table: the columns in the features' order, typed by them."""
    pa, _ = _pyarrow()
    arrays, names = [], []
    for name, spec in features.items():
        if spec['dtype'] == 'video':
            continue
        values = np.asarray(columns[name])
        kind = pa.float32() if spec['dtype'] == 'float32' else pa.int64()
        if list(spec['shape']) == [1]:
            arrays.append(pa.array(values.reshape(-1).astype(spec['dtype']), type=kind))
        else:
            flat = pa.array(values.reshape(-1).astype(spec['dtype']), type=kind)
            arrays.append(pa.FixedSizeListArray.from_arrays(flat, int(spec['shape'][0])))
        names.append(name)
    table = pa.Table.from_arrays(arrays, names=names)
    return table.replace_schema_metadata({'huggingface': hf_features(features)})


def indexed_table(index_name: str, texts: Sequence[str]):
    """tasks.parquet or subtasks.parquet: ``<index_name>_index`` 0.. and the texts as pandas' index.

    ``tasks`` keeps pandas' unnamed index (``__index_level_0__``) as LeRobot
    writes it; ``subtasks`` names its index ``subtask``, as LeRobot's
    documentation of subtasks gives it.
    """
    pa, _ = _pyarrow()
    column = f'{index_name}_index'
    name = None if index_name == 'task' else index_name
    field = '__index_level_0__' if name is None else name
    table = pa.Table.from_arrays([pa.array(range(len(texts)), type=pa.int64()),
                                  pa.array(list(texts), type=pa.string())], names=[column, field])
    pandas = {'index_columns': [field],
              'column_indexes': [{'name': None, 'field_name': None, 'pandas_type': 'unicode',
                                  'numpy_type': 'object', 'metadata': {'encoding': 'UTF-8'}}],
              'columns': [{'name': column, 'field_name': column, 'pandas_type': 'int64',
                           'numpy_type': 'int64', 'metadata': None},
                          {'name': name, 'field_name': field, 'pandas_type': 'unicode',
                           'numpy_type': 'object', 'metadata': None}],
              'attributes': {}, 'creator': {'library': 'lfd_actions'}, 'pandas_version': '2.0.0'}
    return table.replace_schema_metadata({'pandas': json.dumps(pandas)})


def episodes_table(rows: List[dict]):
    """The episodes file's table from one dict per episode (same keys, in the same order)."""
    pa, _ = _pyarrow()
    arrays = []
    for key in rows[0]:
        values = [row[key] for row in rows]
        arrays.append(pa.array([_plain(v) for v in values], type=_episode_type(key, values[0])))
    return pa.Table.from_arrays(arrays, names=list(rows[0]))


def _plain(value):
    return value.tolist() if isinstance(value, np.ndarray) else value


def _episode_type(key: str, value):
    pa, _ = _pyarrow()
    if key == 'tasks':
        return pa.list_(pa.string())
    if isinstance(value, np.ndarray):
        leaf = pa.int64() if np.issubdtype(value.dtype, np.integer) else pa.float64()
        kind = leaf
        for _ in range(max(1, value.ndim)):
            kind = pa.list_(kind)
        return kind
    if isinstance(value, float):
        return pa.float64()
    return pa.int64()


def write_table(table, path: str) -> None:
    _, pq = _pyarrow()
    pq.write_table(table, path, compression='snappy')
