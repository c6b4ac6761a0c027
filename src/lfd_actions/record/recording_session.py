"""The demonstration recorder's logic, no ROS: start, stop, save, and the ways to ask.

``RecordingSession`` wraps a ``recording.DemonstrationRecorder`` (which pairs
and converts the driver's samples) with what a person recording
demonstrations needs: start and stop without losing anything, a label given
afterwards, a refusal with the reason for a recording too short to be a
demonstration, an account of the messages that arrived but did not become
samples, and the crash-safe append of ``dataset.append_demonstration``.
Services, the terminal prompt (``keyboard_command``) and a pad button
(``ButtonToggle``) all drive the same session; its methods may be called
from several threads.

States: idle, recording, stopped with a demonstration waiting for its label
(``pending``), and back to idle once it is saved or discarded. With an
``ObjectTracker`` (``tracked_objects``) the objects' poses are kept from
the start to the stop and saved with the demonstration; the answers say
which watched objects were never seen.
"""
from __future__ import annotations

import math
import os
import threading
import time
from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any, Callable, Deque, List, Optional, Sequence, Tuple

from ..dataset import JOINT_NAMES, Demonstration, append_demonstration, validate_label
from ..drivers import driver_facts
from ..tracked_objects import ObjectTracker
from .recording import DemonstrationRecorder, joint_order

_RECENT = 64  # message stamps kept per topic: more than a synchroniser queue holds


@dataclass
class Statistics:
    """What arrived during one recording and what became of it."""

    joint_states: int = 0  # joint state messages that arrived while recording
    tool_poses: int = 0  # tool pose messages that arrived while recording
    pairs: int = 0  # (joint state, tool pose) pairs the synchroniser handed over
    samples: int = 0  # pairs kept as samples
    stale: int = 0  # pairs not newer than the sample before (repeated stamps): dropped
    refused: Counter = field(default_factory=Counter)  # reason -> pairs refused for it
    # Messages stamped after the last pair when recording stopped: their partners were
    # still on the way (the end of the recording), not lost in the middle of it.
    trailing_joint_states: int = 0
    trailing_tool_poses: int = 0

    @property
    def unpaired_joint_states(self) -> int:
        return max(self.joint_states - self.pairs - self.trailing_joint_states, 0)

    @property
    def unpaired_tool_poses(self) -> int:
        return max(self.tool_poses - self.pairs - self.trailing_tool_poses, 0)

    @property
    def dropped(self) -> int:
        """Messages or pairs that arrived but are not in the demonstration."""
        return (self.unpaired_joint_states + self.unpaired_tool_poses + self.stale
                + sum(self.refused.values()))

    def summary(self) -> str:
        """One line: what arrived, and what was dropped and why."""
        text = (f'{self.joint_states} joint states and {self.tool_poses} tool poses arrived, '
                f'{self.pairs} paired')
        notes = []
        if self.unpaired_joint_states or self.unpaired_tool_poses:
            notes.append(f'unpaired: {self.unpaired_joint_states} joint states, '
                         f'{self.unpaired_tool_poses} tool poses')
        if self.stale:
            notes.append(f'{self.stale} pairs not newer than the sample before')
        for reason, count in sorted(self.refused.items()):
            notes.append(f'{count} refused ({reason})')
        text += '; dropped: ' + '; '.join(notes) if notes else '; none dropped'
        if self.trailing_joint_states or self.trailing_tool_poses:
            text += (f' ({self.trailing_joint_states} joint states and '
                     f'{self.trailing_tool_poses} tool poses came after the last pair, '
                     'their partners still on the way at the stop)')
        return text


@dataclass
class Answer:
    """The outcome of a request, for a service response, a log line or the terminal."""

    success: bool
    message: str
    samples: int = 0
    duration: float = 0.0  # s, first to last sample
    finished: Optional[Demonstration] = None  # a demonstration this request finished (publish it)
    path: str = ''  # the dataset file written
    extra_path: str = ''  # what the save's ``extra`` wrote (a bag)


def _duration(demo: Demonstration) -> float:
    return float(demo.times[-1] - demo.times[0]) if len(demo) else 0.0


