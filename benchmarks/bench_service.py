#!/usr/bin/env python3
"""Round-trip latency of the ClassifyAction service.

For datasets of 100 and 1000 demonstrations (time-warped, perturbed copies, seeded, of
the real demonstrations when ../shared/data/real is there, else of the
embedded default dataset) it starts a private roscore and the
classify_action node, then times calls that classify one 300-sample
demonstration: from building the request (message conversion included) to
the response. It reports the median and 95th percentile, and the node's own
classification time (from ~result) to tell computing from transport.
Target: median under 100 ms at 1000.

Usage: ./env.sh python benchmarks/bench_service.py [--output PATH] [--sizes 100 1000]
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')

# The workspace's package (./env.sh), which holds the generated messages too.
from lfd_actions.dataset import Demonstration, read_dataset, write_dataset  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_classifier import warped_copy  # noqa: E402
from figures import write_figures  # noqa: E402

REAL = os.environ.get('LFD_REAL_DATA', os.path.join(ROOT, '..', 'shared', 'data', 'real'))
REAL_FILES = ['test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv']
TARGET_MS = 100.0


def base_demonstrations():
    """The real labelled demonstrations if present, else the embedded default ones."""
    if all(os.path.isfile(os.path.join(REAL, name)) for name in REAL_FILES):
        demos = [d for name in REAL_FILES for d in read_dataset(os.path.join(REAL, name)) if d.label]
        return demos, 'real demonstrations (../shared/data/real)'
    path = os.path.join(ROOT, 'data', 'default_demonstrations.csv')
    return read_dataset(path).demonstrations, 'embedded default dataset (synthetic)'


def copy_of(demo: Demonstration, rng: np.random.Generator, length=None) -> Demonstration:
    """A time-warped, perturbed copy: ``bench_classifier``'s scale copies, 0.8 to 1.25 times as long.

    Their tool noise is the real recordings' (0.3 mm a sample); this
    benchmark's own copies had 2 mm at every sample, which the travel
    features' tool velocity turned into noise that nothing could prune.
    """
    return warped_copy(demo, rng, length or max(10, int(round(len(demo) * rng.uniform(0.8, 1.25)))))


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('localhost', 0))
        return probe.getsockname()[1]


def start(command, log):
    return subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop(process):
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
        try:
            process.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


def measure(size, path, query, arguments, log):
    import rospy
    from lfd_actions.msg import ClassificationResult
    from lfd_actions.nodes.conversions import demonstration_to_msg
    from lfd_actions.srv import ClassifyAction, ClassifyActionRequest

    namespace = f'/bench{size}'
    node = start(['rosrun', 'lfd_actions', 'classify_action', f'_dataset:={path}',
                  '_supervised:=false', f'__ns:={namespace}'], log)
    try:
        started = time.monotonic()
        rospy.wait_for_service(f'{namespace}/classify_action', timeout=600)
        ready = time.monotonic() - started
        durations = {}
        rospy.Subscriber(f'{namespace}/classify_action/result', ClassificationResult,
                         lambda result: durations.__setitem__(result.id, result.duration))
        proxy = rospy.ServiceProxy(f'{namespace}/classify_action', ClassifyAction, persistent=True)
        proxy(ClassifyActionRequest(demonstration=demonstration_to_msg(query)))  # not timed
        round_trips, ids = [], []
        budget_end = time.monotonic() + arguments.budget
        while len(round_trips) < arguments.calls and (
                len(round_trips) < arguments.min_calls or time.monotonic() < budget_end):
            began = time.perf_counter()
            response = proxy(ClassifyActionRequest(demonstration=demonstration_to_msg(query)))
            round_trips.append(time.perf_counter() - began)
            if not response.success:
                raise RuntimeError(f'the service refused the query: {response.message}')
            ids.append(response.id)
        proxy.close()
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and not all(i in durations for i in ids):
            time.sleep(0.05)
        inside = [durations[i] for i in ids if i in durations]
        milliseconds = 1000 * np.array(round_trips)
        return {
            'dataset_size': size,
            'calls': len(round_trips),
            'median_ms': float(np.median(milliseconds)),
            'p95_ms': float(np.percentile(milliseconds, 95)),
            'min_ms': float(milliseconds.min()),
            'node_classify_median_ms': float(1000 * np.median(inside)) if inside else None,
            'node_ready_s': ready,
        }
    finally:
        stop(node)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures as JSON here')
    parser.add_argument('--sizes', type=int, nargs='+', default=[100, 1000])
    parser.add_argument('--samples', type=int, default=300, help='samples of the query')
    parser.add_argument('--calls', type=int, default=30, help='timed calls per size, at most')
    parser.add_argument('--min-calls', type=int, default=8, help='timed calls per size, at least')
    parser.add_argument('--budget', type=float, default=40.0,
                        help='s of timed calls per size once --min-calls are done')
    parser.add_argument('--seed', type=int, default=2016)
    arguments = parser.parse_args(argv)

    bases, origin = base_demonstrations()
    rng = np.random.default_rng(arguments.seed)
    query = Demonstration(copy_of(bases[0], rng, arguments.samples).samples, '', 'query')
    folder = tempfile.mkdtemp(prefix='lfd_bench_service_')
    port = free_port()
    os.environ['ROS_MASTER_URI'] = f'http://localhost:{port}'
    log = open(os.path.join(folder, 'ros.log'), 'w')
    roscore = start(['roscore', '-p', str(port)], log)
    results = []
    try:
        import rosgraph
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline:
                raise RuntimeError('roscore did not start (see ' + log.name + ')')
            time.sleep(0.2)
        import rospy
        rospy.init_node('bench_service', anonymous=True, disable_signals=True)
        for size in arguments.sizes:
            path = os.path.join(folder, f'dataset_{size}.csv')
            write_dataset(path, [copy_of(bases[i % len(bases)], rng) for i in range(size)])
            results.append(measure(size, path, query, arguments, log))
            row = results[-1]
            print(f'{size:5d} demonstrations: median {row["median_ms"]:8.1f} ms, '
                  f'p95 {row["p95_ms"]:8.1f} ms over {row["calls"]} calls '
                  f'(node classifying: {row["node_classify_median_ms"] or float("nan"):.1f} ms)',
                  flush=True)
    finally:
        import rospy
        if rospy.core.is_initialized():
            rospy.signal_shutdown('benchmark done')
        stop(roscore)
        log.close()
        shutil.rmtree(folder, ignore_errors=True)

    at_largest = next((r for r in results if r['dataset_size'] == 1000), None)
    report = {
        'benchmark': 'classify_action service round trip, request to response',
        'query_samples': arguments.samples,
        'data': origin,
        'seed': arguments.seed,
        'results': results,
        'target_median_ms_at_1000': TARGET_MS,
        'target_met': None if at_largest is None else at_largest['median_ms'] < TARGET_MS,
    }
    if at_largest is not None:
        print(f'target: median under {TARGET_MS:.0f} ms at 1000: '
              f'{"met" if report["target_met"] else "NOT met"} ({at_largest["median_ms"]:.1f} ms)')
    write_figures(arguments.output, report, indent=2, sort_keys=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
