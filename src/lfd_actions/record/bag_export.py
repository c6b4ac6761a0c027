"""Turning recorded ROS messages into plain files: CSV rows, PNG images, PCD clouds.

Works on any genpy message object (its ``__slots__`` and ``_slot_types``)
without importing rospy; the adapter in ``lfd_actions.nodes.export_bag``
reads the bag and hands the messages over.
"""
from __future__ import annotations

import csv
import re
from typing import Any, Dict, IO, List, Sequence, Tuple

import numpy as np

# Byte arrays longer than this (image or cloud data) are summarised by their
# length in a CSV row; the image and cloud exporters write them out instead.
MAX_INLINE_BYTES = 64
_PRIMITIVE_ARRAY = re.compile(r'^(u?int\d+|float\d+|bool|string|byte|char)\[\d*\]$')


def topic_file_name(topic: str) -> str:
    """A file name for a topic: '/a/b_c' -> 'a__b_c'."""
    name = topic.strip('/').replace('/', '__')
    return re.sub(r'[^A-Za-z0-9_.-]', '_', name) or 'root'


def flatten_message(message: Any, prefix: str = '') -> List[Tuple[str, Any]]:
    """(column, value) pairs of every field, nested names joined with '.'.

    Times and durations become seconds; arrays of numbers get one column per
    element (``position.0``, ``position.1``...); long byte arrays become their
    length (``data.len``).
    """
    columns: List[Tuple[str, Any]] = []
    for name, slot_type in zip(message.__slots__, message._slot_types):
        value = getattr(message, name)
        key = f'{prefix}{name}'
        if slot_type in ('time', 'duration'):
            columns.append((key, value.to_sec()))
        elif slot_type in ('uint8[]', 'char[]', 'byte[]') or (
                isinstance(value, (bytes, bytearray)) and slot_type.endswith(']')):
            data = bytes(value) if not isinstance(value, bytes) else value
            if len(data) > MAX_INLINE_BYTES:
                columns.append((f'{key}.len', len(data)))
            else:
                columns.extend((f'{key}.{i}', b) for i, b in enumerate(data))
        elif _PRIMITIVE_ARRAY.match(slot_type):
            columns.extend((f'{key}.{i}', item) for i, item in enumerate(value))
        elif slot_type.endswith(']'):
            for i, item in enumerate(value):
                columns.extend(flatten_message(item, f'{key}.{i}.'))
        elif hasattr(value, '__slots__') and hasattr(value, '_slot_types'):
            columns.extend(flatten_message(value, f'{key}.'))
        else:
            columns.append((key, value))
    return columns


class TopicCsvWriter:
    """One CSV file per topic: a header from the first message, then a row per message.

    Messages with variable-length arrays may have other columns than the
    first: missing ones are left empty, extra ones counted in ``dropped``.
    """

    def __init__(self, handle: IO[str]):
        self.writer = csv.writer(handle)
        self.header: List[str] = []
        self.index: Dict[str, int] = {}
        self.rows = 0
        self.dropped = 0

    def write(self, stamp: float, message: Any) -> None:
        columns = flatten_message(message)
        if not self.header:
            self.header = ['bag_time'] + [name for name, _ in columns]
            self.index = {name: i for i, name in enumerate(self.header)}
            self.writer.writerow(self.header)
        row: List[Any] = [''] * len(self.header)
        row[0] = f'{stamp:.9f}'
        for name, value in columns:
            position = self.index.get(name)
            if position is None:
                self.dropped += 1
            else:
                row[position] = value
        self.writer.writerow(row)
        self.rows += 1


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
