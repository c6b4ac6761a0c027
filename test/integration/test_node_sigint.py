"""Ctrl-C ends the simulated arm while it publishes and its listeners go away.

As ``roslaunch`` stops a launch: SIGINT to every node at once, so the
simulator's subscribers drop their connections while it handles its own
SIGINT. With the simulation loop on the main thread, rospy's shutdown (run by
the signal handler on that thread) could wait forever for a lock the
interrupted ``publish`` held; twice in a busy ``make test`` a simulator
outlived its launch. The loop runs beside ``rospy.spin()``
(``lfd_actions.nodes.main_thread``). The race is narrow (24 rounds with the
loop on the main thread passed), so this mostly guards that way: each round
must end with status 0 within the bound, also when the shutdown closes a
topic under a publish.
"""
import random
import signal
import subprocess
import time

import pytest

from rosmaster import PrivateMaster

ROUNDS = 3
EXIT_WITHIN = 20.0  # s: rospy's shutdown takes well under a second; a deadlock never ends


def _listeners(env):
    """Two subscribers on the simulator's busiest topics, until killed."""
    return [subprocess.Popen(['rostopic', 'echo', topic], env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
            for topic in ('/mico_arm_driver/out/joint_state', '/mico_arm_driver/out/tool_position')]


def test_sigint_ends_the_simulator_while_it_publishes(ros_workspace, tmp_path):
    master = PrivateMaster()
    try:
        for round_number in range(ROUNDS):
            log = open(tmp_path / f'sim{round_number}.log', 'w')
            sim = subprocess.Popen(['rosrun', 'lfd_actions', 'mico_sim', '__name:=mico_arm_driver'],
                                   env=master.env, stdout=log, stderr=subprocess.STDOUT,
                                   start_new_session=True)
            listeners = _listeners(master.env)
            try:
                ready = subprocess.run(['rostopic', 'echo', '-n', '1', '/mico_arm_driver/out/tool_position'],
                                       env=master.env, capture_output=True, timeout=300)
                assert ready.returncode == 0, f'no tool pose from the simulator (log {log.name})'
                time.sleep(random.uniform(0.0, 0.5))
                for process in listeners + [sim]:  # as roslaunch does: all at once
                    process.send_signal(signal.SIGINT)
                try:
                    status = sim.wait(EXIT_WITHIN)
                except subprocess.TimeoutExpired:
                    pytest.fail(f'the simulator did not end within {EXIT_WITHIN:.0f} s of SIGINT '
                                f'(round {round_number + 1}; log {log.name})')
                assert status == 0, f'the simulator exited {status} on SIGINT (log {log.name})'
            finally:
                for process in listeners + [sim]:
                    if process.poll() is None:
                        process.kill()
                    process.wait()
                log.close()
    finally:
        master.stop()