class RecordingSession:
    """Start, stop and save labelled demonstrations into one dataset file.

    Parameters
    ----------
    recorder : DemonstrationRecorder
        Buffers the paired samples (its ``convention`` is the driver's).
    dataset_path : str
        The dataset file saved demonstrations are appended to (created if missing).
    min_samples : int
        A recording with fewer samples is refused, with the reason.
    source : str
        The ``source`` of the demonstrations it makes.
    tracker : ObjectTracker, optional
        Keeps the watched objects' poses while recording (``on_object``).
    """

    def __init__(self, recorder: DemonstrationRecorder, dataset_path: str, min_samples: int = 20,
                 source: str = 'recorder', tracker: Optional[ObjectTracker] = None):
        if min_samples < 2:
            raise ValueError(f'min_samples must be 2 or more, got {min_samples}')
        self.recorder = recorder
        self.tracker = tracker
        self.dataset_path = dataset_path
        self.min_samples = min_samples
        self.source = source
        self.stats = Statistics()
        self._lock = threading.RLock()
        self._payloads: List[Any] = []
        self._pending: Optional[Demonstration] = None
        self._last = 'nothing recorded yet'  # why there is nothing to save, when there is not
        # The stamps of the latest messages: enough to count those after the last pair.
        self._recent_joint_stamps: Deque[float] = deque(maxlen=_RECENT)
        self._recent_pose_stamps: Deque[float] = deque(maxlen=_RECENT)
        self._last_pair_stamps: Tuple[float, float] = (-math.inf, -math.inf)

    def _reset_stamps(self) -> None:
        self._recent_joint_stamps.clear()
        self._recent_pose_stamps.clear()
        self._last_pair_stamps = (-math.inf, -math.inf)

    def _count_trailing(self) -> None:
        joint_stamp, pose_stamp = self._last_pair_stamps
        self.stats.trailing_joint_states = sum(t > joint_stamp for t in self._recent_joint_stamps)
        self.stats.trailing_tool_poses = sum(t > pose_stamp for t in self._recent_pose_stamps)

    @property
    def recording(self) -> bool:
        return self.recorder.recording

    @property
    def pending(self) -> bool:
        """A stopped demonstration waits for its label."""
        return self._pending is not None

    # -- what arrives -----------------------------------------------------
    def on_joint_state(self, stamp: Optional[float] = None) -> None:
        """Count a joint state message (called for each, paired or not; ``stamp`` in s)."""
        self._arrived('joint_states', self._recent_joint_stamps, stamp)

    def on_tool_pose(self, stamp: Optional[float] = None) -> None:
        """Count a tool pose message (called for each, paired or not; ``stamp`` in s)."""
        self._arrived('tool_poses', self._recent_pose_stamps, stamp)

    def _arrived(self, counter: str, stamps: Deque[float], stamp: Optional[float]) -> None:
        if self.recorder.recording:
            with self._lock:
                setattr(self.stats, counter, getattr(self.stats, counter) + 1)
                if stamp is not None:
                    stamps.append(stamp)

    def on_object(self, stamp: float, name: str, position: Sequence[float], quaternion: Sequence[float]) -> bool:
        """An object's pose at ``stamp`` (s); True if kept. ValueError for one that is not a pose."""
        with self._lock:
            return self.tracker is not None and self.recorder.recording and \
                self.tracker.update(stamp, name, position, quaternion)

    def _objects_note(self) -> str:
        if self.tracker is None:
            return ''
        seen = sorted(self.tracker.tracks())
        missing = self.tracker.missing()
        note = f'; objects: {", ".join(seen) or "none seen"}'
        return note + (f' (never seen: {", ".join(missing)})' if missing else '')

    def add(self, stamp: float, names: Sequence[str], positions: Sequence[float],
            velocities: Sequence[float], efforts: Sequence[float], tool_position: Sequence[float],
            tool_orientation: Sequence[float], payload: Any = None,
            pose_stamp: Optional[float] = None) -> bool:
        """One paired sample; True if kept. ``payload`` (the messages) is kept beside it.

        ``stamp`` is the joint state's, ``pose_stamp`` the tool pose's (default
        ``stamp``); with the stamps given to ``on_joint_state`` and
        ``on_tool_pose`` they tell the messages at the stop from lost ones.

        Raises ValueError, as ``DemonstrationRecorder.add`` does, for a pair
        that cannot be a sample; it is counted as refused.
        """
        with self._lock:
            if not self.recorder.recording:
                return False
            self.stats.pairs += 1
            self._last_pair_stamps = (stamp, stamp if pose_stamp is None else pose_stamp)
            try:
                kept = self.recorder.add(stamp, names, positions, velocities, efforts,
                                         tool_position, tool_orientation)
            except ValueError as error:
                self.stats.refused[str(error)] += 1
                raise
            if kept:
                self.stats.samples += 1
                self._payloads.append(payload)
            else:
                self.stats.stale += 1
            return kept

    # -- requests ---------------------------------------------------------
    def start(self) -> Answer:
        with self._lock:
            if self.recorder.recording:
                return Answer(False, f'already recording ({len(self.recorder)} samples so far): '
                                     'stop it first', len(self.recorder))
            note = ''
            if self._pending is not None:
                note = f' (the unsaved demonstration of {len(self._pending)} samples was discarded)'
            self._pending = None
            self._payloads = []
            self.stats = Statistics()
            self._reset_stamps()
            self.recorder.start()
            if self.tracker is not None:
                self.tracker.start()
            return Answer(True, 'recording' + note)

    def stop(self) -> Answer:
        """Stop recording; the demonstration then waits for ``save`` (or is refused if too short)."""
        with self._lock:
            if not self.recorder.recording:
                return Answer(False, 'not recording: nothing to stop'
                              + ('; the last demonstration waits for a label (save)' if self._pending
                                 is not None else ''))
            self.recorder.stop()
            if self.tracker is not None:
                self.tracker.stop()
            self._count_trailing()
            count = len(self.recorder)
            summary = self.stats.summary() + self._objects_note()
            if count < self.min_samples:
                self._last = (f'the last recording had {count} samples, fewer than the '
                              f'{self.min_samples} of min_samples')
                return Answer(False, f'stopped with {count} samples, fewer than the '
                              f'{self.min_samples} a demonstration needs (min_samples): refused, '
                              f'nothing to save; {summary}', count)
            self._pending = self.recorder.finish('', source=self.source)
            if self.tracker is not None:
                self._pending.objects = self.tracker.tracks()
            return Answer(True, f'stopped: {count} samples over {_duration(self._pending):.2f} s, '
                          f'waiting for a label (save); {summary}', count, _duration(self._pending),
                          finished=self._pending)

    def toggle(self) -> Answer:
        """Start if idle, stop if recording (a pad button)."""
        with self._lock:
            return self.stop() if self.recorder.recording else self.start()

    def discard(self) -> Answer:
        with self._lock:
            if self._pending is None:
                return Answer(False, 'nothing to discard')
            count = len(self._pending)
            self._pending = None
            self._last = 'the last demonstration was discarded'
            return Answer(True, f'discarded the demonstration of {count} samples', count)

    def save(self, label: str,
             extra: Optional[Callable[[Demonstration, List[Any]], str]] = None) -> Answer:
        """Label the stopped demonstration and append it to the dataset (stopping first if recording).

        ``extra(demonstration, payloads)``, if given, runs first (it writes
        the bag and returns its path); if it or the append fails (OSError,
        ValueError: a full disk), nothing is saved (a bag already written is
        deleted) and the demonstration keeps waiting. A bad label is refused
        the same way.
        """
        with self._lock:
            stopped_now = None
            if self.recorder.recording:
                stopped = self.stop()
                if not stopped.success:
                    return stopped
                stopped_now = stopped.finished
            if self._pending is None:
                return Answer(False, f'nothing to save: {self._last}; start and stop a '
                                     'demonstration first')
            pending = self._pending
            count, duration = len(pending), _duration(pending)
            try:
                if not label:
                    raise ValueError('a demonstration needs a label')
                demo = Demonstration(pending.samples, validate_label(label), self.source, objects=pending.objects)
            except ValueError as error:
                return Answer(False, f'not saved: {error}; the demonstration waits for a good label',
                              count, duration, finished=stopped_now)
            extra_path, target = '', None
            try:
                extra_path = extra(demo, list(self._payloads)) if extra is not None else ''
                target = self.dataset_path
                append_demonstration(self.dataset_path, demo)
            except (OSError, ValueError) as error:
                if extra_path and os.path.exists(extra_path):
                    os.unlink(extra_path)  # a bag of a demonstration that is not in the dataset
                target = target or getattr(error, 'filename', None) or 'its bag'
                reason = getattr(error, 'strerror', None) or str(error)
                return Answer(False, f'not saved: could not write {target}: {reason}; nothing was '
                              'added, and the demonstration waits for another save', count,
                              duration, finished=stopped_now)
            self._pending = None
            self._payloads = []
            self._last = f'the last demonstration ({label}) was saved already'
            also = f' and {extra_path}' if extra_path else ''
            return Answer(True, f'saved {label}: {count} samples over {duration:.2f} s to '
                          f'{self.dataset_path}{also}', count, duration,
                          finished=demo if stopped_now is not None else None,
                          path=self.dataset_path, extra_path=extra_path)


