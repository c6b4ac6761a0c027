#!/usr/bin/env python3
"""Performing learned primitives on the simulator: recognised as asked, tracked, refused for reach.

Everything runs in-process, without ROS, as fast as the physics steps:
``MicoSimulation`` stepped by a ``SimulatedArm`` (the 2016 driver's 40 Hz
command and status rates, the pose as old as the last report), primitives
learned from ``data/default_demonstrations.csv`` (what ``perform.launch``
uses), planned and tracked by the same ``Performer`` the ``perform_action``
server runs, and a classifier trained only on the real demonstrations
(``../shared/data/real``, the group recordings left out). Parts:

* singles: ``--count`` performances of each primitive, each from a start
  pose drawn as the scripted demonstrator draws them (``plans.plan_start``):
  share recognised as the requested label, tracking error (tool position
  against the plan at each driver report: median, max), for ``nearest``
  and, on ``--count-all`` starts, for ``all``;
* chains: ``--chains`` goals of 3 different primitives in random order,
  recorded as one recording and segmented as ``classify_action -g`` does,
  each run of primitives between repositionings on its own, as
  ``perform_action`` names a goal (and, beside it, the whole recording with
  the moves left in): share whose label sequence is the requested one;
* one after another: ``--sequence`` random primitives, each from wherever
  the one before left the arm: share refused, by tens, and where the tool
  was at each refusal; share of the performed ones the classifier names as
  requested (each primitive's own part of the recording, its repositioning
  left out); how many were performed after a repositioning, how far the
  hand moved, and the tracking of the primitives and of the moves. Each
  ``--max-reposition`` (m; 0: never) runs the same requests from the same
  start, side by side;
* grasps: ``--grasps`` goals ``[grasp, lift]`` with a block at the hand
  (pointing down, open, over a block placed as ``study.grasp_trials`` draws
  it; ``perform_grasps.py``): held when it is in the hand at the end, having
  risen with it.

The parts run as independent tasks (each its own simulator and seed), in
``--jobs`` processes. Run inside the project's environment:
``./env.sh python benchmarks/bench_perform.py --jobs 2`` (``BENCH=perform
make bench`` runs only this one). Simulated time: the figures do not depend
on the machine's load, only the wall time does.
"""
from __future__ import annotations

import argparse
import glob
import multiprocessing
import os
import sys
import time

import numpy as np
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
REAL = os.path.join(ROOT, '..', 'shared', 'data', 'real')
LABELS = ('lift', 'push', 'sweep', 'grasp')
CHAINS_PER_TASK = 10


def setting_up(source: str):
    from lfd_actions.arm.scene import connect
    from lfd_actions.arm.simulation import MicoSimulation
    from lfd_actions.classify.classifier import KNeighborsDTW
    from lfd_actions.dataset import read_dataset, read_datasets
    from lfd_actions.perform.library import Library
    from lfd_actions.perform.simulated import DemonstratorView, SimulatedArm
    files = sorted(f for f in glob.glob(os.path.join(REAL, '*.csv')) if 'group' not in os.path.basename(f))
    if not files:
        raise SystemExit(f'bench_perform: no real demonstrations in {REAL}')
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


def singles(setting, label: str, count: int, mode: str, rng) -> dict:
    from lfd_actions.arm import demonstrator, plans
    from lfd_actions.perform.performer import Options, Performer
    classifier, library, arm, view = setting
    performer = Performer(library, Options(mode=mode))
    right = refused = 0
    errors, angle_errors = [], []
    for _ in range(count):
        demonstrator.get_ready(view, *plans.plan_start(label, rng))
        outcomes, demo = perform_recorded(performer, arm, [label])
        outcome = outcomes[0]
        if not outcome.success:
            refused += 1
            continue
        right += int(classifier.predict([demo])[0] == label)
        errors.extend(outcome.tracking.errors)
        angle_errors.extend(outcome.tracking.angle_errors)
    return {'count': count, 'right': right, 'refused': refused, 'errors': errors,
            'angle_errors': angle_errors}


