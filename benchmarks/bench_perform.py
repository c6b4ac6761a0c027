#!/usr/bin/env python3
"""Performing learned primitives on the simulator: recognised as asked, tracked, refused for reach.

Everything runs in-process: ``MicoSimulation`` stepped by a ``SimulatedArm``
(the 2016 driver's 40 Hz command and status rates), primitives learned from
``data/default_demonstrations.csv`` (what ``perform.launch`` uses), and a
classifier trained only on the real demonstrations (``../shared/data/real``,
the group recordings left out). Parts:

* singles: ``--count`` performances of each primitive, each from a start
  pose drawn as the scripted demonstrator draws them (``plans.plan_start``):
  share recognised as the requested label, tracking error (tool position
  against the plan at each driver report: median, max), for ``nearest``
  and, on ``--count-all`` starts, for ``all``;
* chains: ``--chains`` goals of 3 different primitives in random order,
  recorded as one recording and segmented as ``classify_action -g`` does:
  share whose label sequence is the requested one;
* one after another: ``--sequence`` random primitives, each from wherever
  the one before left the arm: share refused for reach.

Run inside the project's environment: ``./env.sh python benchmarks/bench_perform.py``
(``make bench`` does; ``BENCH=perform make bench`` runs only this one).
Simulated time, so the figures do not depend on the machine's load.
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import sys
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
REAL = os.path.join(ROOT, '..', 'shared', 'data', 'real')
LABELS = ('lift', 'push', 'sweep', 'grasp')


def setting_up(source: str):
    from lfd_actions.arm.scene import connect
    from lfd_actions.arm.simulation import MicoSimulation
    from lfd_actions.classify.classifier import KNeighborsDTW
    from lfd_actions.dataset import read_dataset, read_datasets
    from lfd_actions.perform.library import Library
    from lfd_actions.perform.simulated import DemonstratorView, SimulatedArm
    files = sorted(f for f in glob.glob(os.path.join(REAL, '*.csv')) if 'group' not in os.path.basename(f))
    if not files:
        sys.exit(f'bench_perform: no real demonstrations in {REAL}')
    classifier = KNeighborsDTW().fit(read_datasets(files).demonstrations)
    library = Library(read_dataset(source).demonstrations, source)
    sim = MicoSimulation(connect(), os.path.join(ROOT, 'urdf', 'mico.urdf'))
    arm = SimulatedArm(sim)
    return classifier, library, arm, DemonstratorView(arm)


def perform_recorded(performer, arm, labels):
    from lfd_actions.perform.performer import Request
    arm.recorder.start()
    outcomes = performer.perform(arm, [Request(label) for label in labels])
    arm.wait_until(arm.now() + 0.1)
    try:
        demo = arm.recorder.finish('|'.join(labels))
    except ValueError:
        demo = None
    return outcomes, demo


def singles(classifier, library, arm, view, count: int, mode: str, seed: int) -> dict:
    from lfd_actions.arm import demonstrator, plans
    from lfd_actions.perform.performer import Options, Performer
    performer = Performer(library, Options(mode=mode))
    rng = np.random.default_rng(seed)
    table = {}
    errors, angle_errors = [], []
    for label in LABELS:
        right = refused = 0
        label_errors = []
        for _ in range(count):
            demonstrator.get_ready(view, *plans.plan_start(label, rng))
            outcomes, demo = perform_recorded(performer, arm, [label])
            outcome = outcomes[0]
            if not outcome.success:
                refused += 1
                continue
            right += classifier.predict([demo])[0] == label
            label_errors.extend(outcome.tracking.errors)
            angle_errors.extend(outcome.tracking.angle_errors)
        errors.extend(label_errors)
        table[label] = {'count': count, 'recognised': right / count, 'refused': refused / count,
                        'error_median_mm': 1000 * float(np.median(label_errors)) if label_errors else None,
                        'error_max_mm': 1000 * float(np.max(label_errors)) if label_errors else None}
    total = sum(entry['recognised'] * count for entry in table.values())
    return {'mode': mode, 'per_label': table, 'recognised': total / (count * len(LABELS)),
            'error_median_mm': 1000 * float(np.median(errors)), 'error_max_mm': 1000 * float(np.max(errors)),
            'error_rms_mm': 1000 * float(np.sqrt(np.mean(np.square(errors)))),
            'angle_error_max_deg': float(np.degrees(np.max(angle_errors)))}


def chains(classifier, library, arm, view, count: int, seed: int) -> dict:
    from lfd_actions.arm import demonstrator, plans
    from lfd_actions.perform.performer import Performer
    from lfd_actions.segment.segmentation import segment_and_classify
    performer = Performer(library)
    rng = np.random.default_rng(seed)
    right = 0
    examples = []
    for _ in range(count):
        labels = [str(label) for label in rng.permutation(LABELS)[:3]]
        demonstrator.get_ready(view, *plans.plan_start(labels, rng))
        outcomes, demo = perform_recorded(performer, arm, labels)
        found = segment_and_classify(classifier, demo).labels if demo is not None else []
        right += found == labels
        examples.append({'requested': labels, 'segmented': found,
                         'performed': [o.success for o in outcomes]})
    return {'count': count, 'sequence_right': right / count, 'examples': examples}


def sequence(library, arm, view, count: int, seed: int) -> dict:
    from lfd_actions.arm import demonstrator, plans
    from lfd_actions.perform.performer import Performer, Request
    performer = Performer(library)
    rng = np.random.default_rng(seed)
    demonstrator.get_ready(view, *plans.plan_start('lift', rng))
    refused, reasons, scaled = 0, [], 0
    for _ in range(count):
        label = str(rng.choice(LABELS))
        outcome = performer.perform(arm, [Request(label)])[0]
        if not outcome.success:
            refused += 1
            reasons.append(f'{label}: {outcome.message}')
        elif outcome.plan.scale < 1.0:
            scaled += 1
    return {'count': count, 'refused': refused / count, 'scaled': scaled / count, 'reasons': reasons}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--count', type=int, default=40, help='performances of each primitive')
    parser.add_argument('--count-all', type=int, default=10, help='of each, for mode all')
    parser.add_argument('--chains', type=int, default=20)
    parser.add_argument('--sequence', type=int, default=60)
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--source', default=os.path.join(ROOT, 'data', 'default_demonstrations.csv'))
    parser.add_argument('--output', help='write the figures as JSON')
    args = parser.parse_args()
    started = time.perf_counter()
    classifier, library, arm, view = setting_up(args.source)
    figures = {'date': time.strftime('%Y-%m-%d'), 'source': os.path.relpath(args.source, ROOT)}
    figures['nearest'] = singles(classifier, library, arm, view, args.count, 'nearest', args.seed)
    if args.count_all:
        figures['all'] = singles(classifier, library, arm, view, args.count_all, 'all', args.seed)
    if args.chains:
        figures['chains'] = chains(classifier, library, arm, view, args.chains, args.seed)
    if args.sequence:
        figures['sequence'] = sequence(library, arm, view, args.sequence, args.seed)
    figures['wall_seconds'] = time.perf_counter() - started
    print(f'perform benchmark ({figures["date"]}), primitives from {figures["source"]}, '
          'classifier trained on ../shared/data/real only')
    for mode in ('nearest', 'all'):
        if mode not in figures:
            continue
        entry = figures[mode]
        print(f'  {mode:8} recognised {100 * entry["recognised"]:.1f}%  tracking median '
              f'{entry["error_median_mm"]:.2f} mm, max {entry["error_max_mm"]:.1f} mm, rms '
              f'{entry["error_rms_mm"]:.2f} mm, orientation max {entry["angle_error_max_deg"]:.2f} deg')
        for label, row in entry['per_label'].items():
            print(f'    {label:6} {row["count"]:3d}: recognised {100 * row["recognised"]:5.1f}%  refused '
                  f'{100 * row["refused"]:4.1f}%  median {row["error_median_mm"] or 0:.2f} mm  '
                  f'max {row["error_max_mm"] or 0:.1f} mm')
    if 'chains' in figures:
        print(f'  chains of 3: {100 * figures["chains"]["sequence_right"]:.0f}% segmented as requested '
              f'({figures["chains"]["count"]})')
    if 'sequence' in figures:
        entry = figures['sequence']
        print(f'  one after another: {100 * entry["refused"]:.1f}% refused for reach, '
              f'{100 * entry["scaled"]:.1f}% scaled down ({entry["count"]})')
        for reason in entry['reasons']:
            print(f'    {reason}')
    print(f'  wall time {figures["wall_seconds"]:.0f} s')
    if args.output:
        with open(args.output, 'w', encoding='utf-8') as handle:
            json.dump(figures, handle, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