def joint_names_problem(names: Sequence[str], convention: str) -> str:
    """Why joint states named ``names`` cannot be recorded as ``convention`` says; '' if they can."""
    try:
        order = joint_order(names)
    except ValueError as error:
        return str(error)
    matched = tuple(names[i] for i in order)
    # The 2016 driver's names are its own: the raw angles of another driver under them
    # would be read in the wrong convention, and the other way round.
    if driver_facts(convention, 'convention').raw_arm_angles:
        if matched == JOINT_NAMES:
            return ('these are the 2016 driver\'s joint names, whose angles are not kinova\'s raw '
                    'ones: is it the 2016 driver (driver: jaco)?')
    elif matched != JOINT_NAMES:
        return (f'the 2016 driver names its joints {", ".join(JOINT_NAMES)}, these are '
                f'{", ".join(names)}: is it kinova\'s driver (driver: kinova)?')
    return ''


# -- the terminal prompt, as the original tool's ------------------------------

def keyboard_prompt(recording: bool, pending: bool) -> str:
    """What the terminal asks for in this state."""
    if recording:
        return 'recording: q and Enter to stop > '
    if pending:
        return 'label of this demonstration (Enter alone discards it) > '
    return 'Enter to start recording > '


def keyboard_command(line: str, recording: bool, pending: bool) -> Tuple[str, str]:
    """What a line typed at the prompt asks for.

    Returns (command, argument): ('start', ''), ('stop', ''), ('save',
    label), ('discard', '') or ('', a hint) when the line means nothing in
    this state.
    """
    text = line.strip()
    if recording:
        if text.lower() in ('q', 'quit', 'stop'):
            return 'stop', ''
        return '', 'still recording: type q and Enter to stop'
    if pending:
        return ('save', text) if text else ('discard', '')
    if not text:
        return 'start', ''
    return '', 'press Enter alone to start recording'


