#!/usr/bin/env python3
"""rostest: the service agrees exactly with the offline evaluator on the real data.

Dataset test_set_1 + demo_set (the node's, see classify_service_real.test);
each demonstration of test_set_3 goes to the service as a Demonstration
message. Skips, saying why, when the real demonstrations are absent.
"""
import os
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest

from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.evaluation import evaluate
from lfd_actions.cli.common import load
from lfd_actions.dataset import Demonstration
from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest


class RealDataServiceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        real = rospy.get_param('~real')
        files = [os.path.join(real, name) for name in ('test_set_1.csv', 'demo_set.csv')]
        test_file = os.path.join(real, 'test_set_3.csv')
        if not all(os.path.isfile(path) for path in files + [test_file]):
            reason = (f'the real demonstrations are not here ({real}); they live beside the '
                      'project in ../shared/data/real or where LFD_REAL_DATA points')
            print(f'classify_service_real: skipped: {reason}', file=sys.stderr)
            rospy.logwarn(f'classify_service_real: skipped: {reason}')
            raise unittest.SkipTest(reason)
        rospy.wait_for_service('/classify_action', timeout=90)
        training = [d for d in load(files, False, 'dataset') if d.label]
        cls.tests = [d for d in load([test_file], False, 'test file') if d.label]
        # The node answers (in its own process) while this one computes what the
        # offline CLI computes with its defaults (k automatic, 3 here; DTW; travel
        # features; mirror auto).
        cls.responses = []
        caller = threading.Thread(target=cls.call_service)
        caller.start()
        cls.expected = evaluate(KNeighborsDTW().fit(training), cls.tests)
        caller.join(300)

    @classmethod
    def call_service(cls):
        proxy = rospy.ServiceProxy('/classify_action', ClassifyAction, persistent=True)
        for demo in cls.tests:
            message = demonstration_to_msg(Demonstration(demo.samples, '', demo.source))
            cls.responses.append(proxy(ClassifyActionRequest(demonstration=message)))
        proxy.close()

    def test_each_answer_is_the_offline_evaluators(self):
        self.assertEqual(len(self.tests), 50)
        self.assertEqual(len(self.responses), len(self.tests))
        for outcome, response in zip(self.expected.outcomes, self.responses):
            source, expected = outcome.demo.source, outcome.result
            self.assertTrue(response.success, f'{source}: {response.message}')
            self.assertEqual(response.label, expected.label, source)
            self.assertEqual(response.confidence, expected.confidence, source)
            self.assertEqual(list(response.neighbour_labels),
                             [n.label for n in expected.neighbours], source)
            self.assertEqual(list(response.neighbour_sources),
                             [n.source for n in expected.neighbours], source)
            np.testing.assert_allclose(response.neighbour_distances,
                                       [n.distance for n in expected.neighbours], rtol=1e-12,
                                       err_msg=source)


if __name__ == '__main__':
    rospy.init_node('classify_service_real_check')
    rostest.rosrun('lfd_actions', 'classify_service_real', RealDataServiceTest)
