"""The objects a demonstration watched: their poses at its start and each time they moved.

A recording of a task (put the block in the bowl) needs to know where the
block and the bowl stood, not only what the hand did. ``ObjectTracker``
is told each object's pose as often as it comes (TF, the simulator's
``~objects``) and keeps the first one and every one that differs from the
last kept by more than ``POSITION_CHANGE`` or ``TURN_CHANGE``: an object at
rest costs one sample, a carried one a sample per few millimetres.
``ObjectTrack.at(time)`` is then its pose at any time of the recording.

The dataset file itself keeps the 2016 tool's format, which every reader
(this package's old code paths, the 2016 tool) reads unchanged. The objects
go beside it, in ``DATASET.objects.jsonl``, one JSON object per
demonstration that has them::

    {"line": 3, "digest": "9f2c...", "label": "place_in_bowl", "frame": "mico_link_base",
     "objects": {"block_1": [[t, x, y, z, qx, qy, qz, qw], ...], "bowl": [[...]]}}

``line`` counts the dataset's lines from 1; ``digest`` is of that line's
numbers (not its label, so relabelling keeps the objects), so a record
whose line was edited or that a killed writer left behind matches no
demonstration and is ignored. Times are the recording's (the samples'
clock), poses in ``frame`` (the driver's base frame). No ROS here; ``dataset``
reads and writes it.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

POSITION_CHANGE = 0.002  # m: a pose this much away from the last kept one is kept
TURN_CHANGE = 0.02  # rad
SIDECAR_SUFFIX = '.objects.jsonl'
BASE_FRAME = 'mico_link_base'


@dataclass
class ObjectTrack:
    """One object's poses: ``times`` (n,) s and ``poses`` (n, 7) x, y, z, qx, qy, qz, qw."""

    name: str
    times: np.ndarray
    poses: np.ndarray

    def __post_init__(self):
        self.times = np.asarray(self.times, dtype=np.float64).reshape(-1)
        self.poses = np.asarray(self.poses, dtype=np.float64).reshape(-1, 7)
        if len(self.times) == 0 or len(self.times) != len(self.poses):
            raise ValueError(f'object {self.name!r}: {len(self.times)} times and {len(self.poses)} poses '
                             '(needs one pose per time, at least one)')
        if not (np.all(np.isfinite(self.times)) and np.all(np.isfinite(self.poses))):
            raise ValueError(f'object {self.name!r}: a time or pose is not finite')
        if np.any(np.diff(self.times) < 0):
            raise ValueError(f'object {self.name!r}: its times go back')
        norms = np.linalg.norm(self.poses[:, 3:], axis=1)
        if np.any(np.abs(norms - 1.0) > 0.05):
            raise ValueError(f'object {self.name!r}: an orientation is not a unit quaternion')

    def at(self, time: float) -> Tuple[np.ndarray, np.ndarray]:
        """Position and quaternion at ``time``: the last pose kept at or before it (the first before)."""
        index = max(int(np.searchsorted(self.times, time, side='right')) - 1, 0)
        return self.poses[index, :3].copy(), self.poses[index, 3:].copy()

    @property
    def start(self) -> Tuple[np.ndarray, np.ndarray]:
        return self.poses[0, :3].copy(), self.poses[0, 3:].copy()

    def rows(self) -> List[List[float]]:
        return [[_round(t)] + [_round(v) for v in pose] for t, pose in zip(self.times, self.poses)]


def _round(value: float) -> float:
    return round(float(value), 6)  # a micrometre, a microsecond: the file stays small


