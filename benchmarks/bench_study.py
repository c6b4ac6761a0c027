#!/usr/bin/env python3
"""The study's harness: the scripted operator through the pad, on ten seeded scenes of each task.

Each trial runs in-process (``lfd_actions.study.session``): the scripted
operator's Joy readings go through the teleop core into the simulated arm,
and the task's detector decides, on simulated time. For ``place_in_bowl``
(target: at least 9 of 10 done) and ``stack_three`` (at least 8 of 10) with
both layouts, the Xbox pad's and the Kinova joystick's mode-switching
scheme, and with nobody at the pad (never done). The rows go to a trials
file, with each seed as a "participant", and ``study_report`` reads it back:
the report of a study whose participants are one scripted operator.
``./env.sh python benchmarks/bench_study.py`` (make bench runs it).
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
TARGETS = {'place_in_bowl': 9, 'stack_three': 8}
LAYOUTS = ('xbox360', 'kinova_joystick')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seeds', type=int, default=10)
    parser.add_argument('--none-seconds', type=float, default=30.0, help='time limit of the trials with nobody')
    parser.add_argument('--output', help='write the figures as JSON here')
    arguments = parser.parse_args(argv)
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.study.report import summarize, text
    from lfd_actions.study.session import run_session
    from lfd_actions.study.tasks import task
    from lfd_actions.study.trials_file import TrialRow, append_row, read_rows
    from lfd_actions.teleop.joy_layout import load_layout
    urdf = os.path.join(ROOT, 'urdf', 'mico.urdf')
    results = {'machine': {'cpus': os.cpu_count(), 'load_average': os.getloadavg()}, 'trials': []}
    folder = tempfile.mkdtemp(prefix='bench_study.')
    trials_file = os.path.join(folder, 'trials.csv')
    runs = [(name, layout, 'scripted', 300.0) for name in TARGETS for layout in LAYOUTS]
    runs += [('place_in_bowl', 'xbox360', 'none', arguments.none_seconds)]
    for name, layout_name, operator, limit in runs:
        layout = load_layout(os.path.join(ROOT, 'config', f'{layout_name}.config.yaml'))
        for seed in range(arguments.seeds):
            client = connect()
            started = time.process_time()
            try:
                result = run_session(client, urdf, task(name), layout, operator, seed=seed, time_limit=limit)
            finally:
                disconnect(client)
            outcome = result.outcome
            results['trials'].append({'task': name, 'layout': layout_name, 'operator': operator, 'seed': seed,
                                      'success': outcome.success, 'seconds': outcome.seconds,
                                      'grasps': result.grasps, 'mode_changes': result.mode_changes,
                                      'path_length_m': result.path_length, 'sim_s': result.sim_seconds,
                                      'cpu_s': time.process_time() - started, 'verdict': result.verdict,
                                      'log': result.operator_log})
            if operator == 'scripted':
                append_row(trials_file, TrialRow(f'S{seed:02d}', layout_name, name, 1, outcome.seconds,
                                                 outcome.success, {'operator': operator, 'seed': seed}))
    table = {}
    for name, layout_name, operator, _ in runs:
        mine = [t for t in results['trials']
                if (t['task'], t['layout'], t['operator']) == (name, layout_name, operator)]
        done = [t for t in mine if t['success']]
        key = f'{name}/{layout_name}/{operator}'
        table[key] = {'done': len(done), 'trials': len(mine),
                      'mean_seconds': sum(t['seconds'] for t in done) / len(done) if done else None,
                      'mean_mode_changes': sum(t['mode_changes'] for t in mine) / len(mine),
                      'cpu_s_per_trial': sum(t['cpu_s'] for t in mine) / len(mine)}
        figures = table[key]
        mean = '-' if figures['mean_seconds'] is None else f'{figures["mean_seconds"]:.1f} s'
        print(f'{key:40s}: {figures["done"]}/{figures["trials"]} done, mean {mean} (simulated), '
              f'{figures["mean_mode_changes"]:.1f} mode changes, {figures["cpu_s_per_trial"]:.2f} CPU s per trial')
        for failed in (t for t in mine if not t['success'] and operator == 'scripted'):
            print(f'  seed {failed["seed"]}: {failed["verdict"]}; {"; ".join(failed["log"])}')
    results['table'] = table
    met = all(table[f'{name}/xbox360/scripted']['done'] >= target * arguments.seeds / 10
              for name, target in TARGETS.items())
    never = table['place_in_bowl/xbox360/none']['done'] == 0
    print(f'targets: place_in_bowl >= 9/10, stack_three >= 8/10 through the pad (xbox360): '
          f'{"met" if met else "MISSED"}; operator none never done: {"met" if never else "MISSED"}')
    rows, _ = read_rows(trials_file)
    report = summarize(rows)
    results['report'] = report
    print('\nstudy_report on these trials (each seed a participant):')
    print(text(report))
    print(f'\nload average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs')
    write_figures(arguments.output, results, indent=2)
    return 0 if met and never else 1


if __name__ == '__main__':
    sys.exit(main())