def chains(setting, count: int, rng) -> dict:
    """Chains of 3 in one goal, segmented as ``perform_action`` names a goal: each run of primitives between
    repositionings on its own (``performed``, the moves left out); and the whole recording, moves and all."""
    from lfd_actions.arm import demonstrator, plans
    from lfd_actions.perform.performer import Performer, stretches
    from lfd_actions.segment.segmentation import segment_and_classify
    classifier, library, arm, view = setting
    performer = Performer(library)
    examples = []
    for _ in range(count):
        labels = [str(label) for label in rng.permutation(LABELS)[:3]]
        demonstrator.get_ready(view, *plans.plan_start(labels, rng))
        outcomes, demo = perform_recorded(performer, arm, labels)
        done = [o for o in outcomes if o.success]
        found, whole = [], []
        if demo is not None and done:
            for run in stretches([o.reposition is not None for o in done]):
                begin = int(np.searchsorted(demo.times, done[run[0]].start, 'left'))
                end = int(np.searchsorted(demo.times, done[run[-1]].end, 'right'))
                found.extend(segment_and_classify(classifier, demo.sliced(begin, end)).labels)
            whole = list(segment_and_classify(classifier, demo).labels)
        examples.append({'requested': labels, 'segmented': found, 'whole': whole,
                         'performed': [o.success for o in outcomes],
                         'repositioned': [o.reposition is not None for o in outcomes]})
    return {'examples': examples}


def sequence(setting, count: int, rng, reach: float, checked: bool, max_reposition: float) -> dict:
    """``count`` random primitives one after another; with ``checked`` false the kinematic check
    only says what it would refuse, and the plan is performed anyway (how far off it ends)."""
    from lfd_actions.arm import demonstrator, plans
    from lfd_actions.arm import kinematics as kin
    from lfd_actions.perform import library as library_module
    from lfd_actions.perform.performer import Options, Performer, Request
    from lfd_actions.perform.primitive import Workspace, kinematic_check
    classifier, library, arm, view = setting
    performer = Performer(library, Options(workspace=Workspace(reach=reach), max_reposition=max_reposition))
    verdicts = []

    def unchecked(plan, joints):
        verdicts.append(kinematic_check(plan, joints))
        return ''

    demonstrator.get_ready(view, *plans.plan_start('lift', rng))
    steps = []
    try:
        if not checked:
            library_module.kinematic_check = unchecked
        for _ in range(count):
            label = str(rng.choice(LABELS))
            _, position, _ = arm.pose()
            verdicts.clear()
            arm.recorder.start()
            outcome = performer.perform(arm, [Request(label)])[0]
            arm.wait_until(arm.now() + 0.1)
            recognized = ''
            if outcome.success:
                demo = arm.recorder.finish(label)
                part = demo.sliced(int(np.searchsorted(demo.times, outcome.start, 'left')),
                                   int(np.searchsorted(demo.times, outcome.end, 'right')), label)
                recognized = str(classifier.predict([part])[0])
            else:
                arm.recorder.stop()
            moved = outcome.reposition
            step = {'label': label, 'success': outcome.success, 'message': outcome.message,
                    'recognized': recognized, 'scale': outcome.plan.scale if outcome.plan else 0.0,
                    'z': float(position[2]), 'radius': float(np.hypot(position[0], position[1])),
                    'from_shoulder': float(np.linalg.norm(position - kin.SHOULDER)),
                    'error_max_mm': 1000 * outcome.tracking_error_max,
                    'repositioned': moved is not None, 'reposition_m': outcome.reposition_distance,
                    'reposition_error_max_mm': 1000 * moved.max if moved is not None else 0.0,
                    'reposition_seconds': max(0.0, moved.end - moved.start) if moved is not None else 0.0}
            if verdicts and verdicts[-1] and outcome.plan is not None:
                step['check_would_refuse'] = True
                step['end_off_mm'] = 1000 * float(np.linalg.norm(outcome.plan.positions[-1] - arm.pose()[1]))
            steps.append(step)
    finally:
        library_module.kinematic_check = kinematic_check
    return {'steps': steps}


