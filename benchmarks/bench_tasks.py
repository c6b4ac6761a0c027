#!/usr/bin/env python3
"""Tasks taught by demonstration: one or three demonstrations through the pad, then layouts no demonstration saw.

Everything runs in-process, without ROS, on simulated time as fast as the
physics steps (``lfd_actions.task.simulated``). For ``place_in_bowl`` and
``stack_three``:

1. the scripted operator does the task through the pad (Xbox layout, the
   teleop core, the simulated arm: the study's in-process session), recorded
   as the recorder records it, objects too: once on the task's own scene
   (seed 0), and three times on layouts at spread 0.08 (seeds 1000..);
2. ``learn_task``'s logic learns a program from the one demonstration, from
   the three, and, as the baseline, the one demonstration replayed in the
   base frame (every goal where the demonstration's hand was);
3. each program is performed on ``--layouts`` layouts drawn at each spread
   (seeds 300.., none a demonstration's), judged by the study's detector and
   timed as the study times any operator (first motion to success); the
   scripted operator does the same layouts at spread 0.06 through the pad,
   for its time.

The method's thresholds were chosen on layouts of seeds 100..119 (the
development fold, ``--layout-seed 100``); the figures reported are on 300..

Targets (docs/benchmarks.md): from one demonstration at spread 0.06,
place_in_bowl >= 95% and stack_three >= 85%; from three at 0.08, >= 95%
both; the program's median time at most the operator's. ``--jobs`` processes
share the trials. Run inside the project's environment:
``./env.sh python benchmarks/bench_tasks.py --jobs 2`` (``BENCH=tasks make
bench`` runs only this one).
"""
from __future__ import annotations

import argparse
import multiprocessing
import os
import statistics
import sys
import time
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
TASKS = ('place_in_bowl', 'stack_three')
TARGETS = {('one', 0.06, 'place_in_bowl'): 0.95, ('one', 0.06, 'stack_three'): 0.85,
           ('three', 0.08, 'place_in_bowl'): 0.95, ('three', 0.08, 'stack_three'): 0.95}
SPREADS = {'one': (0.04, 0.06, 0.08), 'base': (0.04, 0.06, 0.08), 'three': (0.04, 0.08), 'operator': (0.06,)}
DEMO_SPREAD = 0.08
DEMO_SEEDS = 1000
LAYOUT_SEEDS = 300  # the reported fold (100..: the development fold the method was tuned on)


def _setup():
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    from lfd_actions.dataset import read_dataset
    from lfd_actions.perform.library import Library
    default = read_dataset(os.path.join(ROOT, 'data', 'default_demonstrations.csv')).demonstrations
    return default, Library(default)


def _scene_task(name: str, spread: float, seed: int):
    import dataclasses
    from lfd_actions.study.tasks import spread_scene, task
    chosen = task(name)
    return dataclasses.replace(chosen, scene=spread_scene(chosen, spread, seed))


def demonstrations(name: str) -> dict:
    """The task's demonstrations: one on its own scene, three on spread layouts (the operator's successes)."""
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.task.simulated import demonstrate
    from lfd_actions.teleop.joy_layout import load_layout
    layout = load_layout(os.path.join(ROOT, 'config', 'xbox360.config.yaml'))
    urdf = os.path.join(ROOT, 'urdf', 'mico.urdf')
    client = connect()
    found = {'one': [], 'three': [], 'seconds': []}
    try:
        result, demo = demonstrate(client, urdf, _scene_task(name, 0.0, 0), layout, 0)
        if not result.outcome.success:
            raise SystemExit(f'bench_tasks: the scripted operator failed {name} on its own scene')
        found['one'].append(demo)
        found['seconds'].append(result.outcome.seconds)
        seed = DEMO_SEEDS
        while len(found['three']) < 3 and seed < DEMO_SEEDS + 10:
            result, demo = demonstrate(client, urdf, _scene_task(name, DEMO_SPREAD, seed), layout, seed)
            if result.outcome.success:
                found['three'].append(demo)
                found['seconds'].append(result.outcome.seconds)
            seed += 1
    finally:
        disconnect(client)
    return found


