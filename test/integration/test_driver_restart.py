"""The arm's driver killed and started again under a running xbox_teleop.

The driver (here the simulator, under the driver's name) dies with SIGKILL,
as when its computer's USB link to the arm fails and someone restarts it;
the teleop keeps running. Once the new driver is up, the stick moves the arm
and D-pad up opens the fingers again, with the same teleop process: its
publisher, action client and service proxy reconnect to the new driver.
"""
import os
import signal
import subprocess
import sys
import time

import numpy as np

from outage import DPAD_Y, HERE, Pad, Probe, _travel, _wait_for, push_stick
from two_hosts import OPERATOR, ROBOT, OneHost

OPEN_BELOW = 1000.0  # counts: open is 100, the simulator starts closed (7200)


def _start_driver(hosts, log):
    return hosts.start(ROBOT, 'rosrun', 'lfd_actions', 'mico_sim', '__name:=mico_arm_driver',
                       '_driver:=jaco', stdout=log, stderr=subprocess.STDOUT)


def _drive_and_open(pad, probe):
    """Push the stick for a second (or until it moves the tool 3 cm, on a busy machine up to a
    minute: the teleop's publisher connects to the new driver late), then D-pad up; the travel
    (m) and the fingers at the end."""
    pushed = push_stick(pad, probe, 0.03, at_least=1.0)
    released = pad.say('neutral')
    time.sleep(0.3)
    pad.press('axis', DPAD_Y)
    opened = time.time()
    _wait_for(lambda: probe.array('fingers')[-1, 1] < OPEN_BELOW, 60.0,
              'the fingers to open after D-pad up')
    fingers = probe.array('fingers')
    return _travel(probe.array('pose'), pushed, released), fingers[fingers[:, 0] > opened]


def test_the_teleop_works_again_with_a_restarted_driver(ros_workspace, tmp_path):
    with OneHost() as hosts:
        hosts.start_master()
        driver = _start_driver(hosts, open(tmp_path / 'driver1.log', 'w'))
        teleop = hosts.start(OPERATOR, 'rosrun', 'lfd_actions', 'xbox_teleop', '_driver:=jaco',
                             stdout=open(tmp_path / 'xbox_teleop.log', 'w'), stderr=subprocess.STDOUT)
        probe = Probe(hosts.start(ROBOT, sys.executable, os.path.join(HERE, 'hosts', 'tool_probe.py'),
                                  'jaco', stdout=subprocess.PIPE, text=True))
        pad = Pad(hosts)
        _wait_for(lambda: len(probe.array('pose')) > 40 and len(probe.array('fingers')), 60.0,
                  'tool poses and fingers from the simulator')
        time.sleep(1.0)   # the teleop's fingers action client finds the server
        travel, _ = _drive_and_open(pad, probe)
        assert travel > 0.02, f'the stick did not move the arm at first (logs in {tmp_path})'

        os.killpg(driver.pid, signal.SIGKILL)
        driver.wait()
        killed = time.time()
        time.sleep(1.0)
        _start_driver(hosts, open(tmp_path / 'driver2.log', 'w'))
        _wait_for(lambda: np.sum(probe.array('fingers')[:, 0] > killed) > 10, 60.0,
                  'finger positions from the restarted simulator')
        assert probe.array('fingers')[-1, 1] > OPEN_BELOW, 'the restarted simulator starts closed'
        time.sleep(1.0)
        travel, fingers = _drive_and_open(pad, probe)
        assert teleop.poll() is None, 'the teleop died with its driver'
        pad.say('quit')
    assert travel > 0.02, f'the stick did not move the restarted arm (logs in {tmp_path})'
    assert fingers[-1, 1] < OPEN_BELOW
