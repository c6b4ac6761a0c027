#!/usr/bin/env python3
"""rostest: the service agrees exactly with the offline evaluator on the real data.

Dataset test_set_1 + demo_set (the node's, see classify_service_real.test);
each demonstration of test_set_3 goes to the service as a Demonstration
message. Skips, saying why, when the real demonstrations are absent.
"""
import json
import os
import subprocess
import sys
import unittest

import numpy as np
import rospy
import rostest

from lfd_actions import offline
from lfd_actions.classifier import KNeighborsDTW
from lfd_actions.dataset import Demonstration
from lfd_actions.evaluation import evaluate
from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest


class RealDataServiceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        real = rospy.get_param('~real')
        cls.files = [os.path.join(real, name) for name in ('test_set_1.csv', 'demo_set.csv')]
        cls.test_file = os.path.join(real, 'test_set_3.csv')
        if not all(os.path.isfile(path) for path in cls.files + [cls.test_file]):
            reason = (f'the real demonstrations are not here ({real}); they live beside the '
                      'project in ../shared/data/real or where LFD_REAL_DATA points')
            print(f'classify_service_real: skipped: {reason}', file=sys.stderr)
            rospy.logwarn(f'classify_service_real: skipped: {reason}')
            raise unittest.SkipTest(reason)
        rospy.wait_for_service('/classify_action', timeout=90)
        # What the offline CLI computes with its defaults (k = 3, DTW, relative features).
        training = [d for d in offline.load(cls.files, False, 'dataset') if d.label]
        tests = [d for d in offline.load([cls.test_file], False, 'test file') if d.label]
        cls.expected = evaluate(KNeighborsDTW(k=3).fit(training), tests)

    def test_each_answer_is_the_offline_evaluators(self):
        proxy = rospy.ServiceProxy('/classify_action', ClassifyAction, persistent=True)
        self.assertEqual(len(self.expected.outcomes), 50)
        for outcome in self.expected.outcomes:
            demo = Demonstration(outcome.demo.samples, '', outcome.demo.source)
            response = proxy(ClassifyActionRequest(demonstration=demonstration_to_msg(demo)))
            self.assertTrue(response.success, f'{demo.source}: {response.message}')
            expected = outcome.result
            self.assertEqual(response.label, expected.label, demo.source)
            self.assertEqual(response.confidence, expected.confidence, demo.source)
            self.assertEqual(list(response.neighbour_labels),
                             [n.label for n in expected.neighbours], demo.source)
            self.assertEqual(list(response.neighbour_sources),
                             [n.source for n in expected.neighbours], demo.source)
            np.testing.assert_allclose(response.neighbour_distances,
                                       [n.distance for n in expected.neighbours], rtol=1e-12,
                                       err_msg=demo.source)
        proxy.close()

    def test_via_service_report_is_the_offline_report(self):
        live = subprocess.run(['rosrun', 'lfd_actions', 'classify_action', '--via-service',
                               '-t', self.test_file, '--json'],
                              capture_output=True, text=True, timeout=120)
        self.assertEqual(live.returncode, 0, live.stderr)
        self.assertEqual(json.loads(live.stdout),
                         json.loads(json.dumps(self.expected.as_json(), sort_keys=True)))


if __name__ == '__main__':
    rospy.init_node('classify_service_real_check')
    rostest.rosrun('lfd_actions', 'classify_service_real', RealDataServiceTest)
