#!/usr/bin/env python3
"""rostest: the ClassifyAction and ConfirmAction services on the default dataset.

Nodes (classify_service.test): /classify_action (supervised, learns into the
scratch file), /unsupervised/classify_action (never learns; classifies each
arriving demonstration), /empty/classify_action (supervised, no dataset yet).
Expected answers come from the classifier run here, on the same files.
"""
import contextlib
import io
import json
import os
import subprocess
import tempfile
import threading
import unittest

import numpy as np
import rospy
import rostest

from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.synthetic import make_dataset, make_demonstration
from lfd_actions.cli import offline
from lfd_actions.dataset import Demonstration, read_dataset, write_dataset
from lfd_actions.msg import ClassificationResult
from lfd_actions.msg import Demonstration as DemonstrationMsg
from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest, ConfirmAction

SERVICES = ('/classify_action', '/confirm_action', '/unsupervised/classify_action',
            '/unsupervised/confirm_action', '/empty/classify_action', '/empty/confirm_action')


def request(demo=None, k=0, segment=False):
    message = DemonstrationMsg() if demo is None else demonstration_to_msg(demo)
    return ClassifyActionRequest(demonstration=message, k=k, segment=segment)


def rosrun(*arguments):
    return subprocess.run(['rosrun', 'lfd_actions', 'classify_action', *arguments],
                          capture_output=True, text=True, timeout=120)


class ClassifyServiceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        for name in SERVICES:
            rospy.wait_for_service(name, timeout=90)
        cls.default_dataset = rospy.get_param('~default_dataset')
        cls.scratch = rospy.get_param('~scratch')
        cls.empty = rospy.get_param('~empty')
        cls.stored = read_dataset(cls.default_dataset).demonstrations
        cls.reference = KNeighborsDTW().fit(cls.stored)  # the node's defaults: k automatic (3)
        cls.classify = rospy.ServiceProxy('/classify_action', ClassifyAction)
        cls.confirm = rospy.ServiceProxy('/confirm_action', ConfirmAction)
        cls.unsupervised = rospy.ServiceProxy('/unsupervised/classify_action', ClassifyAction)

    @classmethod
    def tearDownClass(cls):
        for path in (cls.scratch, cls.empty):
            if os.path.exists(path):
                os.unlink(path)

    def assert_answer_is(self, response, demo, k=3, expected=None):
        expected = expected or self.reference.classify(demo, k)
        self.assertTrue(response.success, response.message)
        self.assertEqual(response.label, expected.label)
        self.assertEqual(response.confidence, expected.confidence)
        self.assertEqual(list(response.neighbour_labels), [n.label for n in expected.neighbours])
        np.testing.assert_allclose(response.neighbour_distances,
                                   [n.distance for n in expected.neighbours], rtol=1e-12)

    def test_bad_requests_are_answered_and_the_node_lives_on(self):
        demo = make_demonstration('lift', np.random.default_rng(1))
        nan = demo.samples.copy()
        nan[5, 4] = np.nan
        cases = [
            (request(Demonstration(nan, '')), 'NaN'),
            (request(Demonstration(demo.samples[:1], '')), 'at least 2 are needed'),
        ]
        six = request(demo)
        six.demonstration.joint_names = six.demonstration.joint_names[:6]
        cases.append((six, 'joint_names must be'))
        short = request(demo)
        for sample in short.demonstration.samples:
            sample.position = sample.position[:6]
        cases.append((short, '6 joint positions, expected 8'))
        for bad, reason in cases:
            response = self.classify(bad)
            self.assertFalse(response.success)
            self.assertIn(reason, response.message)
        before = os.path.exists(self.scratch) and open(self.scratch).read()
        for label, reason in (('a,b', 'not a single token'), ('a\nb', 'not a single token'),
                              ('two words', 'whitespace'), ('', 'empty')):
            response = self.confirm(label, 0)
            self.assertFalse(response.success)
            self.assertIn(reason, response.message)
        self.assertEqual(os.path.exists(self.scratch) and open(self.scratch).read(), before)
        self.assert_answer_is(self.classify(request(demo)), demo)

    def test_segment_true_answers_the_parts_of_a_chained_recording(self):
        from lfd_actions.segment.chaining import chain
        from lfd_actions.segment.segmentation import segment_and_classify
        recording = chain([self.stored[0], self.stored[1], self.stored[3]]).demo
        expected = segment_and_classify(self.reference, recording)
        response = self.classify(request(recording, segment=True))
        self.assertTrue(response.success, response.message)
        self.assertEqual([s.label for s in response.segments], [s.label for s in expected])
        self.assertEqual([(s.start_index, s.end_index) for s in response.segments],
                         [(s.start, s.end) for s in expected])
        self.assertEqual(response.label, '|'.join(s.label for s in expected))
        self.assertEqual(response.id, 0)
        self.assertGreaterEqual(len(response.segments), 2)

    def test_confirm_grows_the_dataset_file_and_changes_the_next_answer(self):
        demo = make_demonstration('push', np.random.default_rng(2))
        lines_before = len(read_dataset(self.scratch)) if os.path.exists(self.scratch) else 0
        first = self.classify(request(demo, k=1))
        self.assertTrue(first.success, first.message)
        self.assertEqual(first.label, 'push')
        confirmed = self.confirm('wave', first.id)
        self.assertTrue(confirmed.success, confirmed.message)
        self.assertTrue(confirmed.corrected)
        self.assertEqual((confirmed.guess, confirmed.id), ('push', first.id))
        self.assertEqual(confirmed.dataset_size, first.dataset_size + 1)
        learned = read_dataset(self.scratch).demonstrations
        self.assertEqual(len(learned), lines_before + 1)
        self.assertEqual(learned[-1].label, 'wave')
        np.testing.assert_array_equal(learned[-1].samples[:, 1:], demo.samples[:, 1:])
        second = self.classify(request(demo, k=1))
        self.assertEqual(second.label, 'wave')
        self.assertLess(second.neighbour_distances[0], 1e-6)
        again = self.confirm('wave', first.id)
        self.assertFalse(again.success)
        self.assertIn('already confirmed', again.message)
        self.assertEqual(len(read_dataset(self.scratch)), lines_before + 1)

    def test_empty_dataset_is_answered_and_the_first_confirmation_starts_it(self):
        classify = rospy.ServiceProxy('/empty/classify_action', ClassifyAction)
        confirm = rospy.ServiceProxy('/empty/confirm_action', ConfirmAction)
        demo = make_demonstration('grasp', np.random.default_rng(3))
        first = classify(request(demo))
        self.assertFalse(first.success)
        self.assertIn('dataset is empty', first.message)
        self.assertFalse(os.path.exists(self.empty))
        self.assertTrue(confirm('grasp', first.id).success)
        self.assertEqual(read_dataset(self.empty).demonstrations[0].label, 'grasp')
        second = classify(request(make_demonstration('lift', np.random.default_rng(4))))
        self.assertTrue(second.success, second.message)
        self.assertEqual((second.label, second.k, second.dataset_size), ('grasp', 1, 1))

    def test_unsupervised_node_adds_nothing(self):
        confirm = rospy.ServiceProxy('/unsupervised/confirm_action', ConfirmAction)
        demo = make_demonstration('sweep', np.random.default_rng(5))
        with open(self.default_dataset, 'rb') as handle:
            before = handle.read()
        first = self.unsupervised(request(demo, k=1))
        refused = confirm('wave', first.id)
        self.assertFalse(refused.success)
        self.assertIn('~supervised: false', refused.message)
        with open(self.default_dataset, 'rb') as handle:
            self.assertEqual(handle.read(), before)
        again = self.unsupervised(request(demo, k=1))
        self.assertEqual((again.label, list(again.neighbour_distances), again.dataset_size),
                         (first.label, list(first.neighbour_distances), len(self.stored)))

    def test_topic_fallback_and_result_topic(self):
        results = []
        arrived = threading.Event()

        def on_result(message):
            results.append(message)
            if message.trigger == 'arrival':
                arrived.set()

        rospy.Subscriber('/unsupervised/classify_action/result', ClassificationResult, on_result)
        publisher = rospy.Publisher('/unsupervised/demonstrations', DemonstrationMsg,
                                    queue_size=1, latch=True)
        nothing = self.unsupervised(request())
        self.assertFalse(nothing.success)
        self.assertIn('no demonstration', nothing.message)
        demo = make_demonstration('lift', np.random.default_rng(6))
        publisher.publish(demonstration_to_msg(demo))
        self.assertTrue(arrived.wait(30), 'no ~result for the published demonstration')
        answer = self.unsupervised(request())
        self.assert_answer_is(answer, demo)
        arrival = next(r for r in results if r.trigger == 'arrival')
        self.assertEqual((arrival.label, arrival.samples), (answer.label, len(demo)))
        deadline = rospy.Time.now() + rospy.Duration(10)
        while not any(r.trigger == 'service' and r.id == answer.id for r in results):
            self.assertLess(rospy.Time.now(), deadline, 'no ~result for the service call')
            rospy.sleep(0.05)
        published = next(r for r in results if r.trigger == 'service' and r.id == answer.id)
        self.assertEqual(list(published.neighbour_labels), list(answer.neighbour_labels))

    def test_twenty_parallel_callers_are_all_answered_correctly(self):
        demos = make_dataset(per_label=5, seed=123)
        answers = [None] * len(demos)
        start = threading.Barrier(len(demos))

        def call(index):
            proxy = rospy.ServiceProxy('/unsupervised/classify_action', ClassifyAction)
            start.wait()
            answers[index] = proxy(request(Demonstration(demos[index].samples, '')))

        threads = [threading.Thread(target=call, args=(i,)) for i in range(len(demos))]
        for thread in threads:
            thread.start()
        expected = [self.reference.classify(demo) for demo in demos]  # while the node works
        for thread in threads:
            thread.join(60)
        self.assertEqual(len(demos), 20)
        for demo, answer, truth in zip(demos, answers, expected):
            self.assertIsNotNone(answer)
            self.assert_answer_is(answer, demo, expected=truth)
        self.assertEqual(len({a.id for a in answers}), len(demos))

    def test_via_service_scores_like_the_offline_evaluator(self):
        with tempfile.TemporaryDirectory() as folder:
            test_file = os.path.join(folder, 'test.csv')
            write_dataset(test_file, make_dataset(per_label=1, seed=321))
            for extra in (['--json'], []):
                live = rosrun('--via-service', '--service', '/unsupervised/classify_action',
                              '-t', test_file, *extra)
                self.assertEqual(live.returncode, 0, live.stderr)
                printed = io.StringIO()  # the offline CLI, in this process
                with contextlib.redirect_stdout(printed):
                    self.assertEqual(offline.main(['-d', self.default_dataset, '-t', test_file,
                                                   *extra]), 0)
                if extra:
                    self.assertEqual(json.loads(live.stdout), json.loads(printed.getvalue()))
                else:
                    self.assertIn('Percent correct', live.stdout)
                    self.assertEqual(live.stdout, printed.getvalue())


if __name__ == '__main__':
    rospy.init_node('classify_service_check')
    rostest.rosrun('lfd_actions', 'classify_service', ClassifyServiceTest)
