"""Episodes written as a LeRobot v3.0 dataset into a directory (``lerobot_format`` has the layout).

``LeRobotWriter(root, ...)``: ``add`` each episode (its videos are encoded
then, its frames kept), ``finish`` writes the data files, the episodes,
tasks and subtasks tables, the statistics and ``meta/info.json`` last.
``root`` is a staging directory (``staging.staged_directory``), so a
dataset is never seen half-written.
"""
from __future__ import annotations

import json
import os
from typing import Dict, List, Optional, Tuple

import numpy as np

from . import lerobot_format as fmt
from .episodes import ACTION_NAMES, STATE_NAMES, Episode, Recording

STATE = 'observation.state'
ACTION = 'action'
SUBTASK = 'subtask_index'
SAMPLE = 'sample_index'
IMAGES = 'observation.images.'
# Bytes a frame takes in a data file, uncompressed (for when to start a new file).
_ROW_BYTES = 4 * (len(STATE_NAMES) + len(ACTION_NAMES)) + 4 + 8 * 6


def dataset_features(cameras: Dict[str, Tuple[int, int, int]], subtasks: bool) -> Dict[str, dict]:
    """The features of an export (videos' ``info`` is filled in when the first is written)."""
    features = {STATE: fmt.vector(STATE_NAMES), ACTION: fmt.vector(ACTION_NAMES)}
    for name, shape in sorted(cameras.items()):
        features[IMAGES + name] = fmt.video_feature(shape, {})
    if subtasks:
        features[SUBTASK] = fmt.scalar()
    features[SAMPLE] = fmt.scalar()
    return fmt.with_defaults(features)