def run_task(task) -> dict:
    """One task in a fresh simulator: (kind, name, count, seed list, source)."""
    kind, name, count, seed, source = task
    started = time.perf_counter()
    if kind == 'grasps':
        from perform_grasps import grasps
        result = grasps(count, seed, ROOT)
        result.update(kind=kind, name=name, sim_seconds=result.pop('sim_seconds_own'),
                      wall_seconds=time.perf_counter() - started)
        return result
    rng = np.random.default_rng(seed)
    setting = setting_up(source)
    if kind == 'singles':
        mode, label = name
        result = singles(setting, label, count, mode, rng)
    elif kind == 'chains':
        result = chains(setting, count, rng)
    else:
        result = sequence(setting, count, rng, name[0], name[1], name[3])
    result.update(kind=kind, name=name, sim_seconds=setting[2].now(),
                  wall_seconds=time.perf_counter() - started)
    return result


def tasks_for(args) -> list:
    tasks = []
    for mode, count in (('nearest', args.count), ('all', args.count_all)):
        for index, label in enumerate(LABELS):
            if count:
                tasks.append(('singles', (mode, label), count, [args.seed, 0 if mode == 'nearest' else 1, index],
                              args.source))
    for index, start in enumerate(range(0, args.chains, CHAINS_PER_TASK)):
        tasks.append(('chains', index, min(CHAINS_PER_TASK, args.chains - start), [args.seed, 2, index],
                      args.source))
    for run in range(args.runs if args.sequence else 0):  # each reach: the same requests from the same start
        seed = [args.seed, 3] + ([run] if run else [])
        for reach in args.reach:
            for moving in args.max_reposition:
                tasks.append(('sequence', (reach, True, run, moving), args.sequence, seed, args.source))
        if args.check_off:
            tasks.append(('sequence', (args.reach[0], False, run, args.max_reposition[0]), args.sequence, seed,
                          args.source))
    for index, start in enumerate(range(0, args.grasps, 5)):
        tasks.append(('grasps', index, min(5, args.grasps - start), start, args.source))
    # the longest first, so that the jobs finish together
    return sorted(tasks, key=lambda task: -task[2] * (3 if task[0] == 'chains' else 1))


def merge_singles(results, mode: str) -> dict:
    table, errors, angle_errors = {}, [], []
    right = count = 0
    for label in LABELS:
        entry = next((r for r in results if r['kind'] == 'singles' and r['name'] == (mode, label)), None)
        if entry is None:
            continue
        e = entry['errors']
        table[label] = {'count': entry['count'], 'recognised': entry['right'] / entry['count'],
                        'refused': entry['refused'] / entry['count'],
                        'error_median_mm': 1000 * float(np.median(e)) if e else None,
                        'error_max_mm': 1000 * float(np.max(e)) if e else None}
        errors.extend(e)
        angle_errors.extend(entry['angle_errors'])
        right, count = right + entry['right'], count + entry['count']
    if not table:
        return {}
    return {'mode': mode, 'per_label': table, 'recognised': right / count,
            'error_median_mm': 1000 * float(np.median(errors)), 'error_max_mm': 1000 * float(np.max(errors)),
            'error_rms_mm': 1000 * float(np.sqrt(np.mean(np.square(errors)))),
            'angle_error_max_deg': float(np.degrees(np.max(angle_errors)))}


