#!/usr/bin/env python3
"""rostest: SIGKILL to the recorder in the middle of a save leaves a dataset that parses.

Each round starts a recorder on a copy of the default dataset (80
demonstrations, 8.9 MB, so that a save takes a while), records a few
seconds of the simulated arm, calls ``~save`` and kills the recorder with
SIGKILL a little later (0 to 200 ms). The file must then read strictly, hold
the old lines byte for byte and at most the one new demonstration, and a
new recorder must still save to it.
"""
import glob
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger

from lfd_actions.dataset import read_dataset
from lfd_actions.srv import SaveDemonstration

DELAYS = (0.0, 0.01, 0.03, 0.06, 0.2)  # s from calling ~save to SIGKILL


class Recorder:
    """A record_demonstration node of our own, in its own process group."""

    def __init__(self, name, dataset):
        self.name = name
        self.process = subprocess.Popen(
            ['rosrun', 'lfd_actions', 'record_demonstration', f'__name:={name}',
             f'_dataset:={dataset}', '_keyboard:=false'],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        rospy.wait_for_service(f'/{name}/save', 60)
        self.start = rospy.ServiceProxy(f'/{name}/start', Trigger)
        self.save = rospy.ServiceProxy(f'/{name}/save', SaveDemonstration)

    def kill(self):
        os.killpg(self.process.pid, signal.SIGKILL)
        self.process.wait()


class RecordKillTest(unittest.TestCase):
    def setUp(self):
        self.directory = tempfile.mkdtemp(prefix='lfd_record_kill_')
        self.original = rospy.get_param('~dataset')
        with open(self.original, 'rb') as handle:
            self.original_bytes = handle.read()
        self.original_lines = self.original_bytes.count(b'\n')

    def tearDown(self):
        shutil.rmtree(self.directory, ignore_errors=True)

    def check_intact(self, path, allowed):
        dataset = read_dataset(path, strict=True)  # raises on a single bad line
        with open(path, 'rb') as handle:
            content = handle.read()
        self.assertTrue(content.startswith(self.original_bytes), 'the old lines changed')
        self.assertIn(len(dataset) - self.original_lines, allowed)
        return dataset

    def test_sigkill_while_saving_leaves_a_dataset_that_parses(self):
        rospy.wait_for_message('/joint_states', rospy.AnyMsg, 30)
        outcomes = []
        for number, delay in enumerate(DELAYS):
            path = os.path.join(self.directory, f'lab_{number}.csv')
            shutil.copyfile(self.original, path)
            recorder = Recorder(f'victim_{number}', path)
            try:
                self.assertTrue(recorder.start().success)
                time.sleep(2.0)
                saving = threading.Thread(target=self.call_and_ignore, args=(recorder.save,))
                saving.start()
                time.sleep(delay)
            finally:
                recorder.kill()
            saving.join(30)
            dataset = self.check_intact(path, (0, 1))
            saved = len(dataset) > self.original_lines
            if saved:
                self.assertEqual(dataset.demonstrations[-1].label, 'lift')
            outcomes.append((delay, 'saved' if saved else 'not saved',
                             len(glob.glob(os.path.join(self.directory, f'.lab_{number}.csv.*')))))
        rospy.loginfo(f'record_kill: (delay s, outcome, temporary files left) {outcomes}')
        # the last round's file: a new recorder appends to it as to any other
        survivor = Recorder('survivor', path)
        try:
            self.assertTrue(survivor.start().success)
            time.sleep(1.0)
            answer = survivor.save(label='push', bag=False)
            self.assertTrue(answer.success, answer.message)
        finally:
            survivor.kill()
        dataset = self.check_intact(path, (1, 2))
        self.assertEqual(dataset.demonstrations[-1].label, 'push')

    @staticmethod
    def call_and_ignore(save):
        try:
            save(label='lift', bag=False)
        except (rospy.ServiceException, rospy.ROSException):
            pass  # killed before it answered


if __name__ == '__main__':
    rospy.init_node('record_kill_check')
    rostest.rosrun('lfd_actions', 'record_kill_check', RecordKillTest)