class LeRobotWriter:
    """See the module docstring; ``video_quality`` is one of ``video.VIDEO_QUALITIES``."""

    def __init__(self, root: str, fps: int, cameras: Dict[str, Tuple[int, int, int]], subtasks: bool,
                 video_quality: str = 'lossless'):
        self.root = root
        self.fps = int(fps)
        self.cameras = dict(cameras)
        self.subtasks = subtasks
        self.video_quality = video_quality
        self.features = dataset_features(self.cameras, subtasks)
        self.tasks: Dict[str, int] = {}
        self.subtask_names: Dict[str, int] = {}
        self.frames = 0
        self.episodes: List[dict] = []
        self._columns: List[Dict[str, np.ndarray]] = []   # the current data file's episodes
        self._file_number = 0
        self._file_rows = 0
        self._stats: List[Dict[str, Dict[str, np.ndarray]]] = []
        if self.cameras:
            from .video import check_encoder
            check_encoder()

    def add(self, episode: Episode, recording: Recording) -> None:
        """Write the episode's videos and keep its frames for the data file."""
        index = len(self.episodes)
        n = len(episode)
        if self._file_rows and (self._file_rows + n) * _ROW_BYTES > fmt.DATA_FILES_SIZE_IN_MB * 1e6:
            self._flush()
        if (episode.subtasks is not None) != self.subtasks:
            raise ValueError(f'{episode.source}: subtasks must be given for every episode or none')
        task = self.tasks.setdefault(episode.task, len(self.tasks))
        columns = {
            STATE: episode.state.astype(np.float32), ACTION: episode.action.astype(np.float32),
            SAMPLE: episode.sample_index.astype(np.int64),
            'timestamp': episode.timestamps.astype(np.float32),
            'frame_index': np.arange(n, dtype=np.int64),
            'episode_index': np.full(n, index, dtype=np.int64),
            'index': np.arange(self.frames, self.frames + n, dtype=np.int64),
            'task_index': np.full(n, task, dtype=np.int64),
        }
        if self.subtasks:
            columns[SUBTASK] = np.array([self.subtask_names.setdefault(s, len(self.subtask_names))
                                         for s in episode.subtasks], dtype=np.int64)
        stats = {name: fmt.feature_stats(values.reshape(n, -1)) for name, values in columns.items()}
        chunk, number = fmt.chunk_and_file(self._file_number)
        row = {'episode_index': index, 'tasks': [episode.task], 'length': n,
               'data/chunk_index': chunk, 'data/file_index': number,
               'dataset_from_index': self.frames, 'dataset_to_index': self.frames + n}
        for name in sorted(self.cameras):
            stats[IMAGES + name] = self._write_video(name, index, episode, recording)
            video_chunk, video_file = fmt.chunk_and_file(index)
            row.update({f'videos/{IMAGES}{name}/chunk_index': video_chunk,
                        f'videos/{IMAGES}{name}/file_index': video_file,
                        f'videos/{IMAGES}{name}/from_timestamp': 0.0,
                        f'videos/{IMAGES}{name}/to_timestamp': n / self.fps})
        for feature in self.features:
            if feature in stats:
                for statistic in fmt.STATISTICS:
                    row[f'stats/{feature}/{statistic}'] = np.asarray(stats[feature][statistic])
        row.update({'meta/episodes/chunk_index': 0, 'meta/episodes/file_index': 0})
        self.episodes.append(row)
        self._stats.append(stats)
        self._columns.append(columns)
        self._file_rows += n
        self.frames += n

    def _write_video(self, name: str, index: int, episode: Episode, recording: Recording) -> dict:
        from .video import write_video
        stream = recording.images[name]
        chunk, number = fmt.chunk_and_file(index)
        relative = fmt.VIDEO_PATH.format(video_key=IMAGES + name, chunk_index=chunk, file_index=number)
        path = os.path.join(self.root, relative)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        result = write_video(path, _held_frames(stream.read(), episode.image_index[name]), self.fps,
                             self.cameras[name], self.video_quality)
        if result.frames != len(episode):
            raise ValueError(f'{episode.source}: camera {name} gave {result.frames} frames for '
                             f'{len(episode)}: the bag changed while it was read?')
        feature = self.features[IMAGES + name]
        if not feature['info']:
            feature['info'] = result.info
        return fmt.image_stats(result.pixels, result.frames)

    def _flush(self) -> None:
        if not self._columns:
            return
        chunk, number = fmt.chunk_and_file(self._file_number)
        path = os.path.join(self.root, fmt.DATA_PATH.format(chunk_index=chunk, file_index=number))
        os.makedirs(os.path.dirname(path), exist_ok=True)
        merged = {name: np.concatenate([c[name] for c in self._columns]) for name in self._columns[0]}
        fmt.write_table(fmt.data_table(merged, self.features), path)
        self._columns = []
        self._file_number += 1
        self._file_rows = 0

    def finish(self, robot_type: Optional[str] = None, extra: Optional[dict] = None) -> dict:
        """Write everything but the videos (written by ``add``); returns info.json's content."""
        if not self.episodes:
            raise ValueError('no episode to write')
        self._flush()
        meta = os.path.join(self.root, 'meta')
        episodes_path = os.path.join(self.root, fmt.EPISODES_PATH.format(chunk_index=0, file_index=0))
        os.makedirs(os.path.dirname(episodes_path), exist_ok=True)
        fmt.write_table(fmt.episodes_table(self.episodes), episodes_path)
        fmt.write_table(fmt.indexed_table('task', list(self.tasks)), os.path.join(self.root, fmt.TASKS_PATH))
        if self.subtasks:
            fmt.write_table(fmt.indexed_table('subtask', list(self.subtask_names)),
                            os.path.join(self.root, fmt.SUBTASKS_PATH))
        stats = {feature: fmt.aggregate_stats([s[feature] for s in self._stats])
                 for feature in self.features if feature in self._stats[0]}
        _write_json(os.path.join(self.root, fmt.STATS_PATH), fmt.stats_json(stats))
        content = fmt.info(self.fps, self.features, len(self.episodes), self.frames, len(self.tasks),
                           robot_type, extra)
        _write_json(os.path.join(meta, 'info.json'), content)
        return content


def _held_frames(images, image_index: np.ndarray):
    """The frames' images: image ``image_index[k]`` for frame k, read once, in order."""
    images = iter(images)
    current, position = None, -1
    for wanted in image_index:
        while position < wanted:
            current = next(images, None)
            if current is None:
                raise ValueError(f'the camera gave {position + 1} images, frame {wanted} needs more')
            position += 1
        yield current


def _write_json(path: str, content) -> None:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w', encoding='utf-8') as handle:
        json.dump(content, handle, indent=4, ensure_ascii=False)
        handle.write('\n')
