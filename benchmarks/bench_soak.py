#!/usr/bin/env python3
"""Soak: the robot's computer for a simulated hour, on simulated time, faster than real time.

A private roscore; ``robot.launch sim:=true publish_clock:=true`` (the
simulated arm, the recorder, the command guard); ``classifier.launch`` (the
embedded default dataset); the scripted demonstrator performing without a
pause. This script records every demonstration with the recorder (stopping
and saving it, under the demonstrator's label, as each one ends, and
starting the next at once), and runs four clients calling
``/classify_action`` ten times a simulated second (empty requests: the
latest recorded demonstration), and live recognition at 10 Hz
(``recognize_live`` on the embedded dataset, ``LIVE`` below).

It reports: no node dies (every process still running, every node still
registered); the resident memory of each node at five simulated minutes and
at the end (growth under 10% wanted); the service's latency p50/p99 (wall
time, request to response) and the clients' achieved rate; the recorder's
drops (from each stop's account) and the saves' durations.

Usage: ./env.sh python benchmarks/bench_soak.py [--sim-minutes 60] [--real-time-factor 3]
       [--output PATH]        (make bench runs it with its defaults: it takes a while)
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from typing import Dict, List

import numpy as np

from bench_service import free_port, start, stop  # a private roscore's plumbing, shared
from figures import write_figures

NODES = ['/mico_arm_driver', '/record_demonstration', '/command_guard', '/classify_action',
         '/demonstrator', '/robot_state_publisher', '/rosout']
# Live recognition at 10 Hz (an empty list leaves it out, and the figures say so).
LIVE: List[str] = ['rosrun', 'lfd_actions', 'recognize_live', '_rate:=10']
LIVE_NODE = '/recognize_live'
DROPS = re.compile(r'unpaired: (\d+) joint states, (\d+) tool poses|(\d+) pairs not newer|'
                   r'(\d+) refused \(')


def resident_kb(pid: int) -> int:
    with open(f'/proc/{pid}/status') as status:
        for line in status:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    return 0


def node_pids(names) -> Dict[str, int]:
    """Each registered node's process id (asked of the node itself)."""
    import rosnode
    from xmlrpc.client import ServerProxy
    pids = {}
    for name in names:
        try:
            uri = rosnode.get_api_uri(rosnode.rosgraph.Master('/soak'), name)
            if uri:
                pids[name] = ServerProxy(uri).getPid('/soak')[2]
        except (OSError, rosnode.ROSNodeIOException):
            pass
    return pids


def count_drops(message: str) -> int:
    return sum(int(n) for match in DROPS.finditer(message) for n in match.groups() if n)


class Clients:
    """``count`` threads, each calling /classify_action at ``rate`` Hz of simulated time."""

    def __init__(self, count: int, rate: float):
        import rospy
        from lfd_actions.srv import ClassifyAction
        self.rospy, self.kind, self.rate = rospy, ClassifyAction, rate
        self.latencies: List[float] = []
        self.refused: Dict[str, int] = {}
        self.calls = 0
        self.lock = threading.Lock()
        self.done = threading.Event()
        self.threads = [threading.Thread(target=self._run, daemon=True) for _ in range(count)]

    def start(self):
        for thread in self.threads:
            thread.start()

    def _run(self):
        proxy = self.rospy.ServiceProxy('/classify_action', self.kind, persistent=True)
        pace = self.rospy.Rate(self.rate)
        while not self.done.is_set():
            began = time.perf_counter()
            try:
                response = proxy()
                reason = '' if response.success else response.message.split(':')[0]
            except self.rospy.ServiceException as error:
                reason = f'call failed: {error}'
                proxy = self.rospy.ServiceProxy('/classify_action', self.kind, persistent=True)
            with self.lock:
                self.calls += 1
                if reason:
                    self.refused[reason] = self.refused.get(reason, 0) + 1
                else:
                    self.latencies.append(time.perf_counter() - began)
            try:
                pace.sleep()
            except self.rospy.ROSInterruptException:
                return


class Recorder:
    """Stops and saves the recorder's demonstration as each of the demonstrator's ends, and
    starts the next one at once (a thread of its own, so that it looks often)."""

    def __init__(self, performed: str):
        import rospy
        from std_srvs.srv import Trigger

        from lfd_actions.srv import SaveDemonstration
        self.performed = performed
        self.start = rospy.ServiceProxy('/record_demonstration/start', Trigger)
        self.stop = rospy.ServiceProxy('/record_demonstration/stop', Trigger)
        self.save = rospy.ServiceProxy('/record_demonstration/save', SaveDemonstration)
        self.rospy = rospy
        self.labels: List[str] = []
        self.arrivals: List[tuple] = []   # (simulated s, labels found in one look)
        self.saves, self.drops, self.seconds = 0, 0, []
        self.failed: List[str] = []
        self.drop_examples: List[str] = []
        self.missed = 0   # demonstrations that ended in one look: recorded as one
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        offset = 0
        if not self.start().success:
            raise RuntimeError('the recorder did not start')
        while not self.done.wait(0.02):
            if os.path.exists(self.performed) and os.path.getsize(self.performed) == offset:
                continue
            labels, offset = new_labels(self.performed, offset)
            if not labels:
                continue
            self.labels += labels
            self.arrivals.append((self.rospy.get_time(), labels))
            self.missed += len(labels) - 1
            stopped = self.stop()
            dropped = count_drops(stopped.message)
            self.drops += dropped
            if dropped and len(self.drop_examples) < 5:
                self.drop_examples.append(stopped.message)
            began = time.perf_counter()
            answer = self.save(label=labels[-1])
            self.seconds.append(time.perf_counter() - began)
            if answer.success:
                self.saves += 1
            else:
                self.failed.append(answer.message)
            self.start()


