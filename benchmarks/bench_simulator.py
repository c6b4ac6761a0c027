#!/usr/bin/env python3
"""The simulator's cost: CPU at real time and speed-up when unthrottled.

* core: ``MicoSimulation`` in-process, the arm following a twist that
  changes every 25 ms (as the joystick's does): simulated seconds per CPU
  second, so the CPU share real time needs and the most it could speed up;
  and the arm at rest (no command), as most simulators of the tests wait.
* node: ``rosrun lfd_actions mico_sim`` against a private roscore, for each
  driver generation. At ``real_time_factor`` 1 its CPU use (from /proc) while
  a client sends twists; unthrottled (0, with /clock), how many simulated
  seconds it gets through per wall second, publishing everything it does.
* demonstrations: ``roslaunch lfd_actions demonstrate.launch`` making one
  of each primitive: wall seconds per demonstration (simulator and
  demonstrator together, on simulated time).
* the study's scenes: the core with each task's scene (the pouring task's
  cup and 30 spheres the most), and the node with ``~task:=pour`` at real
  time, publishing ``~objects`` and the objects' TF frames at 20 Hz, beside
  the default scene.

Prints a table; ``--output`` writes the figures as JSON. Run it inside the
project's environment: ``./env.sh python benchmarks/bench_simulator.py``
(make bench does). Wall-clock figures: noisy on a shared machine.
"""
from __future__ import annotations

import argparse
import os
import platform
import socket
import subprocess
import sys
import tempfile
import threading
import time
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
TICKS = os.sysconf('SC_CLK_TCK')


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(('localhost', 0))
        return probe.getsockname()[1]


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process and its children so far (s)."""
    with open(f'/proc/{pid}/stat', encoding='ascii') as handle:
        fields = handle.read().rsplit(')', 1)[1].split()
    return sum(int(v) for v in fields[11:15]) / TICKS


def bench_core(seconds: float, task: str = '', at_rest: bool = False) -> dict:
    import numpy as np
    from lfd_actions.arm.scene import Scene, connect, disconnect
    from lfd_actions.arm.simulation import MicoSimulation
    from lfd_actions.study.tasks import task as study_task
    client = connect()
    scene = study_task(task).scene if task else Scene()
    sim = MicoSimulation(client, os.path.join(ROOT, 'urdf', 'mico.urdf'), scene=scene)
    rng = np.random.default_rng(0)
    steps_per_command = int(round(0.025 / sim.time_step))
    started_wall, started_cpu = time.perf_counter(), time.process_time()
    while sim.time < seconds:
        if not at_rest:
            sim.command_twist(rng.normal(0.0, 0.03, 3), rng.normal(0.0, 0.05, 3))
        sim.step(steps_per_command)
    wall, cpu = time.perf_counter() - started_wall, time.process_time() - started_cpu
    disconnect(client)
    return {'simulated_s': sim.time, 'cpu_s': cpu, 'wall_s': wall,
            'cpu_at_real_time_percent': 100.0 * cpu / sim.time, 'speedup': sim.time / wall}


def bench_node(rospy, driver: str, seconds: float, task: str = '', factors=(1.0, 0.0)) -> dict:
    from geometry_msgs.msg import TwistStamped
    from rosgraph_msgs.msg import Clock
    name = f'bench_sim_{driver}'
    figures = {}
    for factor in factors:
        clock = factor == 0.0
        node = subprocess.Popen(
            ['rosrun', 'lfd_actions', 'mico_sim', f'__name:={name}', f'_driver:={driver}',
             f'_real_time_factor:={factor}', f'_publish_clock:={str(clock).lower()}']
            + ([f'_task:={task}'] if task else []),
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            stamps = []
            subscriber = rospy.Subscriber('/clock', Clock, lambda m: stamps.append(
                (time.monotonic(), m.clock.to_sec())), queue_size=1000) if clock else None
            if driver == 'jaco':
                publisher = rospy.Publisher(f'/{name}/in/cartesian_velocity', TwistStamped, queue_size=1)
            else:
                from kinova_msgs.msg import PoseVelocity
                publisher = rospy.Publisher(f'/{name}/in/cartesian_velocity', PoseVelocity, queue_size=1)
            deadline = time.monotonic() + 60
            while publisher.get_num_connections() == 0 and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(2.0)  # past start-up
            stop = threading.Event()

            def drive():
                sign = 1.0
                while not stop.is_set():
                    sign = -sign if int(time.monotonic()) % 4 == 0 else sign
                    if driver == 'jaco':
                        message = TwistStamped()
                        message.twist.linear.z = 0.03 * sign
                    else:
                        message = PoseVelocity(0.0, 0.0, 0.03 * sign, 0.0, 0.0, 0.0)
                    publisher.publish(message)
                    time.sleep(0.025)

            driving = threading.Thread(target=drive, daemon=True)
            driving.start()
            cpu_before, wall_before = cpu_seconds(node.pid) + child_cpu(node.pid), time.monotonic()
            time.sleep(seconds)
            cpu = cpu_seconds(node.pid) + child_cpu(node.pid) - cpu_before
            wall = time.monotonic() - wall_before
            stop.set()
            driving.join()
            publisher.unregister()
            if clock:
                subscriber.unregister()
                window = [s for s in stamps if s[0] >= wall_before]
                figures['unthrottled_speedup'] = (window[-1][1] - window[0][1]) / (window[-1][0] - window[0][0])
                figures['unthrottled_cpu_percent'] = 100.0 * cpu / wall
            else:
                figures['cpu_at_real_time_percent'] = 100.0 * cpu / wall
        finally:
            node.terminate()
            node.wait(20)
    return figures


def child_cpu(pid: int) -> float:
    """CPU of the node's child processes (rosrun starts the Python interpreter as one)."""
    total = 0.0
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/stat', encoding='ascii') as handle:
                    parent = int(handle.read().rsplit(')', 1)[1].split()[1])
                if parent == pid:
                    total += cpu_seconds(int(entry)) + child_cpu(int(entry))
            except (OSError, ValueError, IndexError):
                continue
    return total