def run_trials(job) -> list:
    """One job: (task, kind, spread, seeds, program or None for the operator)."""
    name, kind, spread, seeds, program = job
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.study.session import run_session
    from lfd_actions.task.simulated import perform_trial
    from lfd_actions.teleop.joy_layout import load_layout
    _, library = _setup()
    urdf = os.path.join(ROOT, 'urdf', 'mico.urdf')
    layout = load_layout(os.path.join(ROOT, 'config', 'xbox360.config.yaml'))
    rows = []
    for seed in seeds:
        chosen = _scene_task(name, spread, seed)
        client = connect()
        started = time.process_time()
        try:
            if program is None:
                result = run_session(client, urdf, chosen, layout, 'scripted', seed=seed, time_limit=120.0)
                outcome, verdict, failed = result.outcome, result.verdict, '; '.join(result.operator_log)
            else:
                trial = perform_trial(client, urdf, chosen, seed, program, library)
                outcome, verdict = trial.outcome, trial.verdict
                failed = next((f'step {s.index + 1} ({s.label} to {s.frame}): {s.message}'
                               for s in trial.steps if not s.success), '')
        finally:
            disconnect(client)
        rows.append({'task': name, 'kind': kind, 'spread': spread, 'seed': seed, 'success': outcome.success,
                     'seconds': outcome.seconds, 'verdict': verdict, 'failed_step': failed,
                     'cpu_s': time.process_time() - started})
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--layouts', type=int, default=20, help='layouts per spread (default 20)')
    parser.add_argument('--tasks', nargs='+', default=list(TASKS), choices=TASKS)
    parser.add_argument('--jobs', type=int, default=2)
    parser.add_argument('--layout-seed', type=int, default=LAYOUT_SEEDS,
                        help=f'the first layout\'s seed (default {LAYOUT_SEEDS}; 100: the development fold)')
    parser.add_argument('--output', help='write the figures as JSON here')
    arguments = parser.parse_args(argv)
    wall = time.monotonic()
    default, _ = _setup()
    from lfd_actions.classify.classifier import KNeighborsDTW
    from lfd_actions.task.learning import learn_program
    from lfd_actions.task.program import dump_program
    classifier = KNeighborsDTW().fit(default)
    jobs, programs, demo_seconds = [], {}, {}
    for name in arguments.tasks:
        found = demonstrations(name)
        demo_seconds[name] = found['seconds']
        programs[(name, 'one')] = learn_program(found['one'], classifier, name).program
        programs[(name, 'base')] = learn_program(found['one'], classifier, name, frames='base').program
        programs[(name, 'three')] = learn_program(found['three'], classifier, name).program
        for kind, spreads in SPREADS.items():
            for spread in spreads:
                seeds = list(range(arguments.layout_seed, arguments.layout_seed + arguments.layouts))
                for chunk in (seeds[i::arguments.jobs] for i in range(arguments.jobs)):
                    jobs.append((name, kind, spread, chunk, programs.get((name, kind))))
    learned = time.monotonic() - wall
    with multiprocessing.get_context('spawn').Pool(arguments.jobs) as pool:
        rows = [row for part in pool.map(run_trials, jobs, chunksize=1) for row in part]
    results = {'machine': {'cpus': os.cpu_count(), 'load_average': os.getloadavg()}, 'rows': rows,
               'demonstration_seconds': demo_seconds, 'table': {}}
    print(f'{"task":14s} {"program":26s} {"spread":>6s} {"done":>7s} {"median s":>9s}')
    names = {'one': 'one demonstration', 'three': 'three demonstrations', 'base': 'one, replayed in base frame',
             'operator': 'scripted operator (pad)'}
    met = True
    for name in arguments.tasks:
        for kind, spreads in SPREADS.items():
            for spread in spreads:
                mine = [r for r in rows if (r['task'], r['kind'], r['spread']) == (name, kind, spread)]
                done = [r for r in mine if r['success']]
                median = statistics.median(r['seconds'] for r in done) if done else None
                key = f'{name}/{kind}/{spread:g}'
                results['table'][key] = {'done': len(done), 'trials': len(mine), 'median_seconds': median}
                print(f'{name:14s} {names[kind]:26s} {spread:6.2f} {len(done):3d}/{len(mine):<3d} '
                      f'{"-" if median is None else f"{median:9.2f}"}')
                for failed in (r for r in mine if not r['success'] and kind != 'base'):
                    print(f'    seed {failed["seed"]}: {failed["verdict"]}; {failed["failed_step"]}')
                target = TARGETS.get((kind, spread, name))
                if target is not None and len(done) < target * len(mine):
                    met = False
        program = results['table'][f'{name}/one/0.06']['median_seconds']
        operator = results['table'][f'{name}/operator/0.06']['median_seconds']
        faster = program is not None and operator is not None and program <= operator
        met = met and faster
        ratio = f'{program / operator:.2f}' if program and operator else '-'
        print(f'{name}: the program (one demonstration) takes {ratio} of the operator\'s median time at 0.06')
        results['programs'] = results.get('programs', {})
        results['programs'][name] = dump_program(programs[(name, 'one')])
    elapsed = time.monotonic() - wall
    print(f'targets: {"met" if met else "MISSED"}; {len(rows)} trials, wall time {elapsed:.0f} s '
          f'({learned:.0f} s demonstrating and learning), {arguments.jobs} jobs, load average '
          f'{os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs')
    results['wall_seconds'] = elapsed
    write_figures(arguments.output, results, indent=2)
    return 0 if met else 1


if __name__ == '__main__':
    sys.exit(main())