def merge(results, args) -> dict:
    figures = {'date': time.strftime('%Y-%m-%d'), 'source': os.path.relpath(args.source, ROOT),
               'seed': args.seed}
    for mode in ('nearest', 'all'):
        merged = merge_singles(results, mode)
        if merged:
            figures[mode] = merged
    examples = [e for r in results if r['kind'] == 'chains' for e in r['examples']]
    if examples:
        requested = sum(len(e['performed']) for e in examples)
        figures['chains'] = {
            'count': len(examples),
            'sequence_right': sum(e['segmented'] == e['requested'] for e in examples) / len(examples),
            'whole_right': sum(e['whole'] == e['requested'] for e in examples) / len(examples),
            'repositioned': sum(sum(e['repositioned']) for e in examples),
            'refused': sum(not p for e in examples for p in e['performed']) / requested,
            'examples': examples}
    runs = [r for r in results if r['kind'] == 'sequence']
    for run in sorted(runs, key=lambda r: (not r['name'][1], r['name'][0], -r['name'][3], r['name'][2])):
        steps, (reach, checked, number, moving) = run['steps'], run['name']
        refused = [not s['success'] for s in steps]
        entry = {'reach': reach, 'checked': checked, 'run': number, 'max_reposition': moving, 'count': len(steps),
                 'refused': float(np.mean(refused)),
                 'scaled': float(np.mean([s['success'] and s['scale'] < 1.0 for s in steps])),
                 'refused_by_tens': [float(np.mean(refused[k:k + 10])) for k in range(0, len(steps), 10)],
                 'steps': steps}
        would = [s for s in steps if s.get('check_would_refuse')]
        if not checked:
            entry['check_would_refuse'] = len(would)
            entry['would_refuse_end_off_mm'] = [s['end_off_mm'] for s in would]
            entry['would_refuse_error_max_mm'] = [s['error_max_mm'] for s in would]
            entry['others_error_max_mm'] = max([s['error_max_mm'] for s in steps
                                                if s['success'] and not s.get('check_would_refuse')] or [0.0])
        figures.setdefault('sequence', []).append(entry)
    kinds = {(e['reach'], e['checked'], e['max_reposition']) for e in figures.get('sequence', [])}
    for reach, checked, moving in sorted(kinds, key=lambda kind: (not kind[1], kind[0], -kind[2])):
        same = [e for e in figures['sequence']
                if (e['reach'], e['checked'], e['max_reposition']) == (reach, checked, moving)]
        figures.setdefault('sequence_totals', []).append(sequence_total(same, reach, checked, moving))
    rows = sorted((row for r in results if r['kind'] == 'grasps' for row in r['rows']), key=lambda row: row['seed'])
    if rows:
        figures['grasps'] = {'count': len(rows), 'held': sum(row['held'] for row in rows),
                             'performed': sum(all(row['performed']) for row in rows), 'rows': rows}
    figures['sim_seconds'] = float(sum(r['sim_seconds'] for r in results))
    return figures


def sequence_total(same, reach, checked, moving) -> dict:
    steps = [s for e in same for s in e['steps']]
    performed = [s for s in steps if s['success']]
    moved = [s for s in steps if s['repositioned']]
    return {'reach': reach, 'checked': checked, 'max_reposition': moving, 'runs': len(same), 'count': len(steps),
            'refused': float(np.mean([not s['success'] for s in steps])),
            'scaled': float(np.mean([s['success'] and s['scale'] < 1.0 for s in steps])),
            'recognised': float(np.mean([s['recognized'] == s['label'] for s in performed])) if performed else 0.0,
            'performed_error_max_mm': max([s['error_max_mm'] for s in performed] or [0.0]),
            'repositioned': len(moved), 'repositioned_performed': sum(s['success'] for s in moved),
            'reposition_m_median': float(np.median([s['reposition_m'] for s in moved])) if moved else 0.0,
            'reposition_m_max': max([s['reposition_m'] for s in moved] or [0.0]),
            'reposition_error_max_mm': max([s['reposition_error_max_mm'] for s in moved] or [0.0]),
            'reposition_seconds_median': float(np.median([s['reposition_seconds'] for s in moved])) if moved else 0.0}


