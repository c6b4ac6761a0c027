"""Turning recorded ROS messages into plain files: CSV rows, PNG images, PCD clouds.

Works on any genpy message object (its ``__slots__`` and ``_slot_types``)
without importing rospy; the adapter in ``lfd_actions.nodes.export_bag``
reads the bag and hands the messages over. Nothing is dropped: every field
has its column (``flatten_message``), fixed by the topic's type and, for
variable-length arrays, by the longest in the whole topic (``ArrayLengths``,
a first pass), so a topic with several publishers (``/tf``) gives the same
file whatever came first. Arrays of messages are one JSON cell each, and a
long table of their own (``ElementCsvWriter``: one row per element).
"""
from __future__ import annotations

import base64
import csv
import json
import re
from typing import Any, Callable, Dict, IO, List, Optional, Sequence, Tuple

import numpy as np

_BYTES = ('uint8', 'char', 'byte')
_PRIMITIVES = frozenset(('bool', 'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32', 'int64', 'uint64',
                         'float32', 'float64', 'string', 'byte', 'char', 'time', 'duration'))
# The pixels and points of these types go to PNG and PCD files (--images, --clouds), not into a CSV.
BULK_DATA = {'sensor_msgs/Image': 'data', 'sensor_msgs/CompressedImage': 'data',
             'sensor_msgs/PointCloud2': 'data'}


def topic_file_name(topic: str) -> str:
    """A file name for a topic: '/a/b_c' -> 'a__b_c'."""
    name = topic.strip('/').replace('/', '__')
    return re.sub(r'[^A-Za-z0-9_.-]', '_', name) or 'root'


def exact_seconds(secs: int, nsecs: int) -> str:
    """A time or duration as decimal seconds, to the nanosecond ('12.500000000', '-1.500000000')."""
    total = int(secs) * 1_000_000_000 + int(nsecs)
    whole, fraction = divmod(abs(total), 1_000_000_000)
    return f'{"-" if total < 0 else ""}{whole}.{fraction:09d}'


def _split(slot_type: str) -> Tuple[str, Optional[int], bool]:
    """'float64[]' -> ('float64', None, True); 'float64[9]' -> ('float64', 9, True); 'Pose' -> ('Pose', None, False)."""
    found = re.match(r'^(.*)\[(\d*)\]$', slot_type)
    if not found:
        return slot_type, None, False
    return found.group(1), int(found.group(2)) if found.group(2) else None, True


def _is_time(value: Any) -> bool:
    """A genpy Time or Duration (secs and nsecs, and no fields of a message)."""
    return hasattr(value, 'secs') and hasattr(value, 'nsecs') and not hasattr(value, '_slot_types')


def _plain(value: Any) -> Any:
    """A field value fit for JSON: times as exact seconds (strings), bytes as base64, messages as dicts."""
    if _is_time(value):
        return exact_seconds(value.secs, value.nsecs)
    if isinstance(value, (bytes, bytearray)):
        return base64.b64encode(bytes(value)).decode('ascii')
    if hasattr(value, '__slots__') and hasattr(value, '_slot_types'):
        return dict(flatten_message(value, cell=_plain))
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _json_cell(value: Any) -> str:
    return json.dumps(_plain(value), separators=(',', ':'), ensure_ascii=False)


def flatten_message(message: Any, prefix: str = '', lengths: Optional[Dict[str, Tuple[int, bool]]] = None,
                    bulk: str = '', cell: Callable[[Any], Any] = _json_cell,
                    expand: bool = True) -> List[Tuple[str, Any]]:
    """(column, value) pairs of every field, nested names joined with '.'; nothing left out.

    * times and durations: exact decimal seconds;
    * fixed-length arrays of numbers, and variable-length ones of numbers or
      strings: one column per element (``position.0``...). ``lengths`` gives,
      per variable-length field, the longest in the topic (columns up to it,
      empty where a message has fewer) and whether lengths vary (then a
      ``.len`` column says how many this message has);
    * byte arrays: base64 text in one column, and ``.len`` (the field named
      ``bulk``, an image's pixels or a cloud's points: ``.len`` only, the
      PNG and PCD files hold them);
    * arrays of messages (TF's transforms, an action's status list): one
      JSON cell, a list of objects with these same column names.

    ``expand`` False puts variable-length arrays of numbers or strings in a
    JSON cell too, so that the columns depend on the type alone.
    """
    lengths = lengths or {}
    columns: List[Tuple[str, Any]] = []
    for name, slot_type in zip(message.__slots__, message._slot_types):
        value = getattr(message, name)
        key = f'{prefix}{name}'
        base, fixed, is_array = _split(slot_type)
        if slot_type in ('time', 'duration'):
            columns.append((key, exact_seconds(value.secs, value.nsecs)))
        elif is_array and base in _BYTES:
            data = bytes(value) if not isinstance(value, bytes) else value
            if key != bulk:
                columns.append((key, base64.b64encode(data).decode('ascii')))
            columns.append((f'{key}.len', len(data)))
        elif is_array and base in _PRIMITIVES and (expand or fixed is not None):
            items = [exact_seconds(v.secs, v.nsecs) if base in ('time', 'duration') else v for v in value]
            longest, varies = (fixed, False) if fixed is not None else lengths.get(key, (len(items), False))
            if varies:
                columns.append((f'{key}.len', len(items)))
            columns.extend((f'{key}.{i}', items[i] if i < len(items) else '') for i in range(max(longest, len(items))))
        elif is_array:
            columns.append((key, cell(list(value))))
        elif hasattr(value, '__slots__') and hasattr(value, '_slot_types'):
            columns.extend(flatten_message(value, f'{key}.', lengths, bulk, cell, expand))
        else:
            columns.append((key, value))
    return columns


