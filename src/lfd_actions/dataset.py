"""Demonstrations and the original tool's CSV dataset format.

One demonstration per line: 32 numbers per sample (time, then position,
velocity and effort of the 8 joints, then tool position x, y, z and
orientation qx, qy, qz, qw), then the label. Lines are written so that a
killed process never leaves a half-written line behind. The objects a
demonstration watched (``tracked_objects``) go in a file beside the
dataset, which readers that do not know them never open.
"""
from __future__ import annotations

import fcntl
import os
import re
import tempfile
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np

from . import tracked_objects

JOINT_NAMES = (
    'mico_joint_1', 'mico_joint_2', 'mico_joint_3',
    'mico_joint_4', 'mico_joint_5', 'mico_joint_6',
    'mico_joint_finger_1', 'mico_joint_finger_2',
)
N_JOINTS = len(JOINT_NAMES)
VALUES_PER_SAMPLE = 1 + 3 * N_JOINTS + 7  # 32

# Column indices inside one sample row.
TIME = 0
JOINT_POSITIONS = slice(1, 1 + 3 * N_JOINTS, 3)
JOINT_VELOCITIES = slice(2, 2 + 3 * N_JOINTS, 3)
JOINT_EFFORTS = slice(3, 3 + 3 * N_JOINTS, 3)
TOOL_POSITION = slice(25, 28)
TOOL_ORIENTATION = slice(28, 32)

GROUP_SEPARATOR = '|'


class DatasetError(ValueError):
    """A dataset file, or one line of it, that cannot be used."""

    def __init__(self, message: str, path: Optional[str] = None, line: Optional[int] = None):
        self.path = path
        self.line = line
        where = ''
        if path is not None:
            where = f'{path}:{line}: ' if line is not None else f'{path}: '
        super().__init__(where + message)
        self.reason = message


def validate_label(label: str) -> str:
    """Return ``label`` if it can be stored in a dataset line, else raise.

    A label is one token: commas would split it into fields and line breaks
    would split the line, so either would corrupt the file. ``|`` separates the
    labels of a group recording (``grasp|lift``) and is allowed.
    """
    if not isinstance(label, str):
        raise ValueError(f'label must be a string, got {label!r}')
    bad = [c for c in label if c in ',\r\n' or (not c.isprintable())]
    if bad or label != label.strip():
        raise ValueError(
            f'label {label!r} is not a single token: no commas, line breaks, '
            'control characters or surrounding spaces')
    if ' ' in label or '\t' in label:
        raise ValueError(f'label {label!r} is not a single token: it contains whitespace')
    return label


@dataclass
class Demonstration:
    """A time series of samples, shape (n, 32), and an optional label.

    ``source`` says where it came from (``file:line``) for messages. When read
    from a file, ``text`` keeps the numbers exactly as they were written, so
    that writing it back reproduces the line byte for byte. ``objects``: the
    poses of the objects it watched, by name (``tracked_objects.ObjectTrack``,
    on the samples' clock); empty when it watched none.
    """

    samples: np.ndarray
    label: str = ''
    source: str = ''
    text: Optional[str] = field(default=None, repr=False, compare=False)
    objects: Dict[str, 'tracked_objects.ObjectTrack'] = field(default_factory=dict, repr=False,
                                                              compare=False)

    def __post_init__(self):
        samples = np.asarray(self.samples, dtype=np.float64)
        if samples.ndim != 2 or samples.shape[1] != VALUES_PER_SAMPLE:
            raise ValueError(
                f'samples must have shape (n, {VALUES_PER_SAMPLE}), got {samples.shape}')
        self.samples = samples

    def __len__(self) -> int:
        return self.samples.shape[0]

    @property
    def times(self) -> np.ndarray:
        return self.samples[:, TIME]

    @property
    def joint_positions(self) -> np.ndarray:
        return self.samples[:, JOINT_POSITIONS]

    @property
    def joint_velocities(self) -> np.ndarray:
        return self.samples[:, JOINT_VELOCITIES]

    @property
    def tool_positions(self) -> np.ndarray:
        return self.samples[:, TOOL_POSITION]

    @property
    def tool_orientations(self) -> np.ndarray:
        return self.samples[:, TOOL_ORIENTATION]

    @property
    def labels(self) -> List[str]:
        """The label sequence of a group recording (``a|b|c``), else [label]."""
        return self.label.split(GROUP_SEPARATOR) if self.label else []

    @classmethod
    def from_arrays(cls, times, joint_positions, joint_velocities, joint_efforts,
                    tool_positions, tool_orientations, label: str = '', source: str = ''):
        """Build a demonstration from per-quantity arrays (one row per sample)."""
        times = np.asarray(times, dtype=np.float64)
        n = times.shape[0]
        samples = np.empty((n, VALUES_PER_SAMPLE))
        samples[:, TIME] = times
        samples[:, JOINT_POSITIONS] = np.asarray(joint_positions, dtype=np.float64).reshape(n, N_JOINTS)
        samples[:, JOINT_VELOCITIES] = np.asarray(joint_velocities, dtype=np.float64).reshape(n, N_JOINTS)
        samples[:, JOINT_EFFORTS] = np.asarray(joint_efforts, dtype=np.float64).reshape(n, N_JOINTS)
        samples[:, TOOL_POSITION] = np.asarray(tool_positions, dtype=np.float64).reshape(n, 3)
        samples[:, TOOL_ORIENTATION] = np.asarray(tool_orientations, dtype=np.float64).reshape(n, 4)
        return cls(samples, validate_label(label), source)

    def sliced(self, start: int, stop: int, label: str = '') -> 'Demonstration':
        """The samples [start, stop) as a demonstration of their own (the objects' tracks kept whole)."""
        return Demonstration(self.samples[start:stop].copy(), label,
                             f'{self.source}[{start}:{stop}]', objects=dict(self.objects))