def report(figures) -> None:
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
        entry = figures['chains']
        print(f'  chains of 3: {100 * entry["sequence_right"]:.0f}% segmented as requested '
              f'({entry["count"]}; the runs between repositionings, as perform_action names a goal), '
              f'{100 * entry["whole_right"]:.0f}% with the moves left in; {100 * entry["refused"]:.1f}% of their '
              f'primitives refused, {entry["repositioned"]} repositioned')
        for example in entry['examples']:
            if example['segmented'] != example['requested'] or example['whole'] != example['requested']:
                print(f'    {"|".join(example["requested"])} -> {"|".join(example["segmented"]) or "-"} (moves left '
                      f'in: {"|".join(example["whole"]) or "-"})  performed {example["performed"]}, repositioned '
                      f'{example["repositioned"]}')
    for entry in figures.get('sequence', []):
        tens = ', '.join(f'{100 * share:.0f}%' for share in entry['refused_by_tens'])
        check = 'kinematic check' if entry['checked'] else 'kinematic check OFF'
        moves = sum(s['repositioned'] for s in entry['steps'])
        print(f'  one after another (reach {entry["reach"]:g} m, {check}, repositioning up to '
              f'{entry["max_reposition"]:g} m, run {entry["run"] + 1}): {100 * entry["refused"]:.1f}% refused, '
              f'{100 * entry["scaled"]:.1f}% scaled down, {moves} repositioned ({entry["count"]}); refused by '
              f'tens: {tens}')
        if not entry['checked']:
            ends = ', '.join(f'{value:.0f}' for value in entry['would_refuse_end_off_mm'])
            print(f'    the check would have refused {entry["check_would_refuse"]}; performed anyway they ended '
                  f'[{ends}] mm off their plans, errors up to {max(entry["would_refuse_error_max_mm"] or [0]):.0f}'
                  f' mm (the others: up to {entry["others_error_max_mm"]:.1f} mm)')
        for number, step in enumerate(entry['steps'], start=1):
            if not step['success']:
                print(f'    {number:3d} {step["label"]:5} from z {step["z"]:.2f} m, radius {step["radius"]:.2f} m, '
                      f'{step["from_shoulder"]:.2f} m from the shoulder: {step["message"][:90]}')
    for total in figures.get('sequence_totals', []):
        check = 'kinematic check' if total['checked'] else 'kinematic check OFF'
        print(f'  one after another, reach {total["reach"]:g} m, {check}, repositioning up to '
              f'{total["max_reposition"]:g} m: {100 * total["refused"]:.1f}% of {total["count"]} refused '
              f'({total["runs"]} runs), {100 * total["scaled"]:.1f}% scaled down; performed ones recognised as '
              f'requested {100 * total["recognised"]:.1f}%, tracked within {total["performed_error_max_mm"]:.1f} mm '
              f'(max)')
        if total['repositioned']:
            print(f'    {total["repositioned"]} repositioning moves '
                  f'({total["repositioned_performed"]} then performed): '
                  f'{100 * total["reposition_m_median"]:.0f} cm median, {100 * total["reposition_m_max"]:.0f} cm max, '
                  f'{total["reposition_seconds_median"]:.1f} s median, tracked within '
                  f'{total["reposition_error_max_mm"]:.1f} mm')
    if 'grasps' in figures:
        entry = figures['grasps']
        print(f'  grasp then lift, a block at the hand: {entry["held"]} of {entry["count"]} held and lifted, '
              f'{entry["performed"]} of {entry["count"]} goals performed whole')
        for row in entry['rows']:
            print(f'    seed {row["seed"]:2d}: held {row["held"]}, block rose {1000 * row["block_rose_m"]:.0f} mm '
                  f'(tool {1000 * row["tool_rose_m"]:.0f} mm); {" / ".join(m[:60] for m in row["messages"])}')
    print(f'  {figures["sim_seconds"]:.0f} s simulated in {figures["wall_seconds"]:.0f} s wall '
          f'({figures["jobs"]} jobs)')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--count', type=int, default=40, help='performances of each primitive')
    parser.add_argument('--count-all', type=int, default=10, help='of each, for mode all')
    parser.add_argument('--chains', type=int, default=20)
    parser.add_argument('--sequence', type=int, default=60)
    parser.add_argument('--grasps', type=int, default=10,
                        help='grasp-then-lift goals, a block at the hand (the grasp trials\' seeds from 0)')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--reach', type=float, nargs='+', default=[0.70],
                        help='~reach of each one-after-another run (m; the same requests in each)')
    parser.add_argument('--runs', type=int, default=1, help='one-after-another runs at each reach (own seeds)')
    parser.add_argument('--max-reposition', type=float, nargs='+', default=[0.40],
                        help='~max_reposition of each one-after-another run (m; 0: never; the same requests)')
    parser.add_argument('--check-off', action='store_true',
                        help='one more run at the first reach: the kinematic check says, but does not refuse')
    parser.add_argument('--jobs', type=int, default=1, help='processes running the tasks')
    parser.add_argument('--source', default=os.path.join(ROOT, 'data', 'default_demonstrations.csv'))
    parser.add_argument('--output', help='write the figures as JSON')
    args = parser.parse_args()
    started = time.perf_counter()
    tasks = tasks_for(args)
    if args.jobs > 1:
        with multiprocessing.get_context('fork').Pool(min(args.jobs, len(tasks))) as pool:
            results = pool.map(run_task, tasks, chunksize=1)
    else:
        results = [run_task(task) for task in tasks]
    figures = merge(results, args)
    figures['wall_seconds'] = time.perf_counter() - started
    figures['jobs'] = args.jobs
    report(figures)
    write_figures(args.output, figures, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
