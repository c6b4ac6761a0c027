"""A demonstration turned into an episode's frames at a fixed rate (no ROS, no files).

An episode is what a learning tool reads: frames ``1/fps`` apart, each with
the arm's state, the action taken from it, and (with ``--segment``) the
primitive it belongs to. A frame holds the newest sample at or before its
time (sample and hold): its values are a sample's values, never an
interpolation, and ``sample_index`` says which sample of the demonstration.

* ``state`` (15): the 6 arm joint angles and the 2 finger angles (rad, the
  2016 driver's convention, as the dataset files hold them), the tool
  position (m) and orientation (unit quaternion x, y, z, w) in the base frame
  (``mico_link_base``).
* ``action`` (8): a tool twist (linear x, y, z in m/s, angular x, y, z in
  rad/s, base frame, as the driver takes it) and the two fingers' target
  angles (rad, 2016 convention). Its source is one of ``ACTION_SOURCES``:
  ``commands``, what the driver received (from a bag: the velocity command in
  force at the frame, zero once the driver's timeout has passed since the
  last one, and the last finger goal, the fingers' own angles before the
  first); or ``state``, the state's differences: the tool's velocity from the
  frame's sample to the next one (their position and rotation differences
  over their time step) and the next sample's finger angles (zero and the
  own angles at the last sample).

A stale first sample (a recorder leftover, seconds older than the rest; the
classifier's rule, ``classify.features.stale_first_sample``) starts no
episode: the first frame holds the next sample.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from ..classify.features import quaternion_conjugate, quaternion_multiply, stale_first_sample
from ..dataset import JOINT_NAMES, Demonstration
from ..perform.dmp import quaternion_log

STATE_NAMES = list(JOINT_NAMES) + ['tool_x', 'tool_y', 'tool_z', 'tool_qx', 'tool_qy', 'tool_qz', 'tool_qw']
ACTION_NAMES = ['linear_x', 'linear_y', 'linear_z', 'angular_x', 'angular_y', 'angular_z',
                'finger_1', 'finger_2']
ACTION_SOURCES = ('commands', 'state')
# Frames that lie in no part of the segmentation (the arm at rest before, between
# or after the primitives). It holds a space, so no label (one token) can be it.
NO_SUBTASK = 'at rest'
# The shortest time step a velocity is computed over (s), as the classifier's features.
MINIMUM_STEP = 1e-3
# A frame's time may lie this far before a sample's and still hold it (float rounding).
TIME_EPSILON = 1e-9


@dataclass
class Commands:
    """What the driver received, in the 2016 conventions.

    ``twist_times`` (k,) s and ``twists`` (k, 6): velocity commands (m/s,
    rad/s, base frame); each is in force for ``hold`` seconds unless another
    comes. ``finger_times`` (m,) and ``finger_goals`` (m, 2): finger goals as
    target angles (rad).
    """

    twist_times: np.ndarray
    twists: np.ndarray
    finger_times: np.ndarray
    finger_goals: np.ndarray
    hold: float

    def __post_init__(self):
        self.twist_times = np.asarray(self.twist_times, dtype=np.float64).reshape(-1)
        self.twists = np.asarray(self.twists, dtype=np.float64).reshape(-1, 6)
        self.finger_times = np.asarray(self.finger_times, dtype=np.float64).reshape(-1)
        self.finger_goals = np.asarray(self.finger_goals, dtype=np.float64).reshape(-1, 2)
        for times, name in ((self.twist_times, 'velocity commands'), (self.finger_times, 'finger goals')):
            if times.size > 1 and np.any(np.diff(times) < 0):
                raise ValueError(f'the {name} are not in time order')

    def __len__(self) -> int:
        return int(self.twist_times.size + self.finger_times.size)


@dataclass
class ImageStream:
    """A camera's images: their times (s) and shape, and ``read()``, an iterator over
    them in order as (height, width, 3) uint8 RGB arrays (read when the video is written)."""

    times: np.ndarray
    shape: Tuple[int, int, int]
    read: Callable[[], Iterator[np.ndarray]] = field(repr=False)


@dataclass
class Recording:
    """One demonstration from any source: its samples, and from a bag what the
    driver received and what the cameras saw."""

    demo: Demonstration
    commands: Optional[Commands] = None
    images: Dict[str, ImageStream] = field(default_factory=dict)


@dataclass
class Episode:
    """The frames of one demonstration (``n`` of them).

    ``sample_index`` (n,) is the demonstration's sample each frame holds;
    ``image_index`` the image of each camera each frame shows; ``subtasks``
    (n labels) the part of the segmentation each frame lies in, or None.
    """

    task: str
    source: str
    fps: int
    sample_index: np.ndarray
    state: np.ndarray
    action: np.ndarray
    subtasks: Optional[List[str]] = None
    image_index: Dict[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.sample_index.size)

    @property
    def timestamps(self) -> np.ndarray:
        """Seconds since the episode's first frame: frame k at k / fps."""
        return np.arange(len(self), dtype=np.float64) / self.fps