def new_labels(path: str, offset: int):
    """Labels of the lines appended to ``path`` since ``offset`` (bytes), and the new offset."""
    if not os.path.exists(path):
        return [], offset
    with open(path, 'rb') as handle:
        handle.seek(offset)
        text = handle.read()
    end = text.rfind(b'\n') + 1
    lines = text[:end].decode().splitlines()
    return [line.rsplit(',', 1)[-1] for line in lines if line], offset + end


def soak(arguments, folder, log, processes) -> dict:
    import rospy
    recorded, performed = os.path.join(folder, 'recorded.csv'), os.path.join(folder, 'performed.csv')
    processes['robot.launch'] = start(['roslaunch', 'lfd_actions', 'robot.launch', 'sim:=true',
                                       'publish_clock:=true', 'guard:=true', f'dataset:={recorded}',
                                       f'real_time_factor:={arguments.real_time_factor}'], log)
    for name in ('/record_demonstration/start', '/mico_arm_driver/in/home_arm'):
        rospy.wait_for_service(name, 120)
    rospy.init_node('soak', disable_signals=True)   # after robot.launch set /use_sim_time
    processes['classifier.launch'] = start(['roslaunch', 'lfd_actions', 'classifier.launch'], log)
    nodes = list(NODES)
    if LIVE:
        processes['live'] = start(LIVE, log)
        nodes.append(LIVE_NODE)
    rospy.wait_for_service('/classify_action', 300)
    recorder = Recorder(performed)
    clients = Clients(arguments.clients, arguments.rate)
    recorder.thread.start()   # recording before the demonstrator's first demonstration begins
    clients.start()
    processes['demonstrator'] = start(
        ['rosrun', 'lfd_actions', 'demonstrate', '__name:=demonstrator', f'_output:={performed}',
         '_overwrite:=true', '_count:=1000', '_seed:=19'], log)

    began_sim, began_wall = rospy.get_time(), time.monotonic()
    end_sim = began_sim + 60 * arguments.sim_minutes
    warm_sim = began_sim + 60 * arguments.warm_minutes
    memory: Dict[str, List[tuple]] = {}
    next_sample = began_sim
    pids: Dict[str, int] = {}
    while rospy.get_time() < end_sim:
        time.sleep(0.2)
        now = rospy.get_time()
        if now >= next_sample:
            missing = [n for n in nodes if n not in pids]
            if missing:
                pids.update(node_pids(missing))
            for name, pid in pids.items():
                try:
                    memory.setdefault(name, []).append((now - began_sim, resident_kb(pid)))
                except OSError:
                    pass   # died: the check below says so
            next_sample = now + arguments.sample_every
        dead = [name for name, process in processes.items() if process.poll() is not None]
        if dead:
            break
    clients.done.set()
    recorder.done.set()
    wall = time.monotonic() - began_wall
    simulated = rospy.get_time() - began_sim
    registered = set(node_pids(nodes))
    for thread in clients.threads + [recorder.thread]:
        thread.join(5)

    def rss(name):
        series = memory.get(name, [])
        warm = next((kb for t, kb in series if t >= warm_sim - began_sim), None)
        return {'at_warm_kb': warm, 'end_kb': series[-1][1] if series else None,
                'max_kb': max(kb for _t, kb in series) if series else None,
                'growth_after_warm': (series[-1][1] - warm) / warm if warm else None}

    latencies = 1000 * np.array(clients.latencies) if clients.latencies else np.zeros(1)
    return {
        'simulated_s': simulated, 'wall_s': wall, 'speed': simulated / wall,
        'real_time_factor_asked': arguments.real_time_factor,
        'processes_ended': [name for name, p in processes.items() if p.poll() is not None],
        'nodes_unregistered': sorted(set(nodes) - registered),
        'live_recognition': bool(LIVE),
        'memory': {name: rss(name) for name in nodes},
        'memory_series_kb': {name: [(round(t), kb) for t, kb in series]
                             for name, series in memory.items()},
        'demonstrations_performed': len(recorder.labels), 'saved': recorder.saves,
        'recorded_as_one': recorder.missed, 'arrivals': recorder.arrivals,
        'failed_saves': recorder.failed[:5], 'recorder_drops': recorder.drops,
        'drop_examples': recorder.drop_examples,
        'save_s_first_last': [recorder.seconds[0], recorder.seconds[-1]] if recorder.seconds
        else None,
        'recorded_file_mb': os.path.getsize(recorded) / 1e6 if os.path.exists(recorded) else 0.0,
        'calls': clients.calls, 'answered': len(clients.latencies), 'refused': clients.refused,
        'calls_per_client_per_sim_s': clients.calls / arguments.clients / simulated,
        'latency_ms': {'p50': float(np.percentile(latencies, 50)),
                       'p99': float(np.percentile(latencies, 99)),
                       'max': float(latencies.max())},
    }


