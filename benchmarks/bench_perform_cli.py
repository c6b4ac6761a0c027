#!/usr/bin/env python3
"""Performing as a user runs it: ``perform.launch sim:=true``, then ``rosrun lfd_actions perform`` goals.

The user-command figure beside ``bench_perform.py``'s in-process one: a
private ROS master, ``roslaunch lfd_actions perform.launch sim:=true``
(the simulated arm in real time, the server, a classifier on the default
dataset), then ``--goals`` goals of the eight primitives ``lift push sweep
grasp`` twice each, shuffled, each ``rosrun lfd_actions perform LABEL ...
--json`` from wherever the last goal left the arm. Counts the primitives
performed, named as requested, and performed after a repositioning. Run
inside the project's environment: ``./env.sh python
benchmarks/bench_perform_cli.py [--sessions 1] [--goals 3] [--seed 1]``
(``BENCH=perform_cli make bench``); a session takes some 4 minutes.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np

LABELS = ('lift', 'push', 'sweep', 'grasp')


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('localhost', 0))
        return probe.getsockname()[1]


def ours(log_dir: str):
    """Process ids of what the launch started (each node and the master is given a log under log_dir)."""
    found = []
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/cmdline', 'rb') as handle:
                    if f'__log:={log_dir}/'.encode() in handle.read():
                        found.append(int(entry))
            except OSError:
                pass
    return found


def session(seed: int, goals: int, launch_args) -> dict:
    work = tempfile.mkdtemp(prefix='bench_perform_cli.')
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f'http://localhost:{port}', ROS_LOG_DIR=os.path.join(work, 'log'))
    with open(os.path.join(work, 'launch.log'), 'w') as log:
        launcher = subprocess.Popen(['roslaunch', '-p', str(port), 'lfd_actions', 'perform.launch', 'sim:=true',
                                     *launch_args],
                                    stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
    rng = np.random.default_rng(seed)
    rows = []
    try:
        # as a user waits for the arm to come up: its first tool pose (perform waits only for the server)
        try:
            subprocess.run(['rostopic', 'echo', '-n', '1', '/mico_arm_driver/out/tool_position'], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
        except subprocess.TimeoutExpired:
            pass  # the goals will say what is missing
        for number in range(goals):
            labels = [str(label) for label in rng.permutation(LABELS * 2)]
            started = time.perf_counter()
            result = subprocess.run(['rosrun', 'lfd_actions', 'perform', *labels, '--json', '--timeout', '120'],
                                    capture_output=True, text=True, env=env, timeout=900)
            try:
                primitives = json.loads(result.stdout.strip().splitlines()[-1])['primitives']
            except (ValueError, IndexError, KeyError):
                primitives = [{'label': label, 'success': False, 'message': result.stderr[-300:], 'recognized': '',
                               'reposition_distance': 0.0} for label in labels]
            rows.append({'goal': number + 1, 'labels': labels, 'seconds': time.perf_counter() - started,
                         'primitives': primitives})
    finally:
        os.killpg(launcher.pid, signal.SIGINT)
        try:
            launcher.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(launcher.pid, signal.SIGKILL)
            launcher.wait()
        for pid in ours(env['ROS_LOG_DIR']):
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
    return {'seed': seed, 'goals': rows, 'log': os.path.join(work, 'launch.log')}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--sessions', type=int, default=1, help='launches, each with its own shuffles (seeds on)')
    parser.add_argument('--goals', type=int, default=3, help='perform goals of the eight primitives per session')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--launch-arg', action='append', default=[],
                        help='an argument for perform.launch, e.g. max_reposition:=0 (repeatable)')
    parser.add_argument('--output', help='write the figures as JSON')
    args = parser.parse_args()
    sessions = [session(args.seed + k, args.goals, args.launch_arg) for k in range(args.sessions)]
    primitives = [p for s in sessions for goal in s['goals'] for p in goal['primitives']]
    performed = [p for p in primitives if p['success']]
    named = [p for p in performed if p['recognized'] == p['label']]
    moved = [p for p in performed if p.get('reposition_distance', 0.0) > 0.0]
    print(f'perform through perform.launch sim:=true and rosrun lfd_actions perform ({time.strftime("%Y-%m-%d")}): '
          f'{len(performed)} of {len(primitives)} performed, {len(named)} of them named as requested, '
          f'{len(moved)} after a repositioning ({args.sessions} sessions of {args.goals} goals of 8'
          f'{", " + " ".join(args.launch_arg) if args.launch_arg else ""})')
    for s in sessions:
        for goal in s['goals']:
            marks = ' '.join(f'{p["label"]}'
                             f'{"" if p["success"] else "(refused)" if "refused" in p["message"] else "(X)"}'
                             f'{"*" if p.get("reposition_distance", 0.0) > 0 else ""}'
                             f'{"" if not p["success"] or p["recognized"] == p["label"] else "["}'
                             f'{"" if not p["success"] or p["recognized"] == p["label"] else p["recognized"] + "]"}'
                             for p in goal['primitives'])
            print(f'  seed {s["seed"]} goal {goal["goal"]} ({goal["seconds"]:.0f} s): {marks}')
        for goal in s['goals']:
            for p in goal['primitives']:
                if not p['success']:
                    print(f'    {p["label"]}: {p["message"][:160]}')
    print('  (* after a repositioning; [name] the classifier\'s name when not the one asked)')
    if args.output:
        with open(args.output, 'w', encoding='utf-8') as handle:
            json.dump({'date': time.strftime('%Y-%m-%d'), 'sessions': sessions}, handle, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
