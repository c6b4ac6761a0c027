"""The trials file: one CSV row per trial, appended; and the participants' preferences.

Rows are ``participant,controller,task,trial,seconds,success`` and then the
extras a trial node knows (``EXTRAS``). A new file gets its header with its
first row in one atomic replace; later rows are appended with one write each,
so a file is never left half-written. A file written before a column existed
(``layout``, ``assist``, ``input_effort``) gets it, empty in its old rows,
in one atomic rewrite when the first row that has it is appended: nothing is
lost. ``check_writable`` refuses a file before a trial starts: a directory that does not exist or cannot be written,
a file that cannot be written, or one whose header is not a trials file's.
Reading skips a malformed row and says which (``FILE:LINE: why``).

``layout`` says where the scene's objects stood when the trial began
(``format_layout``: ``name:x:y`` for each, space separated, m in the base
frame; ``parse_layout`` reads it back).

Preferences (``participant,preferred``): which controller each participant
preferred, asked after the session.
"""
from __future__ import annotations

import csv
import io
import math
import os
import tempfile
from dataclasses import dataclass, field
from typing import Dict, List, Mapping, Tuple

FIELDS = ('participant', 'controller', 'task', 'trial', 'seconds', 'success')
EXTRAS = ('operator', 'seed', 'time_limit', 'inputs', 'path_length', 'grasps', 'mode_changes', 'finished',
          'layout', 'assist', 'input_effort')
HEADER = FIELDS + EXTRAS
PREFERENCE_FIELDS = ('participant', 'preferred')


@dataclass(frozen=True)
class TrialRow:
    participant: str
    controller: str
    task: str
    trial: int
    seconds: float
    success: bool
    extras: Mapping[str, str] = field(default_factory=dict)


def check_writable(path: str) -> None:
    """ValueError saying why ``path`` cannot take trial rows; nothing if it can."""
    path = os.path.abspath(path)
    if os.path.isdir(path):
        raise ValueError(f'cannot write trials to {path}: it is a directory')
    if os.path.exists(path):
        if not os.access(path, os.W_OK):
            raise ValueError(f'cannot write trials to {path}: not writable')
        with open(path, encoding='utf-8', newline='') as handle:
            first = handle.readline().strip()
        if first and tuple(first.split(',')[:len(FIELDS)]) != FIELDS:
            raise ValueError(f'cannot write trials to {path}: its header is {first!r}, not a trials '
                             f'file\'s ({",".join(FIELDS)},...)')
        return
    folder = os.path.dirname(path)
    if not os.path.isdir(folder):
        raise ValueError(f'cannot write trials to {path}: no directory {folder}')
    if not os.access(folder, os.W_OK):
        raise ValueError(f'cannot write trials to {path}: directory {folder} is not writable')


def _line(values) -> str:
    out = io.StringIO()
    csv.writer(out, lineterminator='\n').writerow(values)
    return out.getvalue()


def row_values(row: TrialRow) -> List[str]:
    return [row.participant, row.controller, row.task, str(row.trial), f'{row.seconds:.2f}',
            '1' if row.success else '0'] + [str(row.extras.get(name, '')) for name in EXTRAS]


def append_row(path: str, row: TrialRow) -> None:
    """Add ``row`` to the trials file (created with its header if new or empty)."""
    check_writable(path)
    line = _line(row_values(row))
    if os.path.exists(path) and os.path.getsize(path) > 0:
        with open(path, encoding='utf-8', newline='') as handle:
            header = tuple(next(csv.reader([handle.readline()]), []))
        if header != HEADER:
            _rewrite(path, header, line)
            return
        with open(path, 'a', encoding='utf-8', newline='') as handle:
            handle.write(line)
            handle.flush()
            os.fsync(handle.fileno())
        return
    _replace(path, _line(HEADER) + line)


def _rewrite(path: str, header: Tuple[str, ...], line: str) -> None:
    """An older file's rows under today's header (its own extra columns kept after it), then ``line``."""
    columns = HEADER + tuple(name for name in header if name not in HEADER)
    with open(path, encoding='utf-8', newline='') as handle:
        records = list(csv.DictReader(handle))
    text = _line(columns) + ''.join(
        _line([record.get(name) or '' for name in columns]) for record in records)
    if len(columns) > len(HEADER):
        line = line[:-1] + ',' * (len(columns) - len(HEADER)) + '\n'
    _replace(path, text + line)