# Tool orientations are unit quaternions; a line whose quaternions are far
# from it has its columns shifted or corrupted (it still parses).
QUATERNION_NORM_TOLERANCE = 0.05


@dataclass
class Dataset:
    """The demonstrations of one or more files, the lines that were skipped,
    and the lines that were kept but look wrong (``warnings``)."""

    demonstrations: List[Demonstration] = field(default_factory=list)
    problems: List[DatasetError] = field(default_factory=list)
    warnings: List[DatasetError] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.demonstrations)

    def __iter__(self):
        return iter(self.demonstrations)

    def extend(self, other: 'Dataset') -> None:
        self.demonstrations.extend(other.demonstrations)
        self.problems.extend(other.problems)
        self.warnings.extend(other.warnings)

    def label_counts(self) -> dict:
        counts: dict = {}
        for demo in self.demonstrations:
            counts[demo.label] = counts.get(demo.label, 0) + 1
        return counts


def parse_line(text: str, path: str = '<string>', line_number: int = 1) -> Demonstration:
    """Parse one dataset line; raise DatasetError naming file and line if malformed."""
    stripped = text.rstrip('\r\n')
    if not stripped.strip():
        raise DatasetError('empty line', path, line_number)
    fields = stripped.split(',')
    # The files end each line with ",label" (label possibly empty); a line that
    # ends in its last number, with no label field, is accepted too.
    if len(fields) % VALUES_PER_SAMPLE == 0 and _is_number(fields[-1]):
        number_fields, label = fields, ''
    else:
        number_fields, label = fields[:-1], fields[-1]
    if not number_fields:
        raise DatasetError('no samples', path, line_number)
    if len(number_fields) % VALUES_PER_SAMPLE:
        raise DatasetError(
            f'{len(number_fields)} numbers is not a multiple of {VALUES_PER_SAMPLE} '
            '(a truncated or corrupted line?)', path, line_number)
    try:
        # numpy reads each string as float() does, a quarter faster than a loop of float()
        values = np.array(number_fields, dtype=np.float64)
    except ValueError:
        bad = next((i for i, v in enumerate(number_fields) if not _is_number(v)), None)
        if bad is not None:
            raise DatasetError(f'field {bad + 1} ({number_fields[bad]!r}) is not a number',
                               path, line_number) from None
        values = np.array([float(v) for v in number_fields], dtype=np.float64)
    if not np.all(np.isfinite(values)):
        bad = int(np.flatnonzero(~np.isfinite(values))[0])
        raise DatasetError(f'field {bad + 1} ({number_fields[bad]!r}) is not finite',
                           path, line_number)
    try:
        validate_label(label)
    except ValueError as error:
        raise DatasetError(str(error), path, line_number) from None
    samples = values.reshape(-1, VALUES_PER_SAMPLE)
    return Demonstration(samples, label, f'{path}:{line_number}', text=stripped)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_dataset(path: str, strict: bool = False) -> Dataset:
    """Read a dataset file.

    Malformed lines are skipped and recorded in ``Dataset.problems`` (each
    naming file and line); with ``strict`` the first one raises instead.
    A missing or unreadable file raises DatasetError.
    """
    dataset = Dataset()
    try:
        with open(path, 'r', encoding='utf-8', newline='') as handle:
            for line_number, text in enumerate(handle, start=1):
                try:
                    demo = parse_line(text, path, line_number)
                    dataset.demonstrations.append(demo)
                    doubt = _doubt(demo)
                    if doubt:
                        dataset.warnings.append(DatasetError(doubt, path, line_number))
                except DatasetError as error:
                    if strict:
                        raise
                    dataset.problems.append(error)
    except FileNotFoundError:
        raise DatasetError('no such file', path) from None
    except IsADirectoryError:
        raise DatasetError('is a directory, not a dataset file', path) from None
    except PermissionError:
        raise DatasetError('permission denied', path) from None
    except UnicodeDecodeError as error:
        raise DatasetError(f'not a text file ({error.reason})', path) from None
    _attach_objects(dataset, path)
    return dataset