def variable_arrays(message: Any, prefix: str = '') -> List[str]:
    """The variable-length arrays of numbers or strings (whose columns depend on the lengths)."""
    found = []
    for name, slot_type in zip(message.__slots__, message._slot_types):
        base, fixed, is_array = _split(slot_type)
        value = getattr(message, name)
        if is_array and fixed is None and base in _PRIMITIVES and base not in _BYTES:
            found.append(f'{prefix}{name}')
        elif not is_array and hasattr(value, '__slots__') and hasattr(value, '_slot_types') and \
                not _is_time(value):
            found.extend(variable_arrays(value, f'{prefix}{name}.'))
    return found


class ArrayLengths:
    """The first pass over a topic: the longest of each variable-length array, and whether lengths vary."""

    def __init__(self, fields: Sequence[str]):
        self.fields = list(fields)
        self.seen: Dict[str, Tuple[int, int]] = {}  # field: (shortest, longest)

    def add(self, message: Any) -> None:
        for field in self.fields:
            value = message
            for part in field.split('.'):
                value = getattr(value, part)
            shortest, longest = self.seen.get(field, (len(value), len(value)))
            self.seen[field] = (min(shortest, len(value)), max(longest, len(value)))

    def lengths(self) -> Dict[str, Tuple[int, bool]]:
        return {field: (longest, shortest != longest) for field, (shortest, longest) in self.seen.items()}


class TopicCsvWriter:
    """One CSV file per topic: a header from the message type (and ``lengths``), then a row per message.

    The columns are fixed before the first row: by the type's fields, and for
    variable-length arrays by ``lengths`` (``ArrayLengths`` of the whole
    topic), so no value falls outside them and the file does not depend on
    which message came first. A message of another type on the same topic
    (the bag allows it) would not fit: it is counted in ``dropped``, and the
    exporter says so.
    """

    def __init__(self, handle: IO[str], lengths: Optional[Dict[str, Tuple[int, bool]]] = None):
        self.writer = csv.writer(handle)
        self.lengths = lengths or {}
        self.header: List[str] = []
        self.index: Dict[str, int] = {}
        self.kind = ''
        self.rows = 0
        self.dropped = 0  # messages that did not fit the header (another type)

    def write(self, stamp: Tuple[int, int], message: Any) -> None:
        """Write a message received at ``stamp`` (secs, nsecs of the bag's time)."""
        kind = getattr(message, '_type', type(message).__name__)
        columns = flatten_message(message, lengths=self.lengths, bulk=self._bulk(kind))
        if not self.header:
            self.kind = kind
            self.header = ['bag_time'] + [name for name, _ in columns]
            self.index = {name: i for i, name in enumerate(self.header)}
            self.writer.writerow(self.header)
        if kind != self.kind or any(name not in self.index for name, _ in columns):
            self.dropped += 1
            return
        row: List[Any] = [''] * len(self.header)
        row[0] = exact_seconds(*stamp)
        for name, value in columns:
            row[self.index[name]] = value
        self.writer.writerow(row)
        self.rows += 1

    @staticmethod
    def _bulk(kind: str) -> str:
        return BULK_DATA.get(kind, '')


def message_arrays(message: Any) -> List[str]:
    """The top-level fields of ``message`` that are arrays of messages (``transforms`` of /tf)."""
    found = []
    for name, slot_type in zip(message.__slots__, message._slot_types):
        base, _, is_array = _split(slot_type)
        if is_array and base not in _PRIMITIVES:
            found.append(name)
    return found


