"""Two computers on one machine: network namespaces joined by a veth pair.

The lab runs the arm driver on the robot's computer (with the ROS master)
and the teleop on a laptop. ``TwoHosts`` makes a ``robot`` and an
``operator`` namespace, each with its own address and ``ROS_IP``, runs
processes on either side and cuts the link between them the way a pulled
cable does: the operator's interface goes down, so TCP keeps what is sent
meanwhile and delivers it when the link returns.

Needs root (``ip netns``); ``unavailable()`` says why not where it cannot.
``OneHost`` offers the same methods with both sides on this machine (a
private master, no namespaces, no root) for scenarios that need no link.
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from typing import Dict, List, Optional

ROBOT, OPERATOR = 'robot', 'operator'
MASTER_PORT = 11311


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(['ip', *args], capture_output=True, text=True, check=check)


def unavailable() -> Optional[str]:
    """Why two namespaces cannot be made here, or None when they can."""
    if os.geteuid() != 0:
        return 'needs root for ip netns (network namespaces and a veth pair)'
    probe = f'lfdprobe{os.getpid()}'
    try:
        made = _ip('netns', 'add', probe, check=False)
    except FileNotFoundError:
        return 'needs the ip command (iproute2)'
    if made.returncode != 0:
        return f'ip netns add failed: {made.stderr.strip()}'
    _ip('netns', 'del', probe, check=False)
    return None


class TwoHosts:
    """A robot and an operator host; the ROS master runs on the robot's side."""

    def __init__(self, subnet: int = 0):
        tag = f'{os.getpid() % 10000}'
        self.names = {ROBOT: f'lfdr{tag}', OPERATOR: f'lfdo{tag}'}
        third = 40 + (os.getpid() + subnet) % 200
        self.address = {ROBOT: f'10.77.{third}.1', OPERATOR: f'10.77.{third}.2'}
        self.links = {ROBOT: f'vr{tag}', OPERATOR: f'vo{tag}'}
        self.processes: List[subprocess.Popen] = []
        self._made = False
        try:
            for side in (ROBOT, OPERATOR):
                _ip('netns', 'add', self.names[side])
            self._made = True
            _ip('link', 'add', self.links[ROBOT], 'type', 'veth', 'peer', 'name', self.links[OPERATOR])
            for side in (ROBOT, OPERATOR):
                _ip('link', 'set', self.links[side], 'netns', self.names[side])
                _ip('-n', self.names[side], 'addr', 'add', self.address[side] + '/24', 'dev',
                    self.links[side])
                _ip('-n', self.names[side], 'link', 'set', self.links[side], 'up')
                _ip('-n', self.names[side], 'link', 'set', 'lo', 'up')
        except Exception:
            self.close()
            raise

    @property
    def master_uri(self) -> str:
        return f'http://{self.address[ROBOT]}:{MASTER_PORT}'

    def env(self, side: str, extra: Optional[Dict[str, str]] = None) -> Dict[str, str]:
        env = dict(os.environ, ROS_MASTER_URI=self.master_uri, ROS_IP=self.address[side])
        env.pop('ROS_HOSTNAME', None)
        env.update(extra or {})
        return env

    def start(self, side: str, *command: str, extra_env: Optional[Dict[str, str]] = None,
              **kwargs) -> subprocess.Popen:
        """Start ``command`` on ``side``, in its own process group (stopped by ``close``)."""
        process = subprocess.Popen(['ip', 'netns', 'exec', self.names[side], *command],
                                   env=self.env(side, extra_env), start_new_session=True, **kwargs)
        self.processes.append(process)
        return process

    def run(self, side: str, *command: str, timeout: float = 60.0,
            extra_env: Optional[Dict[str, str]] = None) -> subprocess.CompletedProcess:
        return subprocess.run(['ip', 'netns', 'exec', self.names[side], *command],
                              env=self.env(side, extra_env), capture_output=True, text=True,
                              timeout=timeout)

    def start_master(self, timeout: float = 60.0) -> subprocess.Popen:
        master = self.start(ROBOT, 'roscore', '-p', str(MASTER_PORT),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.run(OPERATOR, 'rostopic', 'list', timeout=timeout).returncode == 0:
                return master
            time.sleep(0.3)
        raise RuntimeError(f'roscore on the robot side did not answer the operator side within '
                           f'{timeout:g} s')

    def cut(self, side: str = OPERATOR) -> float:
        """Pull one side's cable: nothing crosses, and TCP keeps what is sent.

        Returns the wall time (``time.time()``) at which the link is down for
        certain: `ip` has returned. On a busy machine that can be well after
        the call (a subprocess started under load), and what is judged of the
        outage counts from it.
        """
        _ip('-n', self.names[side], 'link', 'set', self.links[side], 'down')
        return time.time()

    def restore(self, side: str = OPERATOR, kbit_per_s: Optional[float] = None) -> None:
        """Plug the cable back in; ``kbit_per_s`` first limits what ``side`` sends (a weak
        wireless link coming back), until ``unshape``."""
        if kbit_per_s:
            tc = ['ip', 'netns', 'exec', self.names[side], 'tc', 'qdisc']
            subprocess.run(tc + ['replace', 'dev', self.links[side], 'root', 'tbf', 'rate',
                                     f'{kbit_per_s:g}kbit', 'burst', '1600', 'latency', '30s'],
                           check=True, capture_output=True)
        _ip('-n', self.names[side], 'link', 'set', self.links[side], 'up')

    def unshape(self, side: str = OPERATOR) -> None:
        subprocess.run(['ip', 'netns', 'exec', self.names[side], 'tc', 'qdisc', 'del', 'dev',
                        self.links[side], 'root'], capture_output=True)

    def close(self) -> None:
        for process in self.processes:
            if process.poll() is None:
                try:
                    os.killpg(process.pid, signal.SIGINT)
                except ProcessLookupError:
                    continue
        deadline = time.monotonic() + 10
        for process in self.processes:
            try:
                process.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                try:
                    os.killpg(process.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                process.wait()
        self.processes = []
        if self._made:
            for side in (ROBOT, OPERATOR):
                # Whatever outlived its launch (roslaunch gives each node a
                # session of its own, so the group's KILL does not reach them).
                for pid in _ip('netns', 'pids', self.names[side], check=False).stdout.split():
                    try:
                        os.kill(int(pid), signal.SIGKILL)
                    except (ProcessLookupError, ValueError):
                        pass
                _ip('netns', 'del', self.names[side], check=False)
            self._made = False

    def __enter__(self) -> 'TwoHosts':
        return self

    def __exit__(self, *_exc) -> None:
        self.close()


class OneHost(TwoHosts):
    """Both sides on this machine, on a private master: ``start``, ``run``, ``start_master``
    and ``close`` as ``TwoHosts``'s, without the link (``cut`` is not possible)."""

    def __init__(self):  # no namespaces to make
        with socket.socket() as probe:
            probe.bind(('localhost', 0))
            self.port = probe.getsockname()[1]
        self.processes = []
        self._made = False

    @property
    def master_uri(self) -> str:
        return f'http://localhost:{self.port}'

    def env(self, side: str, extra: Optional[Dict[str, str]] = None) -> Dict[str, str]:
        env = dict(os.environ, ROS_MASTER_URI=self.master_uri)
        env.update(extra or {})
        return env

    def start(self, side: str, *command: str, extra_env: Optional[Dict[str, str]] = None,
              **kwargs) -> subprocess.Popen:
        process = subprocess.Popen(list(command), env=self.env(side, extra_env),
                                   start_new_session=True, **kwargs)
        self.processes.append(process)
        return process

    def run(self, side: str, *command: str, timeout: float = 60.0,
            extra_env: Optional[Dict[str, str]] = None) -> subprocess.CompletedProcess:
        return subprocess.run(list(command), env=self.env(side, extra_env), capture_output=True,
                              text=True, timeout=timeout)

    def start_master(self, timeout: float = 60.0) -> subprocess.Popen:
        master = self.start(ROBOT, 'roscore', '-p', str(self.port),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + timeout
        while self.run(OPERATOR, 'rostopic', 'list', timeout=timeout).returncode != 0:
            if time.monotonic() > deadline:
                raise RuntimeError(f'roscore did not answer within {timeout:g} s')
            time.sleep(0.3)
        return master

    def cut(self, side: str = OPERATOR) -> None:
        raise RuntimeError('OneHost has no link to cut: use TwoHosts')

    restore = unshape = cut