def sample_state(demo: Demonstration) -> np.ndarray:
    """(n, 15): each sample's state (see the module docstring)."""
    return np.concatenate([demo.joint_positions, demo.tool_positions, demo.tool_orientations], axis=1)


def first_sample(demo: Demonstration) -> int:
    """0, or 1 when the first sample is stale."""
    return 1 if stale_first_sample(demo.times, demo.tool_positions) else 0


def hold_indices(times: np.ndarray, at: np.ndarray) -> np.ndarray:
    """For each time in ``at``, the index of the newest of ``times`` at or before it (-1: none)."""
    return np.searchsorted(times, at + TIME_EPSILON, side='right') - 1


def state_differences(demo: Demonstration) -> np.ndarray:
    """(n, 8): the action each sample's state leads to (``state`` source, module docstring)."""
    times = demo.times
    n = len(demo)
    action = np.zeros((n, 8))
    action[:, 6:] = demo.joint_positions[:, 6:8]
    if n < 2:
        return action
    steps = np.maximum(np.diff(times), MINIMUM_STEP)[:, None]
    action[:-1, :3] = np.diff(demo.tool_positions, axis=0) / steps
    q = demo.tool_orientations
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    turn = quaternion_multiply(q[1:], quaternion_conjugate(q[:-1]))  # base-frame rotation between samples
    action[:-1, 3:6] = quaternion_log(turn) / steps
    action[:-1, 6:] = demo.joint_positions[1:, 6:8]
    return action


def commanded(commands: Commands, at: np.ndarray, fingers: np.ndarray) -> np.ndarray:
    """(n, 8): the command in force at each time of ``at`` (``commands`` source);
    ``fingers`` (n, 2) are the fingers' angles then, the target before any goal."""
    action = np.zeros((at.size, 8))
    if commands.twist_times.size:
        last = hold_indices(commands.twist_times, at)
        live = (last >= 0) & (at - commands.twist_times[np.maximum(last, 0)] <= commands.hold + TIME_EPSILON)
        action[live, :6] = commands.twists[last[live]]
    action[:, 6:] = fingers
    if commands.finger_times.size:
        goal = hold_indices(commands.finger_times, at)
        action[goal >= 0, 6:] = commands.finger_goals[goal[goal >= 0]]
    return action


def subtask_labels(segments: Sequence[Tuple[int, int, str]], sample_index: np.ndarray) -> List[str]:
    """Each frame's part: the label of the segment [start, end) holding its sample, else NO_SUBTASK."""
    labels = np.full(sample_index.size, NO_SUBTASK, dtype=object)
    for start, end, label in segments:
        labels[(sample_index >= start) & (sample_index < end)] = label
    return list(labels)


def build_episode(recording: Recording, fps: int, action_source: str, task: str,
                  segments: Optional[Sequence[Tuple[int, int, str]]] = None) -> Episode:
    """The frames of ``recording`` at ``fps``; ValueError (naming the source) when it cannot be one.

    ``segments`` are (start, end, label) sample ranges of the demonstration
    (the segmentation's parts), or None for no subtasks.
    """
    demo = recording.demo
    where = demo.source or 'demonstration'
    if action_source not in ACTION_SOURCES:
        raise ValueError(f'action source must be one of {", ".join(ACTION_SOURCES)}, got {action_source!r}')
    if isinstance(fps, bool) or not isinstance(fps, (int, np.integer)) or fps < 1:
        raise ValueError(f'fps must be a whole number >= 1, got {fps!r}')
    times = demo.times
    if len(demo) < 2:
        raise ValueError(f'{where}: {len(demo)} sample(s); an episode needs 2 or more')
    backwards = np.flatnonzero(np.diff(times) <= 0)
    if backwards.size:
        raise ValueError(f'{where}: the sample times do not increase at sample {int(backwards[0]) + 1}')
    if action_source == 'commands' and recording.commands is None:
        raise ValueError(f'{where}: holds no driver commands, so its action can only be the state\'s '
                         'differences (--action state)')
    start = times[first_sample(demo)]
    for name, stream in recording.images.items():
        if stream.times.size == 0:
            raise ValueError(f'{where}: camera {name} holds no image')
        start = max(start, float(stream.times[0]))  # every frame has an image of each camera
    count = int(np.floor((times[-1] - start) * fps + 1e-6)) + 1
    if count < 2:
        raise ValueError(f'{where}: {times[-1] - start:.3f} s of samples make {count} frame at {fps} fps; '
                         'an episode needs 2 or more')
    at = start + np.arange(count) / fps
    sample_index = hold_indices(times, at)
    state = sample_state(demo)[sample_index]
    if action_source == 'state':
        action = state_differences(demo)[sample_index]
    else:
        action = commanded(recording.commands, at, state[:, 6:8])
    images = {name: hold_indices(stream.times, at) for name, stream in recording.images.items()}
    subtasks = subtask_labels(segments, sample_index) if segments is not None else None
    return Episode(task, where, int(fps), sample_index.astype(np.int64), state, action, subtasks, images)
