#!/usr/bin/env python3
"""Moving the tool along each axis from home: how far, and how far off its line after the last command.

In-process (``MicoSimulation``), 1 s of 0.1 m/s along +-x, +-y, +-z from the
home pose, commands at 40 Hz as the lab's pad sent them, then 0.6 s without:
the travel along the axis (the driver carries on for 0.25 s after the last
command), and how far the tool went across the axis in the 0.3 s after the
last command (the drift a person sees "after stopping"). Side by side:

* ``before``: Kinova's documented joint speed limits (36 and 48 deg/s) and
  plain least squares with a joint locked at its limit (what the simulator
  did);
* ``now``: the real arm's joint speeds (60 and 63 deg/s) and the line kept
  at a limit (``kinematics.damped_least_squares(keep_line=True)``).

Prints a table; ``--output`` writes the figures as JSON. ``./env.sh python
benchmarks/bench_directions.py`` (make bench runs it). Deterministic: the
same figures on any machine.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
DIRECTIONS = {'+x': (1, 0, 0), '-x': (-1, 0, 0), '+y': (0, 1, 0), '-y': (0, -1, 0), '+z': (0, 0, 1),
              '-z': (0, 0, -1)}


def move(direction, speed=0.1, seconds=1.0) -> dict:
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.arm.simulation import MicoSimulation
    client = connect()
    sim = MicoSimulation(client, os.path.join(ROOT, 'urdf', 'mico.urdf'))
    axis = np.asarray(direction, dtype=float)
    start = sim.state.tool_position.copy()
    steps = int(round(0.025 / sim.time_step))
    for _ in range(int(round(seconds / 0.025))):
        sim.command_twist(axis * speed, (0.0, 0.0, 0.0))
        sim.step(steps)
    at_last = sim.state.tool_position.copy()
    off = 0.0
    for _ in range(int(round(0.6 / sim.time_step))):
        sim.step()
        if sim.time - seconds <= 0.3 + 1e-9:
            moved = sim.state.tool_position - at_last
            off = max(off, float(np.linalg.norm(moved - axis * (moved @ axis))))
    end = sim.state.tool_position - start
    disconnect(client)
    return {'travel_m': float(end @ axis), 'travel_at_last_command_m': float((at_last - start) @ axis),
            'off_the_line_after_last_command_m': off}


def run(before: bool) -> dict:
    from lfd_actions.arm import kinematics as kin
    limits, solver = kin.MAX_JOINT_SPEED.copy(), kin.damped_least_squares
    try:
        if before:
            kin.MAX_JOINT_SPEED[:] = np.radians([36.0, 36.0, 36.0, 48.0, 48.0, 48.0])
            kin.damped_least_squares = lambda jac, twist, *a, keep_line=False, **k: solver(jac, twist, *a, **k)
        return {name: move(direction) for name, direction in DIRECTIONS.items()}
    finally:
        kin.MAX_JOINT_SPEED[:] = limits
        kin.damped_least_squares = solver


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output', help='write the figures as JSON here')
    arguments = parser.parse_args(argv)
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    results = {'before': run(True), 'now': run(False)}
    print('1 s of 0.1 m/s from home: travel (m, with the 0.25 s after) / off the line in the 0.3 s after '
          'the last command (mm)')
    print('        ' + ''.join(f'{name:>16s}' for name in DIRECTIONS))
    for kind in ('before', 'now'):
        cells = [f'{r["travel_m"]:.3f} / {1000 * r["off_the_line_after_last_command_m"]:4.1f}'
                 for r in results[kind].values()]
        print(f'{kind:8s}' + ''.join(f'{c:>16s}' for c in cells))
    for kind in ('before', 'now'):
        travels = {n: r['travel_m'] for n, r in results[kind].items()}
        others = min(v for n, v in travels.items() if n != '-x')
        print(f'{kind}: -x travels {travels["-x"] / others:.2f} of the shortest other direction')
    write_figures(arguments.output, results, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
