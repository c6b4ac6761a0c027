"""From what the arm driver publishes to a Demonstration (no ROS here).

A recorder node pairs each ``/joint_states`` message with the tool pose of
about the same time (``message_filters.ApproximateTimeSynchronizer``) and
hands the pair to ``DemonstrationRecorder.add`` as plain values; ``finish``
turns the buffered samples into a ``lfd_actions.dataset.Demonstration``,
the 32-number rows of the dataset format, time-stamped by the joint states.

Joint states are matched to the dataset's order by name suffix
(``joint_1`` .. ``joint_finger_2``), whatever the prefix, so Kinova's noetic
driver (``m1n6s200_joint_1``, finger tips too) records as well as the 2016
one. With ``convention='kinova'`` its raw angles are converted to the 2016
convention (the one the real recordings and the classifier use) and its
finger angles rescaled so that closed is closed in both: the dataset always
holds 2016-style samples.

The chain's true boundaries (``segments``) go to a JSON Lines sidecar beside
the dataset, one object per recorded line (see ``append_boundaries``).
"""
from __future__ import annotations

import json
import math
import os
import threading
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..arm import kinematics as kin
from ..dataset import JOINT_NAMES, N_JOINTS, Demonstration, validate_label
from ..drivers import driver_facts

JOINT_SUFFIXES = tuple(name[len('mico_'):] for name in JOINT_NAMES)  # joint_1 .. joint_finger_2


def joint_order(names: Sequence[str]) -> List[int]:
    """Index in ``names`` of each dataset joint (``mico_joint_1`` .. ``mico_joint_finger_2``).

    Names match by suffix, so any driver prefix works; extra joints (finger
    tips) are ignored. ValueError naming the missing joints otherwise.
    """
    order, missing = [], []
    for suffix in JOINT_SUFFIXES:
        matches = [i for i, name in enumerate(names) if name == suffix or name.endswith('_' + suffix)]
        if len(matches) != 1:
            missing.append(suffix)
        else:
            order.append(matches[0])
    if missing:
        raise ValueError(f'joint states lack {", ".join(missing)} (got {", ".join(names) or "no names"})')
    return order


@dataclass
class SegmentMark:
    """Where one primitive of a chained demonstration began (time of the joint states, s)."""

    label: str
    start_time: float


class SampleConverter:
    """A paired joint state and tool pose turned into one 32-number sample row.

    Joints are matched by name suffix (``joint_order``; the order is
    remembered while the names stay the same); with ``convention='kinova'``
    the raw angles and finger angles are converted to the 2016 ones.
    ``row`` raises ValueError for a sample that cannot be one: missing
    joints, mismatched lengths, NaN values. The recorder and the live
    recogniser's node both use it, so they read the driver alike.
    """

    def __init__(self, convention: str = 'jaco'):
        self.driver = driver_facts(convention, 'convention')
        self.convention = convention
        self._order: Optional[List[int]] = None
        self._names: Optional[Tuple[str, ...]] = None

    def row(self, stamp: float, names: Sequence[str], positions: Sequence[float],
            velocities: Sequence[float], efforts: Sequence[float],
            tool_position: Sequence[float], tool_orientation: Sequence[float]) -> np.ndarray:
        names = tuple(names)
        if names != self._names:
            self._order = joint_order(names)
            self._names = names
        count = len(names)
        values = {}
        for field, given, required in (('positions', positions, True), ('velocities', velocities, False),
                                       ('efforts', efforts, False)):
            given = np.asarray(given, dtype=np.float64)
            if given.size == 0 and not required:
                given = np.zeros(count)
            if given.size != count:
                raise ValueError(f'{given.size} joint {field} for {count} joint names')
            values[field] = given[self._order]
        pose = np.concatenate([np.asarray(tool_position, dtype=np.float64).reshape(3),
                               np.asarray(tool_orientation, dtype=np.float64).reshape(4)])
        if not (math.isfinite(stamp) and np.all(np.isfinite(values['positions'])) and
                np.all(np.isfinite(values['velocities'])) and np.all(np.isfinite(pose))):
            raise ValueError('sample holds NaN or infinite values')
        positions8, velocities8 = values['positions'].copy(), values['velocities']
        if self.driver.raw_arm_angles:
            positions8[:6] = kin.raw_to_joint(positions8[:6])
        positions8[6:] = self.driver.fingers_to_2016(positions8[6:])
        row = np.empty(1 + 3 * N_JOINTS + 7)
        row[0] = stamp
        row[1:25:3] = positions8
        row[2:25:3] = velocities8
        row[3:25:3] = values['efforts']
        row[25:32] = pose
        return row


