#!/usr/bin/env python3
"""rostest: recognize_live names the scripted demonstrator's chains as they are performed.

The demonstrator performs chains on the simulator (on simulated time) while
recognize_live follows the driver's topics; this checker records every
~state and, once the chains are written with their true boundaries, scores
the label timeline as ``classify_action -g --online`` scores a replay
(``lfd_actions.live.evaluation``). It prints the figures (docs/benchmarks.md
takes them from here) and checks that ~state came at its rate of simulated
time and that each primitive was named.
"""
import json
import time
import unittest

import numpy as np
import rospy
import rostest

from lfd_actions.dataset import read_dataset
from lfd_actions.live.evaluation import LiveSummary, Timeline, score
from lfd_actions.msg import LiveRecognition
from lfd_actions.dataset import count_lines
from lfd_actions.record.recording import boundaries_path
from lfd_actions.segment.group_evaluation import read_boundaries


class RecognizeLiveTest(unittest.TestCase):
    def setUp(self):
        self.states = []
        self.subscriber = rospy.Subscriber('recognize_live/state', LiveRecognition,
                                           lambda m: self.states.append((rospy.get_time(), m)))

    def wait_for_chains(self, path, count, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if count_lines(path) >= count and count_lines(boundaries_path(path)) >= count:
                time.sleep(1.0)  # the last states of the last chain
                return True
            time.sleep(0.5)
        return False

    def test_chains_are_named_as_they_are_performed(self):
        path = rospy.get_param('/recognize_live_test/output')
        count = rospy.get_param('~chains')
        self.assertTrue(self.wait_for_chains(path, count, rospy.get_param('~timeout', 400.0)),
                        f'{path} did not get {count} chains in time')
        self.subscriber.unregister()
        received = list(self.states)
        self.assertGreater(len(received), 50)
        # The rate, in simulated time, between the first and the last state.
        clock = np.array([t for t, _ in received])
        rate = (len(clock) - 1) / (clock[-1] - clock[0])
        stamps = np.array([m.header.stamp.to_sec() for _, m in received])
        labels = [m.label for _, m in received]
        keep = np.concatenate([[True], np.diff(stamps) > 0])  # one state per new sample time
        timeline = Timeline(stamps[keep], [label for label, k in zip(labels, keep) if k])
        truth = read_boundaries(boundaries_path(path))
        summary = LiveSummary(update_seconds=[m.update_duration for _, m in received])
        for number, demo in enumerate(read_dataset(path, strict=True), start=1):
            scores = score(timeline, demo, demo.labels, truth[number])
            self.assertEqual([s.label for s in scores], demo.labels)
            summary.primitives.extend(scores)
        figures = summary.as_json()
        figures.update({'rate_hz': rate, 'states': len(received),
                        'driver': rospy.get_param('~driver'), 'pauses': rospy.get_param('~pauses')})
        print('recognize_live figures: ' + json.dumps(figures, sort_keys=True), flush=True)
        rospy.loginfo('recognize_live figures: %s', json.dumps(figures, sort_keys=True))
        self.assertGreaterEqual(rate, 9.5, f'~state at {rate:.2f} Hz of simulated time')
        for primitive in summary.primitives:
            duration = primitive.span[1] - primitive.span[0]
            self.assertLess(primitive.delay, duration, f'{primitive.label} was never named')
        self.assertGreater(figures['frame_accuracy'], 0.6)
        parts = [p.label for p in received[-1][1].parts]
        self.assertTrue(parts, 'no part was finished')
        for _, message in received:
            self.assertTrue(0.0 <= message.progress <= 1.0 and 0.0 <= message.confidence <= 1.0)
            self.assertEqual(message.has_prediction, message.label != 'idle')
            self.assertEqual(message.dataset_size, 80)


if __name__ == '__main__':
    rospy.init_node('recognize_live_check')
    rostest.rosrun('lfd_actions', 'recognize_live_check', RecognizeLiveTest)
