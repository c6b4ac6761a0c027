"""export_bag: what a capture holds, and its topics as CSV, PNG and PCD files.

    export_bag --summary [--expect TOPIC ...] BAG     file, duration, counts per topic
    export_bag [-o DIR] [--images] [--clouds] BAG     one CSV per topic (+ PNG, PCD), nothing left out
    export_bag --reindex-in-place BAG                 an unclosed bag's index rebuilt in place

Reads bags with the rosbag API (not ``rostopic echo``). Used by
capture_all.sh to report what it wrote and to export a finished capture.
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Dict, List, Optional, Tuple

import rosbag

from lfd_actions.record.bag_export import (
    BULK_DATA, ArrayLengths, ElementCsvWriter, TopicCsvWriter, cloud_to_array, image_to_array, message_arrays,
    points_to_pcd, topic_file_name, variable_arrays)


def summarise(path: str, expected: List[str]) -> int:
    """Print the bag's duration and counts; name expected topics that are empty."""
    with rosbag.Bag(path) as bag:
        info = bag.get_type_and_topic_info()
        counts = {_plain(topic): details.message_count for topic, details in info.topics.items()}
        start = bag.get_start_time() if counts else 0.0
        end = bag.get_end_time() if counts else 0.0
        size = os.path.getsize(path)
    print(f'wrote {path} ({size / 1e6:.1f} MB, {end - start:.1f} s of messages)')
    for topic in sorted(set(counts) | {_plain(t) for t in expected}):
        count = counts.get(topic, 0)
        note = '' if count else '   <- published nothing'
        print(f'  {count:8d}  {topic}{note}')
    silent = [t for t in expected if counts.get(_plain(t), 0) == 0]
    if silent:
        print(f'warning: {len(silent)} topic(s) published nothing: {", ".join(silent)}',
              file=sys.stderr)
    return 0


def reindex_in_place(path: str) -> int:
    """Rebuild an unclosed bag's index in the file itself, with no backup copy.

    ``rosbag reindex`` first copies the bag, which a full disk has no room
    for. In place, the chunk cut short by the failed write is cut off and
    the index written after the last whole one; a reindex that fails half
    way leaves a bag that can be reindexed again.
    """
    with rosbag.Bag(path, 'a', allow_unindexed=True) as bag:
        for _offset in bag.reindex():
            pass
    with rosbag.Bag(path) as bag:
        print(f'reindexed {path} in place: {bag.get_message_count()} messages')
    return 0


def _plain(topic: str) -> str:
    """A topic name without its leading slash: rosbag keeps relative names as given."""
    return topic.lstrip('/')


def export(path: str, directory: str, images: bool, clouds: bool) -> int:
    """Write one CSV per topic (and one per array-of-messages field), PNG/PCD files if asked."""
    os.makedirs(directory, exist_ok=True)
    writers: Dict[str, TopicCsvWriter] = {}
    elements: Dict[str, List[ElementCsvWriter]] = {}
    handles = []
    counters: Dict[str, int] = {}
    unwritten: Dict[str, List[str]] = {}  # topic: why images or clouds could not be written
    try:
        with rosbag.Bag(path) as bag:
            lengths = _array_lengths(bag)
            for topic, message, stamp in bag.read_messages():
                name = topic_file_name(topic)
                if topic not in writers:
                    handle = open(os.path.join(directory, name + '.csv'), 'w', newline='')
                    handles.append(handle)
                    writers[topic] = TopicCsvWriter(handle, lengths.get(topic))
                    elements[topic] = []
                    for field in message_arrays(message):
                        handle = open(os.path.join(directory, f'{name}.{field}.csv'), 'w', newline='')
                        handles.append(handle)
                        elements[topic].append(ElementCsvWriter(handle, field))
                when = (stamp.secs, stamp.nsecs)
                writers[topic].write(when, message)
                for writer in elements[topic]:
                    writer.write(when, message)
                index = counters[topic] = counters.get(topic, 0) + 1
                kind = getattr(message, '_type', '')
                try:
                    if images and kind == 'sensor_msgs/Image':
                        _write_png(message, os.path.join(directory, name, f'{index:06d}.png'))
                    elif clouds and kind == 'sensor_msgs/PointCloud2':
                        _write_pcd(message, os.path.join(directory, name, f'{index:06d}.pcd'))
                except ValueError as error:  # an encoding or layout this exporter cannot read
                    unwritten.setdefault(topic, []).append(str(error))
    finally:
        for handle in handles:
            handle.close()
    warnings = []
    for topic, writer in sorted(writers.items()):
        tables = ''.join(f', {w.rows} in {topic_file_name(topic)}.{w.field}.csv' for w in elements[topic])
        print(f'  {writer.rows:8d} rows  {topic}{tables}')
        if writer.dropped or any(w.dropped for w in elements[topic]):
            warnings.append(f'{topic}: {writer.dropped} messages of another type than the first '
                            f'({writer.kind}) are not in its CSV')
        if writer.kind in BULK_DATA and not (images if writer.kind.endswith('Image') else clouds):
            print(f'            ({writer.kind}: the CSV holds the size of each; '
                  f'{"--images" if writer.kind.endswith("Image") else "--clouds"} writes them)')
    for topic, reasons in sorted(unwritten.items()):
        warnings.append(f'{topic}: {len(reasons)} could not be written ({reasons[0]}); the CSV has them by size')
    for warning in warnings:
        print(f'warning: {warning}', file=sys.stderr)
    print(f'exported {path} to {directory}')
    return 0


