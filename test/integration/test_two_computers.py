"""The lab's two computers: robot.launch on one, operator.launch on the other.

Two network namespaces joined by a veth pair stand for the robot's computer
(the master, ``robot.launch sim:=true``: the simulated arm, the recorder,
the command guard) and the operator's laptop (``operator.launch``: the
teleop sending through the guard, the classifier), each with its own
ROS_IP. Across the link: the pad on the laptop drives the arm; the
demonstration recorded on the robot's side reaches the laptop's classifier
and is classified; its confirmation is stored in the laptop's dataset; and
the link cut with the stick held stops the arm (the guard's timeout sends
the driver one zero).
"""
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

import two_hosts
from outage import HERE, Calls, Pad, Probe, _travel, _wait_for, push_stick
from two_hosts import OPERATOR, ROBOT

REASON = two_hosts.unavailable()
DEFAULT = os.path.join(HERE, '..', '..', 'data', 'default_demonstrations.csv')


def _lines(path):
    with open(path) as handle:
        return handle.read().splitlines()


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
def test_robot_and_operator_launch_files_on_two_computers(ros_workspace, tmp_path):
    from lfd_actions.dataset import read_dataset
    classifier_dataset = tmp_path / 'operator' / 'lab.csv'
    classifier_dataset.parent.mkdir()
    shutil.copy(DEFAULT, classifier_dataset)
    before = _lines(classifier_dataset)
    recorder_dataset = tmp_path / 'robot' / 'demonstrations.csv'
    logs = f'(launch logs in {tmp_path})'
    with two_hosts.TwoHosts() as hosts:
        hosts.start_master()
        hosts.start(ROBOT, 'roslaunch', 'lfd_actions', 'robot.launch', 'sim:=true',
                    f'dataset:={recorder_dataset}', f'operator:={hosts.address[OPERATOR]}',
                    stdout=open(tmp_path / 'robot.log', 'w'), stderr=subprocess.STDOUT)
        hosts.start(OPERATOR, 'roslaunch', 'lfd_actions', 'operator.launch', 'joy:=false',
                    f'dataset:={classifier_dataset}', f'robot:={hosts.address[ROBOT]}',
                    stdout=open(tmp_path / 'operator.log', 'w'), stderr=subprocess.STDOUT)
        probe = Probe(hosts.start(ROBOT, sys.executable, os.path.join(HERE, 'hosts', 'tool_probe.py'),
                                  'jaco', stdout=subprocess.PIPE, text=True))
        pad = Pad(hosts)
        calls = Calls(hosts, OPERATOR)
        _wait_for(lambda: len(probe.array('pose')) > 40, 60.0, 'tool poses from the simulator')
        nothing_yet = calls('classify')
        assert not nothing_yet['success'], (nothing_yet, logs)

        # the pad on the laptop drives the arm, while the robot's recorder records
        assert calls('start')['success'], logs
        pushed = push_stick(pad, probe, 0.06, at_least=2.0)
        released = pad.say('neutral')
        time.sleep(0.5)
        saved = calls('save push')
        assert saved['success'], (saved, logs)
        poses = probe.array('pose')
        assert _travel(poses, pushed, released) > 0.05, (poses[-3:], logs)

        # the demonstration crossed to the laptop's classifier, and its confirmation is stored
        classified = calls('classify')
        assert classified['success'] and classified['label'], (classified, logs)
        confirmed = calls('confirm push')
        assert confirmed['success'], (confirmed, logs)
        assert confirmed['dataset_size'] == len(before) + 1
        after = _lines(classifier_dataset)
        assert after[:-1] == before, 'the stored lines changed'
        stored = read_dataset(str(classifier_dataset), strict=True).demonstrations[-1]
        recorded = read_dataset(str(recorder_dataset), strict=True).demonstrations
        assert len(recorded) == 1 and stored.label == recorded[0].label == 'push'
        assert np.array_equal(stored.samples, recorded[0].samples)

        # the link cut with the stick held: the guard's timeout sends the driver one zero
        held = push_stick(pad, probe, 0.03, at_least=1.0)
        cut = time.time()
        down = hosts.cut()
        time.sleep(3.0)
        pad.say('neutral')
        hosts.restore()
        time.sleep(0.5)
        calls('quit')
        pad.say('quit')
    poses, commands = probe.array('pose'), probe.array('command')
    for side in ('robot', 'operator'):   # each side's lab_check found its names and nodes fine
        assert 'lab_check: all clear' in (tmp_path / f'{side}.log').read_text(), logs
    assert _travel(poses, held, cut) > 0.02, logs
    assert _travel(poses, down + 1.5, down + 3.0) < 0.003, logs
    after_cut = commands[(commands[:, 0] > cut) & (commands[:, 0] < down + 3.0)]
    assert len(after_cut) and not np.any(after_cut[-1, 1:4]), (after_cut[-3:], logs)


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
def test_a_name_only_the_laptop_resolves_is_reported_on_the_robots_side(ros_workspace, tmp_path):
    """The laptop sets ROS_HOSTNAME to a name in its own /etc/hosts only: its topics do not
    reach the robot's computer, whose lab_check names the cause."""
    with two_hosts.TwoHosts() as hosts:
        hosts_file = f'/etc/netns/{hosts.names[OPERATOR]}/hosts'   # ip netns exec's /etc/hosts
        os.makedirs(os.path.dirname(hosts_file))
        try:
            with open(hosts_file, 'w') as handle:
                handle.write(f'127.0.0.1 localhost\n{hosts.address[OPERATOR]} laptop.lab\n')
            hosts.start_master()
            laptop = {'ROS_HOSTNAME': 'laptop.lab'}
            # the laptop's lab_check: a node that calls itself laptop.lab
            laptop_log = open(tmp_path / 'lab_check_operator.log', 'w')
            hosts.start(OPERATOR, 'rosrun', 'lfd_actions', 'lab_check', '__name:=lab_check_operator',
                        f'_peer:={hosts.address[ROBOT]}', '_master_on_peer:=true', extra_env=laptop,
                        stdout=laptop_log, stderr=subprocess.STDOUT)
            _wait_for(lambda: 'all clear' in (tmp_path / 'lab_check_operator.log').read_text(), 60.0,
                      'the laptop\'s lab_check to find its own side fine')
            robot = hosts.run(ROBOT, 'rosrun', 'lfd_actions', 'lab_check', '_period:=0',
                              f'_peer:={hosts.address[OPERATOR]}')
        finally:
            shutil.rmtree(os.path.dirname(hosts_file), ignore_errors=True)
    said = robot.stdout + robot.stderr
    assert ('node /lab_check_operator (http://laptop.lab:' in said
            and 'its computer calls itself laptop.lab, which does not resolve here' in said), said
