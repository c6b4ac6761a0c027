#!/usr/bin/env python3
"""The simulated hand's grasp: twenty seeded pick, lift, carry and place trials (target: 19 hold).

Each trial (``lfd_actions.study.grasp_trials``) draws a block of 4 to 6 cm
and two places on the table from its seed, picks the block up, lifts, pushes
and sweeps it at full speed (0.2 m/s) and puts it down. It runs them with the
grasp constraint (the simulator's default) and, side by side, with the
fingers' friction alone, and prints how many held, how far the blocks
slipped in the hand and landed from their place, and the CPU each took.
``./env.sh python benchmarks/bench_grasp.py`` (make bench runs it).
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
TARGET = 19


def run(grasp_constraint: bool, seeds) -> list:
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.arm.simulation import MicoSimulation
    from lfd_actions.study.grasp_trials import draw_trial, grasp_scene, run_grasp_trial
    outcomes = []
    for seed in seeds:
        trial = draw_trial(seed)
        client = connect()
        started = time.process_time()
        try:
            sim = MicoSimulation(client, os.path.join(ROOT, 'urdf', 'mico.urdf'), scene=grasp_scene(trial),
                                 seed=seed, grasp_constraint=grasp_constraint)
            outcome = run_grasp_trial(sim, trial)
        finally:
            disconnect(client)
        outcomes.append({'seed': seed, 'size_m': trial.size, 'success': outcome.success,
                         'grasped': outcome.grasped, 'held': outcome.held, 'placed': outcome.placed,
                         'slip_m': outcome.slip, 'miss_m': outcome.miss if outcome.miss != float('inf') else None,
                         'sim_s': outcome.sim_seconds, 'cpu_s': time.process_time() - started,
                         'notes': outcome.notes})
    return outcomes


def summary(outcomes: list) -> dict:
    held = [o for o in outcomes if o['success']]
    return {'trials': len(outcomes), 'held_and_placed': len(held),
            'max_slip_mm': 1000 * max(o['slip_m'] for o in outcomes),
            'median_miss_mm': 1000 * statistics.median(o['miss_m'] for o in outcomes if o['miss_m'] is not None)
            if any(o['miss_m'] is not None for o in outcomes) else None,
            'cpu_s_per_trial': statistics.fmean(o['cpu_s'] for o in outcomes),
            'sim_s_per_trial': statistics.fmean(o['sim_s'] for o in outcomes)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=20)
    parser.add_argument('--output', help='write the figures as JSON here')
    arguments = parser.parse_args(argv)
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    seeds = range(arguments.trials)
    results = {'machine': {'cpus': os.cpu_count(), 'load_average': os.getloadavg()},
               'constraint': run(True, seeds), 'friction_only': run(False, seeds)}
    for name in ('constraint', 'friction_only'):
        figures = summary(results[name])
        results[f'{name}_summary'] = figures
        print(f'{name:14s}: {figures["held_and_placed"]}/{figures["trials"]} held and placed; slip at most '
              f'{figures["max_slip_mm"]:.1f} mm; median miss {figures["median_miss_mm"]:.1f} mm; '
              f'{figures["cpu_s_per_trial"]:.2f} CPU s per trial ({figures["sim_s_per_trial"]:.1f} s simulated)')
        for outcome in results[name]:
            if not outcome['success']:
                print(f'  seed {outcome["seed"]} ({outcome["size_m"] * 100:.1f} cm): {"; ".join(outcome["notes"])}')
    met = results['constraint_summary']['held_and_placed'] >= min(TARGET, arguments.trials)
    print(f'target: at least {TARGET} of 20 hold with the grasp as simulated: {"met" if met else "MISSED"}')
    print(f'load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs')
    write_figures(arguments.output, results, indent=2)
    return 0 if met else 1


if __name__ == '__main__':
    sys.exit(main())