def _array_lengths(bag) -> Dict[str, Dict[str, Tuple[int, bool]]]:
    """The first pass: per topic with variable-length arrays of numbers or strings, their lengths.

    A topic's first message tells whether it has such arrays; only those
    topics are read through (the bag's index gives one topic's messages).
    """
    found = {}
    for topic in bag.get_type_and_topic_info().topics:
        measured = None
        for _, message, _ in bag.read_messages(topics=[topic]):
            if measured is None:
                fields = variable_arrays(message)
                if not fields:
                    break
                measured = ArrayLengths(fields)
            measured.add(message)
        if measured is not None:
            found[topic] = measured.lengths()
    return found


def _write_png(message, path: str) -> None:
    from PIL import Image
    pixels = image_to_array(message.encoding, message.height, message.width, message.step,
                            message.data, bool(message.is_bigendian))
    os.makedirs(os.path.dirname(path), exist_ok=True)
    Image.fromarray(pixels).save(path)


def _write_pcd(message, path: str) -> None:
    points = cloud_to_array(message.fields, message.point_step, message.width, message.height,
                            message.data, bool(message.is_bigendian))
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w') as handle:
        handle.write(points_to_pcd(points))


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='export_bag', description=__doc__.split('\n')[0])
    parser.add_argument('bags', nargs='+', metavar='BAG')
    parser.add_argument('--summary', action='store_true', help='only print what the bag holds')
    parser.add_argument('--reindex-in-place', action='store_true',
                        help='rebuild an unclosed bag\'s index in the file, with no backup copy '
                             '(for a full disk)')
    parser.add_argument('--expect', action='append', default=[], metavar='TOPIC',
                        help='with --summary: report this topic if it published nothing')
    parser.add_argument('-o', '--output', help='directory for the files (default: BAG without .bag)')
    parser.add_argument('--images', action='store_true', help='also write images as PNG files')
    parser.add_argument('--clouds', action='store_true', help='also write point clouds as PCD files')
    arguments = parser.parse_args([a for a in (sys.argv[1:] if argv is None else argv) if ':=' not in a])
    status = 0
    for path in arguments.bags:
        try:
            if arguments.reindex_in_place:
                reindex_in_place(path)
            elif arguments.summary:
                summarise(path, arguments.expect)
            else:
                directory = arguments.output or os.path.splitext(path)[0]
                if len(arguments.bags) > 1 and arguments.output:
                    directory = os.path.join(arguments.output, os.path.splitext(os.path.basename(path))[0])
                export(path, directory, arguments.images, arguments.clouds)
        except (OSError, rosbag.ROSBagException, ValueError) as error:
            print(f'export_bag: {path}: {error}', file=sys.stderr)
            status = 1
    return status
