"""``export_dataset``: demonstrations (dataset files, capture_all bags) as a LeRobot v3.0 dataset.

    export_dataset INPUT... --format lerobot -o DIR [--fps N] [--task TEXT] [--segment [-d PRIMITIVES]]
                   [--action auto|commands|state] [--video lossless|compact]

No ROS here: bags are read by the reader the node hands over
(``lfd_actions.nodes.export_dataset``). Every input is read and every
episode built before anything is written; the dataset is written into a
directory beside DIR and renamed to DIR when it is complete and passes the
layout check (``lerobot_schema``), so DIR holds a whole dataset or nothing.
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from ..cli.common import UsageError, load, run_command
from ..dataset import Demonstration
from .episodes import ACTION_SOURCES, NO_SUBTASK, Episode, Recording, build_episode
from .lerobot_schema import check_dataset
from .lerobot_writer import LeRobotWriter
from .staging import staged_directory
from .video import VIDEO_QUALITIES

FORMATS = ('lerobot',)
DEFAULT_FPS = 40  # the 2016 driver's status rate, at which the lab's demonstrations were sampled
ROBOT_TYPE = 'kinova_mico'
# The node's bag reader: path -> (Recording, notes), raising ValueError with the reason.
BagReader = Callable[[str], Tuple[Recording, List[str]]]

ACTION_TEXT = {
    'commands': 'what the driver received (from the bag): the velocity command in force at the frame '
                '(m/s, rad/s, mico_link_base; zero once the driver\'s timeout has passed since the last) '
                'and the last finger goal as target angles (rad; the fingers\' own angles before the first)',
    'state': 'the state\'s differences (the dataset holds no commands): the tool\'s velocity from the '
             'frame\'s sample to the next (m/s, rad/s, mico_link_base) and the next sample\'s finger '
             'angles (rad)',
}
STATE_TEXT = ('joint angles mico_joint_1..6 and mico_joint_finger_1..2 (rad, the 2016 driver\'s convention), '
              'tool position (m) and orientation (quaternion x, y, z, w) in mico_link_base')
FRAMES_TEXT = ('frames 1/fps apart; each holds the newest sample at or before its time (sample and hold); '
               'sample_index is that sample\'s row in its demonstration (a stale first sample starts none)')


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='export_dataset', description='Export demonstrations (dataset files and capture_all bags) as a '
        'dataset for learning tools: LeRobot\'s v3.0 layout, one episode per demonstration.')
    parser.add_argument('inputs', nargs='+', metavar='INPUT', help='dataset files (.csv) and bags (.bag)')
    parser.add_argument('--format', choices=FORMATS, default='lerobot', help='the layout (lerobot, v3.0)')
    parser.add_argument('-o', '--output', required=True, metavar='DIR',
                        help='the dataset\'s directory: new, or empty')
    parser.add_argument('--fps', type=int, default=DEFAULT_FPS, metavar='N',
                        help='frames per second (default %(default)s)')
    parser.add_argument('--task', metavar='TEXT',
                        help='every episode\'s task (default: its label; needed for unlabelled ones)')
    parser.add_argument('--segment', action='store_true',
                        help='each frame\'s subtask from the segmentation (classify_action -g)')
    parser.add_argument('-d', '--primitives', action='append', default=[], metavar='DATASET',
                        help='with --segment: the labelled primitives it compares with (repeatable; '
                             'default: the package\'s default dataset)')
    parser.add_argument('--action', choices=('auto',) + ACTION_SOURCES, default='auto',
                        help='commands: what the driver received (bags that hold them); state: the state\'s '
                             'differences; auto (default): commands when every input holds them')
    parser.add_argument('--video', choices=VIDEO_QUALITIES, default='lossless',
                        help='camera videos: lossless (default, every pixel kept) or compact (plays in browsers)')
    parser.add_argument('--strict', action='store_true', help='refuse a dataset file with any malformed line')
    return parser


def read_inputs(paths: Sequence[str], strict: bool, read_bag: Optional[BagReader]) -> List[Recording]:
    """Every demonstration of the inputs, in order; UsageError naming the input that cannot be read."""
    recordings: List[Recording] = []
    for path in paths:
        if path.endswith('.bag'):
            if read_bag is None:
                raise UsageError(f'{path}: reading bags needs ROS (run it as rosrun lfd_actions export_dataset)')
            try:
                recording, notes = read_bag(path)
            except ValueError as error:
                raise UsageError(f'{error} (nothing written)') from None
            for note in notes:
                print(f'warning: {path}: {note}', file=sys.stderr)
            recordings.append(recording)
        else:
            dataset = load([path], strict, 'dataset')
            if not dataset.demonstrations:
                raise UsageError(f'{path} holds no demonstration: nothing to export (nothing written)')
            recordings.extend(Recording(demo) for demo in dataset)
    return recordings


def choose_action(recordings: Sequence[Recording], wanted: str) -> str:
    """The action source: ``wanted``, or for auto commands where every input holds them."""
    lacking = [r.demo.source for r in recordings if r.commands is None]
    if wanted == 'auto':
        return 'state' if lacking else 'commands'
    if wanted == 'commands' and lacking:
        raise UsageError(f'--action commands: {len(lacking)} input(s) hold no driver commands '
                         f'({", ".join(lacking[:3])}{"..." if len(lacking) > 3 else ""}): use --action state '
                         '(nothing written)')
    return wanted


def cameras_of(recordings: Sequence[Recording]) -> Dict[str, Tuple[int, int, int]]:
    """The cameras every recording shares (same name and size); UsageError if they differ."""
    seen = {r.demo.source: {n: tuple(s.shape) for n, s in r.images.items()} for r in recordings}
    first = next(iter(seen.values()))
    odd = [source for source, cameras in seen.items() if cameras != first]
    if odd:
        raise UsageError(f'the inputs\' cameras differ ({recordings[0].demo.source}: {first or "none"}; '
                         f'{odd[0]}: {seen[odd[0]] or "none"}): a dataset\'s episodes share their features, '
                         'export them separately (nothing written)')
    return first


def segmenter(paths: Sequence[str], strict: bool):
    """A function demo -> [(start, end, label)] from the classifier fitted on ``paths``."""
    from ..classify.classifier import KNeighborsDTW
    from ..segment.segmentation import segment_and_classify
    labelled = [d for d in load(paths, strict, 'primitives dataset') if d.label]
    if not labelled:
        raise UsageError(f'--segment: the primitives ({", ".join(paths)}) hold no labelled demonstration')
    try:
        classifier = KNeighborsDTW().fit(labelled)
    except ValueError as error:
        raise UsageError(f'--segment: primitives: {error}') from None

    def parts(demo: Demonstration) -> List[Tuple[int, int, str]]:
        return [(s.start, s.end, s.label) for s in segment_and_classify(classifier, demo)]
    return parts


def build_episodes(recordings: Sequence[Recording], arguments, action: str) -> List[Episode]:
    if arguments.fps < 1:
        raise UsageError(f'--fps must be at least 1, got {arguments.fps}')
    unlabelled = [r.demo.source for r in recordings if not r.demo.label]
    if unlabelled and arguments.task is None:
        raise UsageError(f'{len(unlabelled)} demonstration(s) have no label ({", ".join(unlabelled[:3])}'
                         f'{"..." if len(unlabelled) > 3 else ""}): give their task with --task TEXT '
                         '(nothing written)')
    if arguments.task is not None and not arguments.task.strip():
        raise UsageError('--task must not be empty')
    parts = segmenter(arguments.primitives, arguments.strict) if arguments.segment else None
    episodes = []
    for recording in recordings:
        try:
            segments = parts(recording.demo) if parts else None
            episodes.append(build_episode(recording, arguments.fps, action,
                                          arguments.task if arguments.task is not None else recording.demo.label,
                                          segments))
        except ValueError as error:
            raise UsageError(f'{error} (nothing written)') from None
    return episodes


def export(arguments, read_bag: Optional[BagReader] = None) -> int:
    if arguments.segment and not arguments.primitives:
        raise UsageError('--segment needs the primitives to compare with (-d DATASET)')
    if arguments.primitives and not arguments.segment:
        raise UsageError('-d goes with --segment')
    from .staging import check_target
    try:
        check_target(arguments.output)
    except ValueError as error:
        raise UsageError(str(error)) from None
    recordings = read_inputs(arguments.inputs, arguments.strict, read_bag)
    action = choose_action(recordings, arguments.action)
    cameras = cameras_of(recordings)
    episodes = build_episodes(recordings, arguments, action)
    extra = {'lfd_actions': {
        'exporter': 'lfd_actions export_dataset', 'state': STATE_TEXT, 'action_source': action,
        'action': ACTION_TEXT[action], 'frames': FRAMES_TEXT,
        'subtasks': (f'each frame\'s primitive from the segmentation (classify_action -g) against '
                     f'{", ".join(os.path.basename(p) for p in arguments.primitives)}; "{NO_SUBTASK}" where '
                     'it lies in no part') if arguments.segment else None,
        'sources': [e.source for e in episodes]}}
    try:
        with staged_directory(arguments.output) as staging:
            writer = LeRobotWriter(staging, arguments.fps, cameras, arguments.segment, arguments.video)
            for episode, recording in zip(episodes, recordings):
                writer.add(episode, recording)
            info = writer.finish(ROBOT_TYPE, extra)
            problems = check_dataset(staging, decode_videos=False)
            if problems:
                raise RuntimeError('the written dataset fails the layout check (a bug; nothing written): '
                                   + '; '.join(problems[:5]))
    except (OSError, ValueError, RuntimeError) as error:
        raise UsageError(f'{error} (nothing written)') from None
    subtasks = f', {len(writer.subtask_names)} subtasks' if arguments.segment else ''
    videos = f', {len(cameras)} camera(s) as video' if cameras else ''
    print(f'exported {info["total_episodes"]} episodes ({info["total_frames"]} frames at {arguments.fps} fps, '
          f'{info["total_tasks"]} tasks{subtasks}{videos}; action: {action}) to {arguments.output}')
    return 0


def main(argv: Optional[List[str]] = None, read_bag: Optional[BagReader] = None,
         default_primitives: Optional[str] = None) -> int:
    given = sys.argv[1:] if argv is None else argv
    arguments = build_parser().parse_intermixed_args([a for a in given if ':=' not in a])
    if arguments.segment and not arguments.primitives and default_primitives:
        arguments.primitives = [default_primitives]
    return run_command(lambda a: export(a, read_bag), arguments, program='export_dataset')