def _replace(path: str, text: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    descriptor, temporary = tempfile.mkstemp(prefix='.trials.', dir=folder)
    try:
        with os.fdopen(descriptor, 'w', encoding='utf-8', newline='') as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def _records(path: str, required: Tuple[str, ...]):
    """(line number, record) of each data row, and the problems of the file itself."""
    with open(path, encoding='utf-8', newline='') as handle:
        reader = csv.DictReader(handle)
        header = tuple(reader.fieldnames or ())
        missing = [name for name in required if name not in header]
        if missing:
            return [], [f'{path}:1: header lacks {", ".join(missing)} (expected {",".join(required)},...)']
        return [(reader.line_num, record) for record in reader], []


def read_rows(path: str) -> Tuple[List[TrialRow], List[str]]:
    """The trials of ``path`` and one ``FILE:LINE: why`` for each row skipped."""
    records, problems = _records(path, FIELDS)
    rows = []
    for line, record in records:
        try:
            rows.append(_row(record))
        except ValueError as error:
            problems.append(f'{path}:{line}: {error}; skipped')
    return rows, problems


def _row(record: Dict[str, str]) -> TrialRow:
    if None in record or any(record.get(name) is None for name in FIELDS):
        raise ValueError('wrong number of fields')
    participant, controller, task = (record[name].strip() for name in FIELDS[:3])
    if not (participant and controller and task):
        raise ValueError('empty participant, controller or task')
    try:
        trial = int(record['trial'])
    except ValueError:
        raise ValueError(f'trial must be a whole number, got {record["trial"]!r}') from None
    try:
        seconds = float(record['seconds'])
    except ValueError:
        raise ValueError(f'seconds must be a number, got {record["seconds"]!r}') from None
    if not math.isfinite(seconds) or seconds < 0:
        raise ValueError(f'seconds must be a number >= 0, got {record["seconds"]!r}')
    success = record['success'].strip().lower()
    if success not in ('1', '0', 'true', 'false'):
        raise ValueError(f'success must be 1 or 0, got {record["success"]!r}')
    extras = {name: value for name, value in record.items() if name not in FIELDS and value is not None}
    return TrialRow(participant, controller, task, trial, seconds, success in ('1', 'true'), extras)


def next_trial(path: str, participant: str, controller: str, task: str) -> int:
    """The number of the next trial of this participant, controller and task (1 for the first)."""
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return 1
    rows, _ = read_rows(path)
    done = [r.trial for r in rows if (r.participant, r.controller, r.task) == (participant, controller, task)]
    return max(done, default=0) + 1


def format_layout(positions: Mapping[str, Tuple[float, float]]) -> str:
    """``block_1:0.381:-0.150 bowl:0.400:0.160``: each object's x and y (m), by name."""
    for name in positions:
        if not name or any(c in name for c in ' :,'):
            raise ValueError(f'object name {name!r} cannot go in a layout (no spaces, colons or commas)')
    return ' '.join(f'{name}:{x:.3f}:{y:.3f}' for name, (x, y) in sorted(positions.items()))


def parse_layout(text: str) -> Dict[str, Tuple[float, float]]:
    """The positions of a ``layout`` column; ValueError saying which entry is not ``name:x:y``."""
    positions: Dict[str, Tuple[float, float]] = {}
    for entry in text.split():
        parts = entry.split(':')
        try:
            if len(parts) != 3 or not parts[0]:
                raise ValueError
            x, y = float(parts[1]), float(parts[2])
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError
        except ValueError:
            raise ValueError(f'layout entry {entry!r} is not name:x:y') from None
        positions[parts[0]] = (x, y)
    return positions


def read_preferences(path: str) -> Tuple[Dict[str, str], List[str]]:
    """participant -> preferred controller, and one ``FILE:LINE: why`` for each row skipped."""
    records, problems = _records(path, PREFERENCE_FIELDS)
    preferred: Dict[str, str] = {}
    for line, record in records:
        participant = (record.get('participant') or '').strip()
        choice = (record.get('preferred') or '').strip()
        if None in record or not participant or not choice:
            problems.append(f'{path}:{line}: expected participant,preferred; skipped')
        elif participant in preferred:
            problems.append(f'{path}:{line}: a second preference of {participant}; skipped')
        else:
            preferred[participant] = choice
    return preferred, problems