class ButtonToggle:
    """A press of one Joy button toggles recording; held buttons and bounces do not.

    ``index`` -1 disables it. A press is a change from released to pressed;
    one within ``debounce`` seconds of the last accepted press is ignored
    (contacts bounce, and a pad whose driver repeats readings must not
    toggle twice).
    """

    def __init__(self, index: int = -1, debounce: float = 0.3):
        if debounce < 0:
            raise ValueError(f'debounce must be >= 0, got {debounce!r}')
        self.index = index
        self.debounce = debounce
        self.problem = ''  # why the button cannot be read ('' when it can)
        self._pressed = False
        self._accepted_at: Optional[float] = None

    def update(self, buttons: Sequence[int], now: float) -> bool:
        """True when this reading is a press to act on."""
        if self.index < 0:
            return False
        if self.index >= len(buttons):
            self.problem = (f'joystick has only {len(buttons)} buttons, but button {self.index} '
                            'was configured to start and stop recording')
            return False
        self.problem = ''
        pressed = bool(buttons[self.index])
        edge = pressed and not self._pressed
        self._pressed = pressed
        if not edge:
            return False
        if self._accepted_at is not None and now - self._accepted_at < self.debounce:
            return False
        self._accepted_at = now
        return True


def bag_file_name(directory: str, label: str, when: Optional[float] = None) -> str:
    """A new bag path in ``directory`` for a demonstration of ``label``: LABEL_DATE[_N].bag.

    ``|`` of a group label becomes ``+``; a name taken already gets a number.
    """
    stamp = time.strftime('%Y-%m-%d-%H-%M-%S', time.localtime(time.time() if when is None else when))
    base = os.path.join(directory, f'{label.replace("|", "+")}_{stamp}')
    path, number = base + '.bag', 2
    while os.path.exists(path) or os.path.exists(path + '.active'):
        path, number = f'{base}_{number}.bag', number + 1
    return path


def default_bag_directory(dataset_path: str) -> str:
    """Where bags go when not told: DATASET_bags/ beside the dataset (extension dropped)."""
    return os.path.splitext(os.path.abspath(dataset_path))[0] + '_bags'