class ElementCsvWriter:
    """The long table of one array-of-messages field: a row per element (``row``: the message's, from 0;
    ``index``: the element's). The columns are the element type's (``flatten_message(expand=False)``);
    an element of another type (the bag allows none) would be counted in ``dropped``."""

    def __init__(self, handle: IO[str], field: str):
        self.writer = csv.writer(handle)
        self.field = field
        self.header: List[str] = []
        self.index: Dict[str, int] = {}
        self.rows = 0
        self.messages = 0
        self.dropped = 0

    def write(self, stamp: Tuple[int, int], message: Any) -> None:
        when = exact_seconds(*stamp)
        for position, element in enumerate(getattr(message, self.field)):
            columns = flatten_message(element, expand=False)
            if not self.header:
                self.header = ['bag_time', 'row', 'index'] + [name for name, _ in columns]
                self.index = {name: i for i, name in enumerate(self.header)}
                self.writer.writerow(self.header)
            if any(name not in self.index for name, _ in columns):
                self.dropped += 1
                continue
            row: List[Any] = [''] * len(self.header)
            row[:3] = [when, self.messages, position]
            for name, value in columns:
                row[self.index[name]] = value
            self.writer.writerow(row)
            self.rows += 1
        self.messages += 1


_IMAGE_LAYOUTS = {
    'rgb8': (np.uint8, 3, None), 'bgr8': (np.uint8, 3, [2, 1, 0]),
    'rgba8': (np.uint8, 4, None), 'bgra8': (np.uint8, 4, [2, 1, 0, 3]),
    'mono8': (np.uint8, 1, None), '8UC1': (np.uint8, 1, None),
    'mono16': (np.uint16, 1, None), '16UC1': (np.uint16, 1, None),
    '32FC1': (np.float32, 1, None),
}


def image_to_array(encoding: str, height: int, width: int, step: int, data: bytes,
                   big_endian: bool = False) -> np.ndarray:
    """A sensor_msgs/Image's pixels as an array (height, width[, channels]) in RGB(A) order."""
    if encoding not in _IMAGE_LAYOUTS:
        raise ValueError(f'image encoding {encoding!r} is not supported '
                         f'(supported: {", ".join(sorted(_IMAGE_LAYOUTS))})')
    dtype, channels, order = _IMAGE_LAYOUTS[encoding]
    dtype = np.dtype(dtype).newbyteorder('>' if big_endian else '<')
    row_bytes = width * channels * dtype.itemsize
    if step < row_bytes or len(data) < step * height:
        raise ValueError(f'image data too short: {len(data)} bytes for {height} rows of {step}')
    rows = np.frombuffer(bytes(data), dtype=np.uint8)[:step * height].reshape(height, step)
    pixels = rows[:, :row_bytes].copy().view(dtype).reshape(height, width, channels)
    if order is not None:
        pixels = pixels[..., order]
    return pixels[..., 0] if channels == 1 else pixels


# PointField datatypes (sensor_msgs/PointField) and their numpy types.
_POINT_FIELD_TYPES = {1: 'i1', 2: 'u1', 3: 'i2', 4: 'u2', 5: 'i4', 6: 'u4', 7: 'f4', 8: 'f8'}


def cloud_to_array(fields: Sequence[Any], point_step: int, width: int, height: int,
                   data: bytes, big_endian: bool = False) -> np.ndarray:
    """A PointCloud2's points as a structured array of its (scalar) fields."""
    names, formats, offsets = [], [], []
    for field in fields:
        if field.datatype not in _POINT_FIELD_TYPES or field.count != 1:
            continue
        names.append(field.name)
        formats.append(('>' if big_endian else '<') + _POINT_FIELD_TYPES[field.datatype])
        offsets.append(field.offset)
    layout = np.dtype({'names': names, 'formats': formats, 'offsets': offsets,
                       'itemsize': point_step})
    count = width * height
    if len(data) < count * point_step:
        raise ValueError(f'cloud data too short: {len(data)} bytes for {count} points')
    return np.frombuffer(bytes(data), dtype=layout, count=count)


def points_to_pcd(points: np.ndarray) -> str:
    """ASCII PCD (v0.7) text of a structured point array with x, y, z (and rgb)."""
    wanted = [name for name in ('x', 'y', 'z', 'rgb', 'rgba') if name in points.dtype.names]
    if not {'x', 'y', 'z'} <= set(wanted):
        raise ValueError('a point cloud needs x, y and z fields to be written as PCD')
    sizes = [points.dtype[name].itemsize for name in wanted]
    kinds = ['F' if points.dtype[name].kind == 'f' else 'U' for name in wanted]
    header = [
        '# .PCD v0.7 - written by lfd_actions',
        'VERSION 0.7',
        'FIELDS ' + ' '.join(wanted),
        'SIZE ' + ' '.join(map(str, sizes)),
        'TYPE ' + ' '.join(kinds),
        'COUNT ' + ' '.join('1' for _ in wanted),
        f'WIDTH {len(points)}',
        'HEIGHT 1',
        'VIEWPOINT 0 0 0 1 0 0 0',
        f'POINTS {len(points)}',
        'DATA ascii',
    ]
    lines = [' '.join(repr(float(p[name])) if points.dtype[name].kind == 'f' else str(int(p[name]))
                      for name in wanted) for p in points]
    return '\n'.join(header + lines) + '\n'