def _numbers(text: str) -> str:
    """A dataset line's numbers: the text before its label."""
    return text if _ends_in_number(text) else text[:text.rfind(',')]


def _attach_objects(dataset: Dataset, path: str) -> None:
    """The objects of the sidecar beside ``path`` onto the demonstrations they belong to; its
    problems (a record that matches no line, or does not parse) are warnings."""
    prefix = f'{path}:'
    lines = {int(d.source[len(prefix):]): d for d in dataset.demonstrations
             if d.text is not None and d.source.startswith(prefix)}
    sidecar = tracked_objects.sidecar_path(path)
    found, problems = tracked_objects.match(
        sidecar, {line: tracked_objects.digest(_numbers(d.text)) for line, d in lines.items()})
    for line, tracks in found.items():
        lines[line].objects = tracks
    dataset.warnings.extend(DatasetError(why, sidecar, number) for number, why in problems)


def _doubt(demo: Demonstration) -> str:
    """Why a parsed demonstration looks corrupted, or ''."""
    norms = np.linalg.norm(demo.tool_orientations, axis=1)
    if norms.size and np.max(np.abs(norms - 1.0)) > QUATERNION_NORM_TOLERANCE:
        return (f'tool orientations are not unit quaternions (norms {norms.min():.2f} to '
                f'{norms.max():.2f}): the columns may be shifted; kept, but its tool pose is suspect')
    return ''


def read_datasets(paths: Iterable[str], strict: bool = False) -> Dataset:
    """Read several dataset files into one."""
    dataset = Dataset()
    for path in paths:
        dataset.extend(read_dataset(path, strict))
    return dataset


def format_demonstration(demo: Demonstration) -> str:
    """The dataset line of ``demo``, without the line break.

    Numbers read from a file are written back as they were; new numbers use
    the shortest text that reads back to the same float.
    """
    label = validate_label(demo.label)
    if demo.text is not None:
        numbers = demo.text if _ends_in_number(demo.text) else demo.text[:demo.text.rfind(',')]
        return numbers + ',' + label
    if not np.all(np.isfinite(demo.samples)):
        raise ValueError('demonstration holds NaN or infinite values; refusing to write it')
    numbers = ','.join(_format_number(v) for v in demo.samples.ravel())
    return numbers + ',' + label


def _ends_in_number(text: str) -> bool:
    fields = text.split(',')
    return len(fields) % VALUES_PER_SAMPLE == 0 and _is_number(fields[-1])


def _format_number(value: float) -> str:
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(float(value))


def write_dataset(path: str, demonstrations: Sequence[Demonstration]) -> None:
    """Write a whole dataset file atomically (temporary file, then rename), its objects' sidecar too."""
    formatted = [format_demonstration(d) for d in demonstrations]
    lines, sidecar = ''.join(line + '\n' for line in formatted), tracked_objects.sidecar_path(path)
    records = ''.join(tracked_objects.record_line(tracked_objects.record(n, _numbers(line), demo.label, demo.objects))
                      for n, (line, demo) in enumerate(zip(formatted, demonstrations), start=1) if demo.objects)
    with _locked(path):
        if records or os.path.exists(sidecar):
            _replace_atomically(sidecar, records.encode('utf-8'))
        _replace_atomically(path, lines.encode('utf-8'))