def bench_demonstrations(port: int) -> dict:
    with tempfile.TemporaryDirectory() as directory:
        output = os.path.join(directory, 'demos.csv')
        started = time.monotonic()
        subprocess.run(['roslaunch', '-p', str(port), 'lfd_actions', 'demonstrate.launch',
                        f'output:={output}', 'count:=1', 'seed:=7'],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=600, check=True)
        wall = time.monotonic() - started
        with open(output, encoding='utf-8') as handle:
            count = sum(1 for _ in handle)
    return {'demonstrations': count, 'wall_s': wall, 'wall_s_per_demonstration': wall / max(count, 1)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=8.0, help='length of each node measurement (s)')
    parser.add_argument('--output', help='write the figures as JSON here')
    arguments = parser.parse_args(argv)
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    results = {'machine': {'cpus': os.cpu_count(), 'load_average': os.getloadavg(),
                           'python': platform.python_version()}}
    results['core'] = bench_core(60.0)
    results['core_at_rest'] = bench_core(60.0, at_rest=True)
    for task in ('place_in_bowl', 'stack_three', 'pour'):
        results[f'core_{task}'] = bench_core(30.0, task)
    port = free_port()
    os.environ['ROS_MASTER_URI'] = f'http://localhost:{port}'
    core = subprocess.Popen(['roscore', '-p', str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        import rosgraph
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline:
                print('bench_simulator: roscore did not start', file=sys.stderr)
                return 1
            time.sleep(0.2)
        import rospy
        rospy.init_node('bench_simulator', disable_signals=True)
        for driver in ('jaco', 'kinova'):
            results[f'node_{driver}'] = bench_node(rospy, driver, arguments.seconds)
        results['node_jaco_pour'] = bench_node(rospy, 'jaco', arguments.seconds, 'pour', (1.0,))
        results['demonstrate'] = bench_demonstrations(port)
    finally:
        core.terminate()
        core.wait(20)
    core_figures = results['core']
    print(f'core (in-process, twist every 25 ms): {core_figures["cpu_at_real_time_percent"]:.1f}% of a CPU '
          f'at real time, {core_figures["speedup"]:.1f}x real time unthrottled')
    rest = results['core_at_rest']
    print(f'core, the arm at rest: {rest["cpu_at_real_time_percent"]:.1f}% of a CPU at real time '
          f'({rest["cpu_at_real_time_percent"] / core_figures["cpu_at_real_time_percent"]:.2f}x moving)')
    for driver in ('jaco', 'kinova'):
        node = results[f'node_{driver}']
        print(f'node {driver:6s}: {node["cpu_at_real_time_percent"]:.1f}% of a CPU at real time; '
              f'unthrottled {node["unthrottled_speedup"]:.1f}x real time '
              f'({node["unthrottled_cpu_percent"]:.0f}% CPU)')
    for task in ('place_in_bowl', 'stack_three', 'pour'):
        scene = results[f'core_{task}']
        print(f'core, {task:13s} scene: {scene["cpu_at_real_time_percent"]:.1f}% of a CPU at real time '
              f'({scene["cpu_at_real_time_percent"] / core_figures["cpu_at_real_time_percent"]:.2f}x the '
              f'default scene)')
    pour = results['node_jaco_pour']
    print(f'node jaco, ~task:=pour (~objects and TF at 20 Hz): {pour["cpu_at_real_time_percent"]:.1f}% of a CPU '
          f'at real time ({pour["cpu_at_real_time_percent"] / results["node_jaco"]["cpu_at_real_time_percent"]:.2f}x '
          'the default scene)')
    demos = results['demonstrate']
    print(f'demonstrate.launch: {demos["demonstrations"]} demonstrations in {demos["wall_s"]:.1f} s wall '
          f'({demos["wall_s_per_demonstration"]:.1f} s each, start-up included)')
    print(f'load average {results["machine"]["load_average"][0]:.2f} on {os.cpu_count()} CPUs '
          '(shared machine: wall-clock figures are noisy)')
    write_figures(arguments.output, results, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
