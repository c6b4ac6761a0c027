#!/usr/bin/env python3
"""xbox_teleop's timing: output rate and jitter, and Joy-to-command latency.

For each driver generation (jaco at 40 Hz, kinova at 100 Hz) it starts a
private roscore and ``rosrun lfd_actions xbox_teleop``, then, as a ROS node
itself:

* rate and jitter: publishes a pushed stick at 20 Hz (as a pad's autorepeat
  does) for ``--seconds`` and times the commands' arrivals (and, for the
  TwistStamped of jaco, their header stamps, i.e. the node's own timing);
* latency: ``--trials`` times, at a random phase against the node's timer,
  publishes a push (then a release) and times the first command that
  reflects it (the first non-zero, then the first zero command).

It also times the pure core's tick in-process. Prints a table; ``--output``
writes the figures as JSON. Run it inside the project's environment:
``./env.sh python benchmarks/bench_teleop.py`` (make bench does).
Wall-clock figures: noisy on a shared machine.
"""
from __future__ import annotations

import argparse
import os
import platform
import random
import socket
import statistics
import subprocess
import sys
import threading
import time

from lfd_actions.drivers import DRIVERS  # run inside ./env.sh: the package and its messages
from figures import write_figures
NEUTRAL = ([0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11)
PUSHED = ([0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11)   # left stick up: +x


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('localhost', 0))
        return probe.getsockname()[1]


def percentile(values, fraction):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(fraction * (len(ordered) - 1))))]


def summary_ms(values):
    return {'median': 1e3 * statistics.median(values), 'p95': 1e3 * percentile(values, 0.95),
            'max': 1e3 * max(values), 'n': len(values)}


def interval_stats(times, nominal):
    intervals = [b - a for a, b in zip(times, times[1:])]
    return {'rate_hz': (len(times) - 1) / (times[-1] - times[0]),
            'mean_interval_ms': 1e3 * statistics.mean(intervals),
            'jitter_ms_std': 1e3 * statistics.pstdev(intervals),
            'p99_deviation_ms': 1e3 * percentile([abs(i - nominal) for i in intervals], 0.99),
            'max_interval_ms': 1e3 * max(intervals), 'n': len(intervals)}


class Probe:
    """Publishes Joy and records the teleop's commands (arrival time, stamp, moving?)."""

    def __init__(self, rospy, topic, message_type):
        from sensor_msgs.msg import Joy
        self.rospy = rospy
        self.Joy = Joy
        self.lock = threading.Condition()
        self.commands = []
        self.joy = rospy.Publisher('/joy', Joy, queue_size=10)
        rospy.Subscriber(topic, message_type, self.on_command, queue_size=1000)

    def on_command(self, message):
        arrival = time.monotonic()
        twist = getattr(message, 'twist', None)
        x = twist.linear.x if twist is not None else message.twist_linear_x
        stamp = message.header.stamp.to_sec() if hasattr(message, 'header') else None
        with self.lock:
            self.commands.append((arrival, stamp, x != 0.0))
            self.lock.notify_all()

    def publish(self, reading):
        axes, buttons = reading
        message = self.Joy(axes=axes, buttons=buttons)
        message.header.stamp = self.rospy.Time.now()
        self.joy.publish(message)

    def wait_for(self, since, moving, timeout=1.0):
        """Arrival time of the first command after ``since`` with moving == ``moving``."""
        deadline = time.monotonic() + timeout
        with self.lock:
            while True:
                for arrival, _, is_moving in self.commands:
                    if arrival > since and is_moving == moving:
                        return arrival
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self.lock.wait(left)


