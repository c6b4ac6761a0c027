#!/usr/bin/env python3
"""rostest: the scripted demonstrations recorded from the simulated driver have the right shape.

The demonstrator runs as its own node against the simulator; this checker
waits for its dataset file and looks at what was recorded: lift raises the
hand, push moves it outwards along where it points, sweep swings it
sideways about the base, grasp opens and closes the fingers. For a chain it
checks the label and the boundaries sidecar too, segment by segment.
"""
import json
import math
import os
import time
import unittest

import numpy as np
import rospy
import rostest

from lfd_actions import rotations
from lfd_actions.classify.features import stale_first_sample
from lfd_actions.dataset import read_dataset
from lfd_actions.record.recording import boundaries_path

FINGERS_CLOSED = 7200 * 0.7 / 5000


def wait_for_lines(path, count, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if os.path.exists(path):
            with open(path, encoding='utf-8') as handle:
                if sum(1 for _ in handle) >= count:
                    return True
        time.sleep(0.5)
    return False


class Shape:
    """Measures of one recorded primitive."""

    def __init__(self, samples):
        self.samples = samples
        self.positions = samples[:, 25:28]
        self.fingers = samples[:, 19]
        self.travel = self.positions[-1] - self.positions[0]
        azimuths = np.unwrap(np.arctan2(self.positions[:, 1], self.positions[:, 0]))
        self.turn = azimuths[-1] - azimuths[0]
        rotation = rotations.quaternion_to_matrix(samples[0, 28:32])
        pointing = rotation[:, 2].copy()
        pointing[2] = 0.0
        self.pointing = pointing / np.linalg.norm(pointing)
        start = self.positions[0].copy()
        start[2] = 0.0
        self.outwards = start / np.linalg.norm(start)


class DemonstrateTest(unittest.TestCase):
    @classmethod
    def tearDownClass(cls):
        path = rospy.get_param('/demonstrate_test/output')
        for leftover in (path, boundaries_path(path)):
            if os.path.exists(leftover):
                os.unlink(leftover)

    def check_shape(self, label, samples):
        shape = Shape(samples)
        horizontal = np.linalg.norm(shape.travel[:2])
        if label == 'lift':
            self.assertGreater(shape.travel[2], 0.1, f'lift rose {shape.travel[2]:.3f} m')
            self.assertLess(horizontal, 0.3 * shape.travel[2], 'lift drifted sideways')
            self.assertGreater(shape.fingers.min(), 0.9 * FINGERS_CLOSED, 'lift with an open hand')
        elif label == 'push':
            # In a chain a push may start high and far out, with little room
            # left or near a wrist singularity, so it goes less far there.
            least = rospy.get_param('~least_push', 0.1)
            self.assertGreater(horizontal, least, f'push moved {horizontal:.3f} m')
            along = shape.travel[:2] @ shape.pointing[:2] / horizontal
            self.assertGreater(along, math.cos(math.radians(45)), 'push not along the hand')
            self.assertGreater(shape.travel[:2] @ shape.outwards[:2], 0.5 * least, 'push not outwards')
            self.assertLess(abs(shape.travel[2]), 0.05)
        elif label == 'sweep':
            self.assertGreater(abs(shape.turn), 1.0, f'sweep turned {shape.turn:.2f} rad about the base')
            self.assertGreater(abs(shape.travel[1]), 0.2, f'sweep moved {shape.travel[1]:.3f} m in y')
            self.assertLess(abs(shape.travel[2]), 0.05)
        elif label == 'grasp':
            self.assertLess(shape.fingers.min(), 0.1, 'the hand never opened')
            self.assertGreater(shape.fingers[-1], 0.9 * FINGERS_CLOSED, 'the hand did not close again')
            self.assertGreater(shape.fingers[0], 0.9 * FINGERS_CLOSED, 'the hand was open already')
            self.assertLess(np.linalg.norm(shape.travel), 0.05, 'the arm moved during the grasp')
        else:
            self.fail(f'unexpected label {label}')

    def test_recorded_primitives_have_their_shape(self):
        path = rospy.get_param('/demonstrate_test/output')
        expected = rospy.get_param('~labels').split(',')
        chain = rospy.get_param('~chain', False)
        lines = 1 if chain else len(expected)
        self.assertTrue(wait_for_lines(path, lines, rospy.get_param('~timeout', 240.0)),
                        f'{path} did not get {lines} demonstrations in time')
        dataset = read_dataset(path, strict=True)
        self.assertEqual(len(dataset), lines)
        for demo in dataset:
            self.assertFalse(stale_first_sample(demo.times))
            rate = (len(demo) - 1) / (demo.times[-1] - demo.times[0])
            self.assertAlmostEqual(rate, 40.0, delta=2.0)
            # a person's demonstration starts at rest
            start = demo.tool_positions[:8]
            self.assertLess(np.linalg.norm(start[-1] - start[0]), 0.003)
        if not chain:
            self.assertEqual([d.label for d in dataset], expected)
            for demo in dataset:
                self.check_shape(demo.label, demo.samples)
            return
        demo = dataset.demonstrations[0]
        self.assertEqual(demo.label, '|'.join(expected))
        with open(boundaries_path(path), encoding='utf-8') as handle:
            record = json.loads(handle.readline())
        self.assertEqual(record['line'], 1)
        segments = record['segments']
        self.assertEqual([s['label'] for s in segments], expected)
        self.assertEqual(segments[0]['start'], 0)
        self.assertEqual(segments[-1]['stop'], len(demo))
        for before, after in zip(segments, segments[1:]):
            self.assertEqual(before['stop'], after['start'])
        for segment in segments:
            self.assertGreater(segment['stop'] - segment['start'], 20)
            self.check_shape(segment['label'], demo.samples[segment['start']:segment['stop']])


if __name__ == '__main__':
    rospy.init_node('demonstrate_check')
    rostest.rosrun('lfd_actions', 'demonstrate_check', DemonstrateTest)
