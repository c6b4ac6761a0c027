#!/usr/bin/env python3
"""The simulator with its PyBullet window open: does it keep real time, and does it say when not?

* node: ``rosrun lfd_actions mico_sim`` at real time (``~publish_clock``
  off, so the stamps are wall time), a client sending twists at the
  driver's rate, for each driver: the tool pose's rate as published (by the
  messages' stamps and sequence numbers: a client slowed by a busy machine
  misses some, and is given the rate it received too), the longest gap
  between consecutive messages, the CPU of the simulator and of the window's process, and
  the "falling behind" warnings, with the window closed and open (on a
  virtual screen, Xvfb: software rendering), side by side.
* in-process, the way the window was opened before (PyBullet's GUI mode in
  the simulating process) against now (headless physics, the window in a
  process of its own): simulated seconds per wall second, flat out.
* the warning: ``~real_time_factor`` 20, more than this machine can do:
  wall seconds from the first /clock tick to the warning on /rosout.

Prints a table; ``--output`` writes the figures as JSON. Run it inside the
project's environment: ``./env.sh python benchmarks/bench_window.py`` (make
bench does). Wall-clock figures: noisy on a shared machine.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import threading
import time

from bench_simulator import child_cpu, cpu_seconds, free_port
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
URDF = os.path.join(ROOT, 'urdf', 'mico.urdf')


def start_screen() -> tuple:
    read, write = os.pipe()
    process = subprocess.Popen(['Xvfb', '-displayfd', str(write), '-screen', '0', '1280x800x24', '-nolisten',
                                'tcp'], pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as handle:
        return process, ':' + handle.readline().strip()


def bench_node(rospy, driver: str, seconds: float, gui: bool, display: str) -> dict:
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rosgraph_msgs.msg import Log
    name = f'bench_window_{driver}'
    topic = 'out/tool_position' if driver == 'jaco' else 'out/tool_pose'
    rate = 40.0 if driver == 'jaco' else 100.0
    env = dict(os.environ, DISPLAY=display)
    node = subprocess.Popen(['rosrun', 'lfd_actions', 'mico_sim', f'__name:={name}', f'_driver:={driver}',
                             f'_gui:={str(gui).lower()}'], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        arrivals, warnings = [], []
        poses = rospy.Subscriber(f'/{name}/{topic}', PoseStamped, lambda m: arrivals.append(
            (time.monotonic(), m.header.stamp.to_sec(), m.header.seq)), queue_size=1000)
        logs = rospy.Subscriber('/rosout', Log, lambda m: warnings.append(m.msg) if 'falling behind' in m.msg
                                and m.name.endswith(name) else None, queue_size=100)
        if driver == 'jaco':
            publisher = rospy.Publisher(f'/{name}/in/cartesian_velocity', TwistStamped, queue_size=1)
        else:
            from kinova_msgs.msg import PoseVelocity
            publisher = rospy.Publisher(f'/{name}/in/cartesian_velocity', PoseVelocity, queue_size=1)
        deadline = time.monotonic() + 60
        while (publisher.get_num_connections() == 0 or not arrivals) and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(3.0)  # past start-up, the window drawn
        stop = threading.Event()

        def drive():
            sign = 1.0
            while not stop.is_set():
                sign = -sign if int(time.monotonic()) % 4 == 0 else sign
                if driver == 'jaco':
                    message = TwistStamped()
                    message.twist.linear.y = 0.05 * sign
                else:
                    message = PoseVelocity(0.0, 0.05 * sign, 0.0, 0.0, 0.0, 0.0)
                publisher.publish(message)
                time.sleep(1.0 / rate)

        driving = threading.Thread(target=drive, daemon=True)
        driving.start()
        warned_before = len(warnings)
        cpu_before = cpu_seconds(node.pid) + child_cpu(node.pid)
        started = time.monotonic()
        time.sleep(seconds)
        ended = time.monotonic()
        cpu = cpu_seconds(node.pid) + child_cpu(node.pid) - cpu_before
        stop.set()
        driving.join()
        for subscription in (poses, logs, publisher):
            subscription.unregister()
        window = [a for a in arrivals if started <= a[0] < ended]
        # Published: by the messages' own stamps (wall time) and sequence numbers, so that a
        # client slowed by a busy machine, which misses some, still counts what was sent.
        first, last = window[0], window[-1]
        published = (last[2] - first[2]) / (last[1] - first[1])
        gaps = [b[1] - a[1] for a, b in zip(window, window[1:]) if b[2] == a[2] + 1]
        return {'driver_rate_hz': rate, 'tool_pose_hz': published,
                'received_hz': len(window) / (ended - started),
                'longest_gap_s': max(gaps) if gaps else float('nan'),
                'cpu_percent_with_window_process': 100.0 * cpu / (ended - started),
                'warnings': len(warnings) - warned_before}
    finally:
        node.terminate()
        node.wait(20)


def bench_in_process(mode: str, seconds: float) -> dict:
    """Flat out: 'gui' PyBullet's GUI mode stepping (before), 'window' headless + Window (now), 'none'."""
    import pybullet
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.arm.simulation import MicoSimulation
    from lfd_actions.arm.window import Window, set_up_window
    from lfd_actions.study.tasks import task
    scene = task('place_in_bowl').scene
    client = connect(mode == 'gui')
    sim = MicoSimulation(client, URDF, scene=scene, seed=1)
    window = None
    if mode == 'gui':
        set_up_window(pybullet, client, scene)
    elif mode == 'window':
        window = Window(URDF, scene, 1, [n for n in sim.objects if n != 'table'])
        time.sleep(3.0)
    started, steps = time.monotonic(), 0
    while time.monotonic() - started < seconds:
        if steps % 5 == 0:
            sim.command_twist((0.0, 0.05, 0.0), (0.0, 0.0, 0.0))
        sim.step()
        steps += 1
        if window is not None and steps % 7 == 0:
            window.show(sim.state.joint_positions, {n: (s.position, s.orientation)
                                                    for n, s in sim.object_states().items()})
    wall = time.monotonic() - started
    if window is not None:
        window.close()
    disconnect(client)
    return {'speed_x_real_time': steps * sim.time_step / wall}