def measure_driver(rospy, driver, seconds, trials, rng):
    from lfd_actions.nodes.driver_messages import message_type
    facts = DRIVERS[driver]
    rate = facts.command_rate
    node = subprocess.Popen(['rosrun', 'lfd_actions', 'xbox_teleop', f'__name:=bench_{driver}',
                             f'_driver:={driver}'], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        probe = Probe(rospy, f'/{facts.node_name}/{facts.velocity_topic}', message_type(facts.velocity_message))
        deadline = time.monotonic() + 30
        while probe.joy.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)
        # rate and jitter, stick held
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            probe.publish(PUSHED)
            time.sleep(0.05)
        with probe.lock:
            held = [c for c in probe.commands if c[0] > start + 0.5]
        arrivals = [c[0] for c in held]
        result = {'nominal_rate_hz': rate,
                  'arrival': interval_stats(arrivals, 1.0 / rate)}
        if held and held[0][1] is not None:
            result['stamps'] = interval_stats([c[1] for c in held], 1.0 / rate)
        # latency: push, then release, at random phases
        push, release, missed = [], [], 0
        for _ in range(trials):
            for reading, moving, latencies in ((PUSHED, True, push), (NEUTRAL, False, release)):
                time.sleep(rng.uniform(0.03, 0.08))
                sent = time.monotonic()
                probe.publish(reading)
                arrival = probe.wait_for(sent, moving)
                if arrival is None:
                    missed += 1
                else:
                    latencies.append(arrival - sent)
                time.sleep(0.02)
                probe.publish(reading)          # keep Joy alive (joy_timeout)
        result['push_latency_ms'] = summary_ms(push)
        result['release_latency_ms'] = summary_ms(release)
        result['missed'] = missed
        return result
    finally:
        node.terminate()
        node.wait(10)


def core_tick_cost():
    from lfd_actions.teleop.joy_layout import load_layout
    from lfd_actions.teleop.config import TeleopSettings
    from lfd_actions.teleop.core import TeleopCore
    config = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'config',
                          'xbox360.config.yaml')
    core = TeleopCore(load_layout(config), TeleopSettings())
    n = 20000
    start = time.perf_counter()
    for k in range(n):
        core.on_joy(*PUSHED, k * 0.025)
        core.tick(k * 0.025 + 0.0125)
    return 1e6 * (time.perf_counter() - start) / n


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures as JSON here')
    parser.add_argument('--seconds', type=float, default=6.0, help='rate measurement length')
    parser.add_argument('--trials', type=int, default=40, help='latency trials per driver')
    parser.add_argument('--seed', type=int, default=2016)
    args = parser.parse_args(argv)
    rng = random.Random(args.seed)

    port = free_port()
    os.environ['ROS_MASTER_URI'] = f'http://localhost:{port}'
    core = subprocess.Popen(['roscore', '-p', str(port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        import rosgraph
        deadline = time.monotonic() + 30
        while not rosgraph.Master('/bench_teleop').is_online():
            if time.monotonic() > deadline or core.poll() is not None:
                print('bench_teleop: roscore did not start', file=sys.stderr)
                return 1
            time.sleep(0.2)
        import rospy
        rospy.init_node('bench_teleop', disable_signals=True)
        report = {'machine': f'{platform.node()} ({os.cpu_count()} cores, shared: noisy)',
                  'date': time.strftime('%Y-%m-%d'),
                  'core_tick_us': core_tick_cost()}
        for driver in DRIVERS:
            report[driver] = measure_driver(rospy, driver, args.seconds, args.trials, rng)
        rospy.signal_shutdown('done')
    finally:
        core.terminate()
        core.wait(10)

    print(f'{"driver":8} {"nominal":>8} {"rate":>8} {"jitter sd":>10} {"p99 dev":>8} '
          f'{"max gap":>8} {"push lat. med/p95":>18} {"release lat. med/p95":>21}')
    for driver in DRIVERS:
        r = report[driver]
        a = r['arrival']
        print(f'{driver:8} {r["nominal_rate_hz"]:6.0f}Hz {a["rate_hz"]:6.2f}Hz '
              f'{a["jitter_ms_std"]:8.2f}ms {a["p99_deviation_ms"]:6.2f}ms '
              f'{a["max_interval_ms"]:6.1f}ms '
              f'{r["push_latency_ms"]["median"]:8.1f}/{r["push_latency_ms"]["p95"]:.1f} ms '
              f'{r["release_latency_ms"]["median"]:11.1f}/{r["release_latency_ms"]["p95"]:.1f} ms')
        if 'stamps' in r:
            s = r['stamps']
            print(f'{"":8} {"(stamps)":>8} {s["rate_hz"]:6.2f}Hz {s["jitter_ms_std"]:8.2f}ms '
                  f'{s["p99_deviation_ms"]:6.2f}ms {s["max_interval_ms"]:6.1f}ms')
    print(f'core tick (on_joy + tick): {report["core_tick_us"]:.1f} us')
    write_figures(args.output, report, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
