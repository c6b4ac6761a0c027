#!/usr/bin/env python3
"""The classifier as a user meets it: a whole ``classify_action`` process, beside aeon's.

``classify_action -d test_set_1 -d demo_set -t test_set_3 --json`` (50
queries) and the same with a test file of one line (its first query), each
a fresh process, timed from outside: what 49 more queries cost is the
difference, with process start, imports, reading the training files,
loading the kernels and fitting taken out. aeon's equivalent script
(``peer_cli.py``, in .venv-bench: the same files read and featurised by the
same code, then aeon's KNeighborsTimeSeriesClassifier, k = 3, DTW) is timed
the same way in the same run, the four commands taking turns.

Each is timed by the wall clock and by the CPU time the process used (user
+ system, from the kernel's accounts of children): on a machine other work
shares, the CPU time moves far less. A round runs the four commands once;
what the 49 queries cost is the median over ``--repeats`` rounds of each
round's difference (a process's start alone varies by a tenth of a second
from run to run, more than the 49 queries take us: the difference of the
two fastest processes, as this once took, swung from 0.06 to 0.13 s between
two runs), with the quartiles of those differences beside it.

Usage: ./env.sh python benchmarks/bench_cli.py [--output results.json] [--repeats N]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, '..'))
REAL_DATA = os.environ.get('LFD_REAL_DATA', os.path.join(ROOT, '..', 'shared', 'data', 'real'))
PEER_PYTHON = os.environ.get('LFD_BENCH_PEERS', os.path.join(ROOT, '.venv-bench', 'bin', 'python'))
TRAIN = ('test_set_1.csv', 'demo_set.csv')
TEST = 'test_set_3.csv'


def timed(command) -> dict:
    """Wall and CPU seconds of one process, and what it printed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f'{command[0]} failed: {done.stderr.strip()[-300:]}')
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {'wall': wall, 'cpu': cpu, 'output': json.loads(done.stdout.strip().splitlines()[-1])}


def commands(one_query_file: str) -> dict:
    train = [os.path.join(REAL_DATA, name) for name in TRAIN]
    tests = {'50': os.path.join(REAL_DATA, TEST), '1': one_query_file}
    rosrun = shutil.which('rosrun')
    ours = [rosrun, 'lfd_actions', 'classify_action'] + [a for p in train for a in ('-d', p)]
    theirs = [PEER_PYTHON, os.path.join(HERE, 'peer_cli.py'), os.path.join(ROOT, 'src')] + \
        [a for p in train for a in ('-d', p)]
    return {(side, queries): base + ['-t', path] + (['--json'] if side == 'ours' else [])
            for side, base in (('ours', ours), ('aeon', theirs))
            for queries, path in tests.items()}


def quartiles(values) -> tuple:
    """First quartile, median, third quartile (all three the value itself for one round)."""
    if len(values) < 2:
        return (values[0],) * 3
    return tuple(statistics.quantiles(values, n=4, method='inclusive'))


def measure(repeats: int) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        one = os.path.join(folder, 'one_query.csv')
        with open(os.path.join(REAL_DATA, TEST)) as source, open(one, 'w') as target:
            target.write(source.readline())
        runs = commands(one)
        times = {key: {'wall': [], 'cpu': []} for key in runs}
        outputs = {}
        for _ in range(repeats):
            for key, command in runs.items():  # taking turns
                result = timed(command)
                for clock in ('wall', 'cpu'):
                    times[key][clock].append(result[clock])
                outputs[key] = result['output']
    figures = {'repeats': repeats, 'queries': outputs[('ours', '50')]['total'] - 1,
               'command': 'classify_action -d test_set_1.csv -d demo_set.csv -t test_set_3.csv --json'}
    for side in ('ours', 'aeon'):
        entry = {'accuracy': outputs[(side, '50')]['accuracy']}
        for clock in ('wall', 'cpu'):
            fifty, one = times[(side, '50')][clock], times[(side, '1')][clock]
            low, middle, high = quartiles([a - b for a, b in zip(fifty, one)])
            entry[f'process_50_{clock}'] = statistics.median(fifty)
            entry[f'process_1_{clock}'] = statistics.median(one)
            entry[f'queries_{clock}'] = middle
            entry[f'queries_{clock}_quartiles'] = [low, high]
        figures[side] = entry
    for clock in ('wall', 'cpu'):
        figures[f'ratio_{clock}'] = figures['aeon'][f'queries_{clock}'] / figures['ours'][f'queries_{clock}']
    return figures


def print_table(figures: dict) -> None:
    queries = figures['queries']
    print(f"`{figures['command']}` (50 queries) minus the same with 1 query, whole processes, "
          f"medians of {figures['repeats']} rounds")
    print(f"{'':<22}{'accuracy':>9}{'50 queries':>12}{'1 query':>10}{'difference':>12}"
          f"{'quartiles':>18}{'per query':>11}")
    for side, name in (('ours', 'classify_action'), ('aeon', 'aeon script')):
        entry = figures[side]
        for clock in ('wall', 'cpu'):
            low, high = entry[f'queries_{clock}_quartiles']
            print(f"{name + ', ' + clock:<22}{100 * entry['accuracy']:>8.1f}%"
                  f"{entry[f'process_50_{clock}']:>11.2f}s{entry[f'process_1_{clock}']:>9.2f}s"
                  f"{entry[f'queries_{clock}']:>11.3f}s{f'{low:.3f}..{high:.3f}s':>18}"
                  f"{1e3 * entry[f'queries_{clock}'] / queries:>9.2f}ms")
    print(f"aeon / ours for the {queries} queries: {figures['ratio_wall']:.1f}x by the wall clock, "
          f"{figures['ratio_cpu']:.1f}x by CPU time")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures here (JSON)')
    parser.add_argument('--repeats', type=int, default=15)
    arguments = parser.parse_args(argv)
    if not os.path.isfile(os.path.join(REAL_DATA, TEST)):
        print(f'bench_cli needs the real demonstrations in {REAL_DATA}', file=sys.stderr)
        return 1
    if not shutil.which('rosrun'):
        print('bench_cli needs rosrun: run it through ./env.sh', file=sys.stderr)
        return 1
    if not os.path.exists(PEER_PYTHON):
        print(f'no peer venv at {PEER_PYTHON}: run make bench', file=sys.stderr)
        return 1
    figures = measure(arguments.repeats)
    figures['load_average'] = os.getloadavg()
    figures['date'] = time.strftime('%Y-%m-%d %H:%M')
    print_table(figures)
    if arguments.output:
        with open(arguments.output, 'w') as out:
            json.dump({k: v for k, v in figures.items()}, out, indent=1, sort_keys=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