def report(figures: dict, arguments) -> None:
    print(f'{figures["simulated_s"] / 60:.1f} simulated min in {figures["wall_s"] / 60:.1f} wall min '
          f'({figures["speed"]:.2f}x real time, asked {arguments.real_time_factor:g}x)')
    ended = figures['processes_ended'] + figures['nodes_unregistered']
    print('no node died' if not ended else f'ENDED: {", ".join(ended)}')
    print(f'{"node":24s} {"RSS at warm":>12s} {"at end":>10s} {"max":>10s} {"growth":>8s}')
    for name, row in figures['memory'].items():
        if row['at_warm_kb'] is None:
            print(f'{name:24s} {"(not sampled)":>12s}')
            continue
        print(f'{name:24s} {row["at_warm_kb"] / 1024:9.1f} MB {row["end_kb"] / 1024:7.1f} MB '
              f'{row["max_kb"] / 1024:7.1f} MB {100 * row["growth_after_warm"]:+7.1f}%')
    latency = figures['latency_ms']
    print(f'/classify_action: {figures["answered"]} answered of {figures["calls"]} calls, '
          f'p50 {latency["p50"]:.1f} ms, p99 {latency["p99"]:.1f} ms, max {latency["max"]:.1f} ms; '
          f'{figures["calls_per_client_per_sim_s"]:.2f} calls per client per simulated s '
          f'(asked {arguments.rate:g}); refused: {figures["refused"] or "none"}')
    first_last = figures['save_s_first_last'] or [float('nan')] * 2
    print(f'recorder: {figures["saved"]} of {figures["demonstrations_performed"]} demonstrations '
          f'saved ({figures["recorded_as_one"]} ended too close to the one before: recorded with '
          f'it), {figures["recorder_drops"]} messages dropped; a save took '
          f'{1000 * first_last[0]:.0f} ms at first, {1000 * first_last[1]:.0f} ms at the end '
          f'({figures["recorded_file_mb"]:.1f} MB file)')
    print(f'demonstrator: {figures["demonstrations_made_again"]} demonstrations made again '
          '(their commands fell behind the simulation)')
    print('live recognition: ' + ('at 10 Hz' if figures['live_recognition']
                                  else 'not run (no recognize_live node yet: issue 15)'))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures as JSON here')
    parser.add_argument('--sim-minutes', type=float, default=60.0)
    parser.add_argument('--warm-minutes', type=float, default=5.0,
                        help='memory growth is measured from here')
    parser.add_argument('--real-time-factor', type=float, default=3.0,
                        help='simulated s per wall s (0: as fast as the simulator can)')
    parser.add_argument('--clients', type=int, default=4)
    parser.add_argument('--rate', type=float, default=10.0, help='calls per client per simulated s')
    parser.add_argument('--sample-every', type=float, default=30.0,
                        help='simulated s between memory samples')
    arguments = parser.parse_args(argv)

    folder = tempfile.mkdtemp(prefix='lfd_soak_')
    os.environ['ROS_MASTER_URI'] = f'http://localhost:{free_port()}'
    os.environ['ROS_HOME'] = folder   # the nodes' logs, not the user's ~/.ros
    log = open(os.path.join(folder, 'ros.log'), 'w')
    roscore = start(['roscore', '-p', os.environ['ROS_MASTER_URI'].rsplit(':', 1)[1]], log)
    processes: Dict[str, subprocess.Popen] = {}
    try:
        import rosgraph
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline:
                raise RuntimeError(f'roscore did not start (see {log.name})')
            time.sleep(0.2)
        figures = soak(arguments, folder, log, processes)
    finally:
        import rospy
        if rospy.core.is_initialized():
            rospy.signal_shutdown('soak done')
        for process in reversed(list(processes.values())):
            stop(process)
        stop(roscore)
        log.close()
    with open(log.name) as text:
        figures['demonstrations_made_again'] = text.read().count('doing it again')
    figures['date'] = time.strftime('%Y-%m-%d')
    figures['load_average'] = os.getloadavg()
    report(figures, arguments)
    write_figures(arguments.output, figures, indent=2, sort_keys=True)
    failed = figures['processes_ended'] or figures['nodes_unregistered']
    if failed or os.environ.get('LFD_SOAK_KEEP'):
        print(f'logs kept in {folder}')
    else:
        shutil.rmtree(folder, ignore_errors=True)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