def append_demonstration(path: str, demo: Demonstration) -> None:
    """Append one demonstration to a dataset file, crash-safe.

    The new file is written beside the old one, flushed to disk and renamed
    over it, so a reader (or a process killed half-way) only ever sees the old
    file or the new one. A lock file serialises writers of the same dataset.
    The old file is copied a megabyte at a time, so memory stays flat however
    large the dataset grows (it needs room on disk for the copy).
    With objects, their record goes to the sidecar first: a writer killed
    in between leaves a record that matches no line, which readers ignore.
    """
    text = format_demonstration(demo)
    line = (text + '\n').encode('utf-8')
    with _locked(path):
        if demo.objects:
            tracked_objects.append_record(tracked_objects.sidecar_path(path), tracked_objects.record(
                count_lines(path) + 1, _numbers(text), demo.label, demo.objects))
        _replace_atomically(path, line, copy_first=path)


def replace_file(path: str, text: str) -> None:
    """``path`` replaced by ``text`` as a dataset is: whole or not at all, flushed to disk, under the lock."""
    with _locked(path):
        _replace_atomically(path, text.encode('utf-8'))


def count_lines(path: str) -> int:
    """Lines of a dataset file ``path`` (a last one without its break counts), 0 if there is no file."""
    try:
        with open(path, 'rb') as handle:
            return sum(1 for _ in handle)
    except FileNotFoundError:
        return 0


def _copy_lines(source: str, target) -> None:
    """``source`` into ``target``, with the line break its last line may lack; none if missing."""
    last = b''
    try:
        with open(source, 'rb') as handle:
            for block in iter(lambda: handle.read(1 << 20), b''):
                target.write(block)
                last = block[-1:]
    except FileNotFoundError:
        return
    if last and last != b'\n':
        target.write(b'\n')


class _locked:
    """An exclusive advisory lock on the dataset's directory.

    Writers of datasets in one directory take turns; locking the directory
    rather than a lock file leaves nothing behind beside the user's data.
    """

    def __init__(self, path: str):
        self.directory = os.path.dirname(os.path.abspath(path))

    def __enter__(self):
        os.makedirs(self.directory, exist_ok=True)
        self.descriptor = os.open(self.directory, os.O_RDONLY)
        fcntl.flock(self.descriptor, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        fcntl.flock(self.descriptor, fcntl.LOCK_UN)
        os.close(self.descriptor)


def _replace_atomically(path: str, content: bytes, copy_first: Optional[str] = None) -> None:
    """Write ``content`` (after the lines of ``copy_first``) beside ``path``, flush it to
    disk, rename it over ``path``.

    Called with the directory locked, so any temporary file of ours still
    there was left by a writer killed mid-way: it is removed first.
    """
    directory = os.path.dirname(os.path.abspath(path))
    leftover = re.compile(r'^\.' + re.escape(os.path.basename(path)) + r'\.[A-Za-z0-9_]{8}$')
    for name in os.listdir(directory):
        if leftover.match(name):
            os.unlink(os.path.join(directory, name))
    descriptor, temporary = tempfile.mkstemp(prefix='.' + os.path.basename(path) + '.', dir=directory)
    try:
        with os.fdopen(descriptor, 'wb') as handle:
            if copy_first is not None:
                _copy_lines(copy_first, handle)
            handle.write(content)
            handle.flush()
            os.fsync(handle.fileno())
        if os.path.exists(path):
            os.chmod(temporary, os.stat(path).st_mode & 0o777)
        else:
            os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise
    directory_handle = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(directory_handle)
    finally:
        os.close(directory_handle)


def check_finite(demo: Demonstration) -> None:
    """Raise ValueError if a value the classifier uses is NaN or infinite.

    Efforts are not checked: the real recordings hold garbage there.
    """
    used = np.concatenate([demo.samples[:, :1], demo.joint_positions, demo.joint_velocities,
                           demo.tool_positions, demo.tool_orientations], axis=1)
    if not np.all(np.isfinite(used)):
        raise ValueError(f'demonstration {demo.source} holds NaN or infinite values'.replace('  ', ' '))