def bench_warning(rospy) -> dict:
    from rosgraph_msgs.msg import Clock, Log
    first, warned = [], []
    clock = rospy.Subscriber('/clock', Clock, lambda m: first.append(time.monotonic()) if not first else None)
    logs = rospy.Subscriber('/rosout', Log, lambda m: warned.append((time.monotonic(), m.msg))
                            if 'falling behind' in m.msg else None, queue_size=100)
    node = subprocess.Popen(['rosrun', 'lfd_actions', 'mico_sim', '__name:=bench_window_fast',
                             '_publish_clock:=true', '_real_time_factor:=20.0'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not warned and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        node.terminate()
        node.wait(20)
        clock.unregister()
        logs.unregister()
    if not (first and warned):
        return {'latency_s': float('nan'), 'message': ''}
    return {'latency_s': warned[0][0] - first[0], 'message': warned[0][1]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=15.0, help='length of each measurement (s)')
    parser.add_argument('--output', help='write the figures as JSON here')
    arguments = parser.parse_args(argv)
    if shutil.which('Xvfb') is None:
        print('bench_window: needs Xvfb (apt-packages.txt)', file=sys.stderr)
        return 1
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    results = {'machine': {'cpus': os.cpu_count(), 'load_average_before': os.getloadavg(),
                           'python': platform.python_version()}}
    screen, display = start_screen()
    port = free_port()
    os.environ['ROS_MASTER_URI'] = f'http://localhost:{port}'
    os.environ['DISPLAY'] = display
    core = subprocess.Popen(['roscore', '-p', str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for mode in ('none', 'window', 'gui'):
            results[f'in_process_{mode}'] = bench_in_process(mode, 5.0)
        import rosgraph
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online() and time.monotonic() < deadline:
            time.sleep(0.2)
        import rospy
        rospy.init_node('bench_window', disable_signals=True)
        for driver in ('jaco', 'kinova'):
            for gui in (False, True):
                results[f'node_{driver}_{"window" if gui else "headless"}'] = bench_node(
                    rospy, driver, arguments.seconds, gui, display)
        results['warning'] = bench_warning(rospy)
    finally:
        core.terminate()
        core.wait(20)
        screen.terminate()
        screen.wait(10)
    results['machine']['load_average_after'] = os.getloadavg()
    print('flat out, in-process, place_in_bowl (x real time): '
          + ', '.join(f'{mode} {results[f"in_process_{mode}"]["speed_x_real_time"]:.2f}'
                      for mode in ('none', 'window', 'gui'))
          + '  (gui: PyBullet\'s GUI mode in the simulating process, as before; window: now)')
    for driver in ('jaco', 'kinova'):
        for kind in ('headless', 'window'):
            node = results[f'node_{driver}_{kind}']
            print(f'node {driver:6s} {kind:8s}: tool pose {node["tool_pose_hz"]:6.1f} Hz of '
                  f'{node["driver_rate_hz"]:.0f} ({node["tool_pose_hz"] / node["driver_rate_hz"]:.3f}; '
                  f'{node["received_hz"]:.1f} received), '
                  f'longest gap {node["longest_gap_s"] * 1000:.0f} ms, '
                  f'CPU {node["cpu_percent_with_window_process"]:.0f}%, {node["warnings"]} falling-behind warnings')
    warning = results['warning']
    print(f'real_time_factor 20: warned {warning["latency_s"]:.2f} s after the first /clock tick: '
          f'"{warning["message"]}"')
    print(f'load average {results["machine"]["load_average_before"][0]:.2f} before, '
          f'{results["machine"]["load_average_after"][0]:.2f} after, on {os.cpu_count()} CPUs')
    write_figures(arguments.output, results, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