def _turn(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two unit quaternions (rad)."""
    return 2.0 * math.acos(min(1.0, abs(float(np.dot(a, b)))))


class ObjectTracker:
    """Keeps each watched object's first pose and its changes, while recording.

    ``names``: the objects to keep (None: every one that is reported).
    """

    def __init__(self, names: Optional[Sequence[str]] = None, position_change: float = POSITION_CHANGE,
                 turn_change: float = TURN_CHANGE):
        self.names = None if names is None else tuple(names)
        self.position_change, self.turn_change = position_change, turn_change
        self.recording = False
        self._samples: Dict[str, List[Tuple[float, np.ndarray]]] = {}

    def start(self) -> None:
        self._samples = {}
        self.recording = True

    def stop(self) -> None:
        self.recording = False

    def update(self, time: float, name: str, position: Sequence[float], quaternion: Sequence[float]) -> bool:
        """One reported pose; True if it was kept. ValueError for a pose that is not one."""
        if not self.recording or (self.names is not None and name not in self.names):
            return False
        pose = np.concatenate([np.asarray(position, float).reshape(3), np.asarray(quaternion, float).reshape(4)])
        if not np.all(np.isfinite(pose)) or abs(float(np.linalg.norm(pose[3:])) - 1.0) > 0.05:
            raise ValueError(f'object {name!r}: not a pose (finite position, unit quaternion): {pose.tolist()}')
        kept = self._samples.setdefault(name, [])
        if kept:
            last_time, last = kept[-1]
            if time < last_time:
                return False
            if float(np.linalg.norm(pose[:3] - last[:3])) < self.position_change and \
                    _turn(pose[3:], last[3:]) < self.turn_change:
                return False
        kept.append((float(time), pose))
        return True

    def missing(self) -> List[str]:
        """The watched objects never reported since ``start``."""
        return [name for name in (self.names or ()) if name not in self._samples]

    def tracks(self) -> Dict[str, ObjectTrack]:
        return {name: ObjectTrack(name, [t for t, _ in kept], [p for _, p in kept])
                for name, kept in sorted(self._samples.items())}


# --- the sidecar file ------------------------------------------------------------------------

def sidecar_path(dataset_path: str) -> str:
    return dataset_path + SIDECAR_SUFFIX


def digest(numbers: str) -> str:
    """The digest of a dataset line's numbers (the text before its label)."""
    return hashlib.sha1(numbers.encode('utf-8')).hexdigest()[:16]


def record(line: int, numbers: str, label: str, tracks: Mapping[str, ObjectTrack],
           frame: str = BASE_FRAME) -> dict:
    return {'line': int(line), 'digest': digest(numbers), 'label': label, 'frame': frame,
            'objects': {name: track.rows() for name, track in sorted(tracks.items())}}


def record_line(entry: dict) -> str:
    return json.dumps(entry, sort_keys=True, separators=(',', ':')) + '\n'


def parse_record(text: str) -> Tuple[int, str, Dict[str, ObjectTrack]]:
    """(line, digest, tracks) of one sidecar line; ValueError saying why it is not one."""
    try:
        entry = json.loads(text)
    except ValueError as error:
        raise ValueError(f'not JSON ({error})') from None
    if not isinstance(entry, dict) or not isinstance(entry.get('objects'), dict):
        raise ValueError('not an objects record ({"line", "digest", "objects": {...}})')
    line, key = entry.get('line'), entry.get('digest')
    if not isinstance(line, int) or isinstance(line, bool) or line < 1 or not isinstance(key, str):
        raise ValueError('its "line" must be a line number (1, 2, ...) and "digest" a string')
    tracks = {}
    for name, rows in entry['objects'].items():
        try:
            values = np.asarray(rows, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f'object {name!r}: its rows are not numbers') from None
        if values.ndim != 2 or values.shape[1] != 8:
            raise ValueError(f'object {name!r}: each row must be [t, x, y, z, qx, qy, qz, qw]')
        tracks[str(name)] = ObjectTrack(str(name), values[:, 0], values[:, 1:])
    return line, key, tracks


def read_sidecar(path: str) -> Tuple[Dict[Tuple[int, str], Dict[str, ObjectTrack]], List[Tuple[int, str]]]:
    """{(line, digest): tracks} of a sidecar file (empty if none), and (sidecar line, why) of each skipped."""
    found: Dict[Tuple[int, str], Dict[str, ObjectTrack]] = {}
    problems: List[Tuple[int, str]] = []
    try:
        with open(path, encoding='utf-8') as handle:
            lines = handle.read().splitlines()
    except FileNotFoundError:
        return found, problems
    except (OSError, UnicodeDecodeError) as error:
        return found, [(0, f'cannot be read ({error}); the objects are ignored')]
    for number, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        try:
            line, key, tracks = parse_record(text)
        except ValueError as error:
            problems.append((number, f'{error}; skipped'))
            continue
        found[(line, key)] = tracks
    return found, problems


def match(path: str, digests: Mapping[int, str]
          ) -> Tuple[Dict[int, Dict[str, ObjectTrack]], List[Tuple[Optional[int], str]]]:
    """The tracks of the sidecar ``path`` by dataset line, for the lines whose ``digests`` match,
    and (sidecar line or None, why) of each record that is skipped."""
    found, problems = read_sidecar(path)
    tracks = {line: entry for (line, key), entry in found.items() if digests.get(line) == key}
    skipped: List[Tuple[Optional[int], str]] = [(number or None, why) for number, why in problems]
    for line in sorted({line for line, _ in found} - set(tracks)):
        if line in digests:
            skipped.append((None, f'its objects of line {line} are of another demonstration (was the '
                                  'dataset edited?): ignored'))
    return tracks, skipped


def append_record(path: str, entry: dict) -> None:
    """One record at the end of the sidecar, flushed to disk (the caller holds the dataset's lock)."""
    with open(path, 'a', encoding='utf-8') as handle:
        handle.write(record_line(entry))
        handle.flush()
        os.fsync(handle.fileno())
