#!/usr/bin/env python3
"""rostest: demonstration -> learn_task -> one performed trial, through the commands the docs give.

1. ``roslaunch lfd_actions study.launch ... operator:=scripted record:=DEMOS``: the scripted operator
   does place_in_bowl through the pad; the trial is recorded, with its objects, as one demonstration;
2. ``rosrun lfd_actions learn_task DEMOS --task place_in_bowl -o PROGRAM --json``;
3. ``roslaunch lfd_actions study.launch ... operator:=program program:=PROGRAM spread:=0.06 seed:=11``:
   the robot performs the program on a layout the demonstration did not see.

Then the trials file holds the two rows: both done, the second by the program, each with the
layout its objects stood in (the second's another), and the dataset the demonstration, labelled
with the task, with the block's and the bowl's poses.
"""
import json
import os
import signal
import subprocess
import tempfile
import unittest

import rostest

from lfd_actions.dataset import read_dataset
from lfd_actions.study.trials_file import parse_layout, read_rows

LAUNCH_TIMEOUT = 240.0  # s of the wall clock for one trial's launch


def run(command, timeout):
    """The command's exit status and output; the whole process group ended if it overruns."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               start_new_session=True)
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGINT)
        try:
            output, _ = process.communicate(timeout=20.0)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            output, _ = process.communicate()
        return None, output
    return process.returncode, output


class TaskCheck(unittest.TestCase):
    def test_demonstration_learn_task_and_a_performed_trial(self):
        folder = tempfile.mkdtemp(prefix='lfd_task.')
        trials, demos, program = (os.path.join(folder, name) for name in ('trials.csv', 'demos.csv', 'place.yaml'))
        study = ['roslaunch', 'lfd_actions', 'study.launch', 'task:=place_in_bowl', 'controller:=xbox360',
                 f'trials:={trials}', 'time_limit:=120']
        status, output = run(study + ['participant:=S1', 'operator:=scripted', f'record:={demos}', 'seed:=3'],
                             LAUNCH_TIMEOUT)
        self.assertTrue(os.path.exists(demos), output[-3000:])
        recorded = read_dataset(demos).demonstrations
        self.assertEqual([d.label for d in recorded], ['place_in_bowl'])
        self.assertEqual(sorted(recorded[0].objects), ['block_1', 'bowl'])

        status, output = run(['rosrun', 'lfd_actions', 'learn_task', demos, '--task', 'place_in_bowl', '-o', program,
                              '--json'], 120.0)
        self.assertEqual(status, 0, output)
        learned = json.loads(output.strip().splitlines()[-1])
        self.assertEqual(learned['task'], 'place_in_bowl')
        frames = {step['frame'] for step in learned['steps']}
        self.assertTrue({'block_1', 'bowl'} <= frames, learned['steps'])
        self.assertEqual([s['fingers'] for s in learned['steps'] if s['fingers'] != 'none'], ['close', 'open'])

        status, output = run(study + ['participant:=R1', 'operator:=program', f'program:={program}',
                                      'spread:=0.06', 'seed:=11'], LAUNCH_TIMEOUT)
        rows, problems = read_rows(trials)
        self.assertEqual(problems, [])
        self.assertEqual([(r.participant, r.extras['operator'], r.success) for r in rows],
                         [('S1', 'scripted', True), ('R1', 'program', True)], output[-3000:])
        demonstrated, performed = (parse_layout(r.extras['layout']) for r in rows)
        self.assertEqual(sorted(demonstrated), ['block_1', 'bowl'])
        self.assertEqual(sorted(performed), ['block_1', 'bowl'])
        moved = max(abs(a - b) for name in performed for a, b in zip(performed[name], demonstrated[name]))
        self.assertGreater(moved, 0.01)  # another layout
        self.assertLess(rows[1].seconds, 120.0)


if __name__ == '__main__':
    rostest.rosrun('lfd_actions', 'task_check', TaskCheck)