class DemonstrationRecorder:
    """Buffers paired (joint state, tool pose) samples while recording.

    Parameters
    ----------
    convention : 'jaco' or 'kinova'
        Which driver published the joint states (see module docstring).
    max_samples : int
        A guard against a recording left running: beyond it, samples are
        refused (``add`` raises) and nothing already held is lost.

    Its methods may be called from several threads (subscriber callbacks
    adding, the main thread starting and finishing).
    """

    def __init__(self, convention: str = 'jaco', max_samples: int = 100000):
        self._lock = threading.RLock()
        self._converter = SampleConverter(convention)  # ValueError for an unknown convention
        self.convention = convention
        self.max_samples = max_samples
        self.recording = False
        self._rows: List[np.ndarray] = []
        self.segments: List[SegmentMark] = []

    def __len__(self) -> int:
        return len(self._rows)

    def start(self) -> None:
        """Forget any buffered samples and start recording."""
        with self._lock:
            self._rows = []
            self.segments = []
            self.recording = True

    def stop(self) -> None:
        """Stop recording and keep the buffered samples (``finish`` then labels them)."""
        with self._lock:
            self.recording = False

    def mark(self, label: str, start_time: float) -> None:
        """Note that primitive ``label`` begins at ``start_time`` (for the boundaries sidecar)."""
        with self._lock:
            self.segments.append(SegmentMark(validate_label(label), float(start_time)))

    def add(self, stamp: float, names: Sequence[str], positions: Sequence[float],
            velocities: Sequence[float], efforts: Sequence[float],
            tool_position: Sequence[float], tool_orientation: Sequence[float]) -> bool:
        """Buffer one paired sample; False if not recording or not newer than the last.

        Raises ValueError (and keeps what it has) for a sample that cannot be
        one: missing joints, mismatched lengths, NaN values.
        """
        with self._lock:
            return self._add(stamp, names, positions, velocities, efforts, tool_position, tool_orientation)

    def _add(self, stamp, names, positions, velocities, efforts, tool_position, tool_orientation) -> bool:
        if not self.recording:
            return False
        if len(self._rows) >= self.max_samples:
            raise ValueError(f'recording holds {self.max_samples} samples already; finish it first')
        row = self._converter.row(stamp, names, positions, velocities, efforts, tool_position,
                                  tool_orientation)
        if self._rows and stamp <= self._rows[-1][0]:
            return False
        self._rows.append(row)
        return True

    def finish(self, label: str, source: str = 'recording') -> Demonstration:
        """Stop recording and return the demonstration; ValueError if it has under 2 samples."""
        with self._lock:
            self.recording = False
            validate_label(label)
            if len(self._rows) < 2:
                raise ValueError(f'recording holds {len(self._rows)} sample(s); a demonstration needs 2 or more')
            return Demonstration(np.array(self._rows), label, source)

    def boundaries(self, demo: Demonstration) -> List[Dict]:
        """The marked segments as sample ranges of ``demo``: label, start, stop (exclusive), times.

        The segments cover the whole recording: the last runs to its end, and
        the first from its first sample (samples stamped before the first
        mark, still in flight when recording began, are that part's rest).
        """
        times = demo.times
        with self._lock:
            segments = list(self.segments)
        starts = [int(np.searchsorted(times, mark.start_time, side='left')) for mark in segments]
        if starts:
            starts[0] = 0
        result = []
        for index, (mark, start) in enumerate(zip(segments, starts)):
            stop = starts[index + 1] if index + 1 < len(starts) else len(times)
            result.append({'label': mark.label, 'start': start, 'stop': stop,
                           'start_time': float(times[min(start, len(times) - 1)]),
                           'stop_time': float(times[stop - 1]) if stop > 0 else float(times[0])})
        return result


def append_boundaries(path: str, record: Dict) -> None:
    """Append one JSON object as a line of the sidecar ``path`` (JSON Lines), flushed to disk.

    The demonstrator writes, per recorded line of ``DATASET``, to
    ``DATASET.boundaries.jsonl``: ``{"line": N, "label": "a|b", "segments":
    [{"label", "start", "stop", "start_time", "stop_time"}, ...], "seed": S}``
    where N counts dataset lines from 1 and ``start``/``stop`` are sample
    indices (stop exclusive) of that line's demonstration.
    """
    text = json.dumps(record, sort_keys=True) + '\n'
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    with open(path, 'a', encoding='utf-8') as handle:
        handle.write(text)
        handle.flush()
        os.fsync(handle.fileno())


def boundaries_path(dataset_path: str) -> str:
    """Where the sidecar of ``dataset_path`` lives."""
    return dataset_path + '.boundaries.jsonl'
