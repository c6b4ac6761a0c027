"""The lab's network outage, played on two hosts (``two_hosts.TwoHosts``).

The robot side runs the master, ``mico_sim`` and (unless told not to)
``command_guard``; the operator side runs ``xbox_teleop`` and a pad
(``hosts/pad_player.py``). The sequence is the one of the safety issue: the
left stick held for about 7 s, the operator's link cut at 5 s (later on a
busy machine, once the stick has moved the tool 0.1 m), the stick
released during the outage (then D-pad up and Guide pressed, which ask for
the fingers to open and the arm to go home), the link back 3.5 s after the
cut, at first as a weak wireless link does (``slow_kbit``), so that what
TCP kept trickles in. Then, with nobody touching the pad, the tool is
watched; then a fresh stick push and a fresh D-pad up.

``run_outage`` returns what was measured; ``hosts/tool_probe.py`` reports
from the robot's side with the machine's clock, which both sides share.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from typing import Dict, List, Optional, Sequence

import numpy as np

from two_hosts import OPERATOR, ROBOT, TwoHosts

HERE = os.path.dirname(os.path.abspath(__file__))
NODE = {'jaco': 'mico_arm_driver', 'kinova': 'm1n6s200_driver'}
STICK_AXIS, STICK = 0, 0.35       # left stick left (+y), a third deflected: about 0.1 m/s
DPAD_Y, GUIDE = 7, 8
HOLD, CUT_AFTER, OUTAGE, WATCH = 7.0, 5.0, 3.5, 3.0   # s
MOVED = 0.003                     # m: the fresh push has moved the tool beyond "still"
TRAVEL_BEFORE_CUT = 0.1           # m: the stick has moved the tool this far before the cut (0.5 m idle)
FRESH_TRAVEL = 0.025              # m: the fresh push is held until it has moved the tool this far
# A busy machine is slow, never wrong (make test runs ten jobs on two cores):
# the chain pad, teleop, guard, driver connects late, and the guard refuses
# commands that arrive late, so a push is held until the tool has moved, up to
# PATIENCE; what must not move is judged over fixed times.
PATIENCE = 60.0                   # s


class Probe:
    """Lines of tool_probe.py, kept by kind: pose, command (with its send stamp), fingers."""

    WIDTH = {'pose': 4, 'command': 5, 'fingers': 4}

    def __init__(self, process: subprocess.Popen):
        self.lock = threading.Lock()
        self.rows: Dict[str, List[List[float]]] = {'pose': [], 'command': [], 'fingers': []}
        threading.Thread(target=self._read, args=(process,), daemon=True).start()

    def _read(self, process) -> None:
        for line in process.stdout:
            words = line.split()
            if words and words[0] in self.rows and len(words) == 1 + self.WIDTH[words[0]]:
                with self.lock:
                    self.rows[words[0]].append([float(w) for w in words[1:]])

    def array(self, kind: str) -> np.ndarray:
        with self.lock:
            return np.array(self.rows[kind]).reshape(-1, self.WIDTH[kind])


class Pad:
    """The operator's pad on the operator's side."""

    def __init__(self, hosts: TwoHosts):
        self.process = hosts.start(OPERATOR, sys.executable, os.path.join(HERE, 'hosts', 'pad_player.py'),
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        line = self.process.stdout.readline().strip()
        if line != 'ready':
            raise RuntimeError(f'pad_player did not start (said {line!r})')

    def say(self, command: str) -> float:
        self.process.stdin.write(command + '\n')
        self.process.stdin.flush()
        if self.process.stdout.readline().strip() != 'ok':
            raise RuntimeError(f'pad_player did not take {command!r} (exit status '
                               f'{self.process.poll()})')
        return time.time()

    def press(self, what: str, index: int, value: float = 1.0, seconds: float = 0.2) -> float:
        pressed = self.say(f'{what} {index} {value}')
        time.sleep(seconds)
        self.say(f'{what} {index} 0')
        return pressed


class Calls:
    """hosts/lab_calls.py on one side: the recorder's and classifier's services."""

    def __init__(self, hosts, side):
        self.process = hosts.start(side, sys.executable, os.path.join(HERE, 'hosts', 'lab_calls.py'),
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        line = self.process.stdout.readline().strip()
        if line != 'ready':
            raise RuntimeError(f'lab_calls did not start (said {line!r})')

    def __call__(self, request):
        self.process.stdin.write(request + '\n')
        self.process.stdin.flush()
        line = self.process.stdout.readline()
        if not line:
            raise RuntimeError(f'lab_calls ended on {request!r} (exit status {self.process.poll()})')
        return json.loads(line)


def _wait_for(predicate, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise RuntimeError(f'timed out after {timeout:g} s waiting for {what}')
        time.sleep(0.05)


def _wait_until(predicate, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


def moved(probe: 'Probe', since: float, distance: float) -> bool:
    """Whether the tool has come ``distance`` (m) from where it was at ``since``."""
    poses = probe.array('pose')
    return np.count_nonzero(poses[:, 0] >= since) > 1 and _travel(poses, since, np.inf) >= distance


def push_stick(pad: 'Pad', probe: 'Probe', travel: float, at_least: float = 0.0,
               patience: float = PATIENCE) -> float:
    """Push the stick and hold it until the tool has moved ``travel`` (m) and ``at_least`` s
    have passed (or ``patience`` s); the time of the push. The caller releases it."""
    pushed = pad.say(f'axis {STICK_AXIS} {STICK}')
    _wait_until(lambda: time.time() >= pushed + at_least and moved(probe, pushed, travel), patience)
    return pushed


def _travel(poses: np.ndarray, start: float, end: float) -> float:
    """Largest distance (m) of the tool from where it was at ``start``, over [start, end]."""
    window = poses[(poses[:, 0] >= start) & (poses[:, 0] <= end)]
    if len(window) < 2:
        raise RuntimeError(f'too few tool poses between {start:.2f} and {end:.2f}')
    return float(np.max(np.linalg.norm(window[:, 1:] - window[0, 1:], axis=1)))


def _at(rows: np.ndarray, when: float) -> np.ndarray:
    index = min(int(np.searchsorted(rows[:, 0], when)), len(rows) - 1)
    return rows[index, 1:]


def run_cut(hosts: TwoHosts, driver: str, logs: str, watch: float = 4.0) -> Dict[str, float]:
    """The stick held and the link cut, with no guard: the driver's own timeout must stop the arm.

    The arm must be still over the last ``watch - 2`` s of the outage: the
    driver's timeout (0.25 s) is in simulated time, which on a busy machine runs
    at a fraction of the wall clock's.
    """
    hosts.start_master()
    hosts.start(ROBOT, 'rosrun', 'lfd_actions', 'mico_sim', f'__name:={NODE[driver]}',
                f'_driver:={driver}', stdout=open(os.path.join(logs, 'mico_sim.log'), 'w'),
                stderr=subprocess.STDOUT)
    probe = Probe(hosts.start(ROBOT, sys.executable, os.path.join(HERE, 'hosts', 'tool_probe.py'),
                              driver, stdout=subprocess.PIPE, text=True))
    hosts.start(OPERATOR, 'rosrun', 'lfd_actions', 'xbox_teleop', f'_driver:={driver}',
                stdout=open(os.path.join(logs, 'xbox_teleop.log'), 'w'), stderr=subprocess.STDOUT)
    pad = Pad(hosts)
    _wait_for(lambda: len(probe.array('pose')) > 40, 60.0, 'tool poses from the simulator')
    pushed = push_stick(pad, probe, 0.06, at_least=1.5)
    cut = time.time()
    down = hosts.cut()  # the link is down once `ip` returns (on a busy machine, well after `cut`)
    time.sleep(watch)
    restored = time.time()
    hosts.restore()   # the nodes unregister from the master as they end
    pad.say('quit')
    poses, commands = probe.array('pose'), probe.array('command')
    # What TCP held back during the outage arrives once the link is back (what
    # command_guard is for, run_outage): only the outage itself counts here, and
    # by the commands' own stamps (jaco's TwistStamped): on a busy machine one
    # sent just before the cut was read here more than 0.1 s after it.
    during = (commands[:, 4] > down) & (commands[:, 0] < restored)
    before = commands[commands[:, 0] < cut]
    return {'travel_before_cut': _travel(poses, pushed, cut),
            'travel_during_outage': _travel(poses, down + 2.0, down + watch),
            'commands_after_cut': int(np.sum(during)),
            # the stamps are the send times (else the count above proves nothing)
            'delivery_median': float(np.median(before[:, 0] - before[:, 4])) if len(before) else float('nan')}


def run_outage(hosts: TwoHosts, driver: str, guard: bool = True,
               guard_args: Sequence[str] = (), slow_kbit: Optional[float] = 48.0,
               logs: Optional[str] = None) -> Dict[str, float]:
    """Play the outage; figures in metres, seconds and finger counts."""
    def log(name):
        return open(os.path.join(logs, name), 'w') if logs else subprocess.DEVNULL

    hosts.start_master()
    node = NODE[driver]
    hosts.start(ROBOT, 'rosrun', 'lfd_actions', 'mico_sim', f'__name:={node}', f'_driver:={driver}',
                stdout=log('mico_sim.log'), stderr=subprocess.STDOUT)
    teleop_args = [f'_driver:={driver}']
    if guard:
        hosts.start(ROBOT, 'rosrun', 'lfd_actions', 'command_guard', f'_driver:={driver}',
                    *guard_args, stdout=log('command_guard.log'), stderr=subprocess.STDOUT)
        teleop_args.append('_guard:=command_guard')
    probe = Probe(hosts.start(ROBOT, sys.executable, os.path.join(HERE, 'hosts', 'tool_probe.py'),
                              driver, stdout=subprocess.PIPE, text=True))
    hosts.start(OPERATOR, 'rosrun', 'lfd_actions', 'xbox_teleop', *teleop_args,
                stdout=log('xbox_teleop.log'), stderr=subprocess.STDOUT)
    pad = Pad(hosts)
    _wait_for(lambda: len(probe.array('pose')) > 40 and len(probe.array('fingers')) > 0, 60.0,
              'tool poses and finger positions from the simulator')
    time.sleep(1.0)   # the teleop's fingers action client and home lookup settle
    pushed = push_stick(pad, probe, TRAVEL_BEFORE_CUT, at_least=CUT_AFTER)
    cut = time.time()
    down = hosts.cut()
    time.sleep(HOLD - CUT_AFTER)
    pad.say('neutral')
    time.sleep(0.2)
    pad.press('axis', DPAD_Y)          # open the fingers fully
    time.sleep(0.2)
    pad.press('button', GUIDE)         # home
    time.sleep(max(0.0, cut + OUTAGE - time.time()))
    restored = time.time()
    hosts.restore(kbit_per_s=slow_kbit)
    time.sleep(WATCH)
    hosts.unshape()
    time.sleep(0.5)
    quiet_end = time.time()
    fresh = push_stick(pad, probe, FRESH_TRAVEL, at_least=1.0)
    released = pad.say('neutral')
    time.sleep(0.3)
    fingers_at_cut = float(_at(probe.array('fingers'), cut)[0])
    pad.press('axis', DPAD_Y)
    _wait_until(lambda: abs(probe.array('fingers')[-1, 1] - fingers_at_cut) > 3000, 20.0)
    time.sleep(0.5)
    pad.say('quit')

    poses, commands, fingers = (probe.array(kind) for kind in ('pose', 'command', 'fingers'))
    after = poses[poses[:, 0] >= fresh]
    moved = np.linalg.norm(after[:, 1:] - after[0, 1:], axis=1) >= MOVED
    late = commands[(commands[:, 0] >= restored) & (commands[:, 0] < quiet_end)]
    return {
        'travel_before_cut': float(np.linalg.norm(_at(poses, cut) - _at(poses, pushed))),
        # the stick still held, the link down: the guard's (or the driver's) timeout stopped it
        'travel_during_outage': _travel(poses, down + 1.0, restored),
        'travel_after_restore': _travel(poses, restored, quiet_end),
        'late_moving_commands': int(np.sum(np.any(late[:, 1:4] != 0.0, axis=1))),
        'fingers_at_cut': fingers_at_cut,
        'fingers_before_fresh': float(_at(fingers, fresh)[0]),
        'fingers_at_end': float(fingers[-1, 1]),
        'fresh_delay': float(after[np.argmax(moved), 0] - fresh) if moved.any() else float('inf'),
        'fresh_travel': _travel(poses, fresh, released),
    }
