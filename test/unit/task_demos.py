"""Synthetic demonstrations of putting a block in a bowl, with their objects, and their parts (tests only).

The hand moves between waypoints on minimum-jerk paths (pointing down),
pausing between them; the fingers close on the block and open over the
bowl; the block's track moves with the hand while it is held. ``parts``
is what a segmentation would give: one labelled part per move.
"""
import numpy as np

from lfd_actions.dataset import Demonstration
from lfd_actions.segment.segmentation import Segment, Segmentation
from lfd_actions.tracked_objects import ObjectTrack

DOWN = np.array([1.0, 0.0, 0.0, 0.0])  # the hand pointing down (x, y, z, w)
OPEN, CLOSED = 0.014, 0.7  # rad
RATE = 40.0
HOME = (0.22, -0.20, 0.40)
HANG = 0.025  # m: the held block's centre below the tool point


def place_moves(block, bowl, hover=None):
    """(label, target, fingers after) of each move; ``hover``: an extra stop beside the block first."""
    bx, by = block
    wx, wy = bowl
    moves = [('push', (bx + hover[0], by + hover[1], 0.15), OPEN)] if hover is not None else []
    return moves + [('push', (bx, by, 0.15), OPEN), ('grasp', (bx, by, 0.05), CLOSED), ('lift', (bx, by, 0.15), CLOSED),
                    ('sweep', (wx, wy, 0.15), CLOSED), ('grasp', (wx, wy, 0.10), OPEN), ('grasp', (wx, wy, 0.15), OPEN)]


def place_demonstration(block=(0.38, -0.15), bowl=(0.40, 0.16), source='synthetic:1', hover=None, extra=None,
                        release=True):
    """The demonstration and its parts. ``extra``: a waypoint (x, y, z) the carry passes through, as a
    part of its own; ``release`` False: the hand never opens."""
    moves = place_moves(block, bowl, hover)
    if extra is not None:
        index = [label for label, _, _ in moves].index('sweep')
        moves.insert(index, ('sweep', extra, CLOSED))
    if not release:
        moves = [(label, target, CLOSED) for label, target, _ in moves]
    times, positions, fingers, parts = [0.0], [np.array(HOME)], [OPEN], []
    events = []  # (sample where the fingers begin, sample where they end, closing?)
    for label, target, after in moves:
        start_index = len(times) - 1
        start = positions[-1]
        distance = float(np.linalg.norm(np.asarray(target) - start))
        duration = max(1.0, distance / 0.1)
        for s in np.arange(1, int(duration * RATE) + 1) / (duration * RATE):
            blend = s ** 3 * (10 - 15 * s + 6 * s ** 2)
            times.append(times[-1] + 1 / RATE)
            positions.append(start + blend * (np.asarray(target) - start))
            fingers.append(fingers[-1])
        if after != fingers[-1]:
            begin = len(times) - 1
            for angle in np.linspace(fingers[-1], after, int(RATE) + 1)[1:]:  # one second for the fingers
                times.append(times[-1] + 1 / RATE)
                positions.append(positions[-1])
                fingers.append(float(angle))
            events.append((begin, len(times) - 1, after > fingers[begin]))
        for _ in range(int(0.3 * RATE)):  # a pause
            times.append(times[-1] + 1 / RATE)
            positions.append(positions[-1])
            fingers.append(fingers[-1])
        parts.append((start_index, len(times) - 1, label))
    times, positions, fingers = np.array(times), np.array(positions), np.array(fingers)
    n = len(times)
    joints = np.zeros((n, 8))
    joints[:, 6] = joints[:, 7] = fingers
    demo = Demonstration.from_arrays(times, joints, np.zeros((n, 8)), np.zeros((n, 8)), positions,
                                     np.tile(DOWN, (n, 1)), 'place_in_bowl', source)
    block_poses = np.tile([block[0], block[1], 0.025, 0, 0, 0, 1], (n, 1)).astype(float)
    if events:
        held_from = events[0][1]
        let_go = events[1][0] if len(events) > 1 else n
        block_poses[held_from:let_go, :3] = positions[held_from:let_go] - [0, 0, HANG]
        block_poses[let_go:, :3] = block_poses[let_go - 1, :3] if let_go < n else block_poses[let_go:, :3]
    demo.objects = {'block_1': ObjectTrack('block_1', times, block_poses),
                    'bowl': ObjectTrack('bowl', times[:1], [[bowl[0], bowl[1], 0.0, 0, 0, 0, 1]])}
    segments = [Segment(a, b + 1, float(times[a]), float(times[b]), label, 1.0) for a, b, label in parts]
    return demo, segments


class PartsOf:
    """A segmenter for ``learn_program`` that gives each demonstration its known parts."""

    def __init__(self, *pairs):
        self.parts = {id(demo): segments for demo, segments in pairs}

    def __call__(self, classifier, demo, options):
        return Segmentation(self.parts[id(demo)], '', None)
