#!/usr/bin/env python3
"""Assisted teleoperation against simulated users: time, input effort and success, assist none against blend.

Every trial runs in-process (``lfd_actions.study.session``): the operator's
Joy -> teleop core -> assistance (``assist.Assistant``, as ``xbox_teleop
~assist``) -> simulated arm -> the task's detector, on simulated time, with
the Xbox pad's layout. Rows:

* 20 simulated users (``study.simulated_user``, users 1 to 20 by default,
  ``--first-user`` for others; which users each round chose on and which
  fold it reported: docs/benchmarks.md) x
  ``place_in_bowl`` and ``stack_three`` x assist none and blend, each user on
  the scene of its own seed in both conditions: paired by participant and
  scene;
* the practised scripted operator on ten seeded scenes of each task, with
  and without assistance;
* a goal-change trial: simulated users head for block_3 first, then turn
  for block_1 (``decoy``): how long after they turn the assistance still
  pulls towards block_3;
* nobody at the pad with assistance on: how far the tool moves.

The rows go to a trials file and ``study_report`` compares the conditions.
Targets (docs/benchmarks.md): simulated users' median time 25% lower and
input effort 30% lower with blend, success not lower, paired Wilcoxon
p < 0.01, both tasks; the scripted operator at most 5% slower; assistance
towards the old goal over within 1.0 s of turning; nobody at the pad, no
motion. ``./env.sh python benchmarks/bench_assist.py`` (make bench runs it);
``--tasks stack_three`` runs one task's rows (and the goal change and nobody
rows), ``--workers 1`` one trial at a time.

``--rows A.json [B.json ...]`` reports on earlier ``--output`` files instead of
running trials; several pool their simulated users (the scripted operator,
the goal change and nobody rows from the first). Every report also splits
the simulated users by how they play (one stick axis at a time or two at
once, ``UserProfile.axes``), and ``--draws N`` says how often a fold of
``--users`` users drawn from the rows (with replacement) meets each target.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import sys
import tempfile
import time
from multiprocessing import Pool
from figures import write_figures

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
TASKS = ('place_in_bowl', 'stack_three')
CONDITIONS = ('none', 'blend')
LAYOUT = 'xbox360'


def trial(job):
    """One trial in a process of its own: the figures of its row."""
    kind, name, number, assist, limit = job
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.study.session import run_session
    from lfd_actions.study.tasks import task
    from lfd_actions.teleop.joy_layout import load_layout
    layout = load_layout(os.path.join(ROOT, 'config', f'{LAYOUT}.config.yaml'))
    operator = {'user': 'simulated_user', 'scripted': 'scripted', 'change': 'simulated_user',
                'nobody': 'none'}[kind]
    decoy = (0, 'approach', 'block_3') if kind == 'change' else None
    client = connect()
    started = time.process_time()
    try:
        result = run_session(client, os.path.join(ROOT, 'urdf', 'mico.urdf'), task(name), layout, operator,
                             seed=number, user=number, assist=assist, time_limit=limit, decoy=decoy,
                             trace=kind == 'change')
    finally:
        disconnect(client)
    row = {'kind': kind, 'task': name, 'number': number, 'assist': assist, 'success': result.outcome.success,
           'seconds': result.outcome.seconds, 'input_effort': result.input_effort,
           'path_length': result.path_length, 'drift': result.drift, 'grasps': result.grasps,
           'sim_s': result.sim_seconds,
           'cpu_s': time.process_time() - started, 'log': result.operator_log}
    if kind == 'change':
        row.update(goal_change(result.trace, result.turned_at))
    return row


def goal_change(trace, turned_at):
    """How long after the turn the assistance still pulled towards the old goal (block_3)."""
    old = 'grasp block_3'
    if turned_at is None:
        return {'turned_at': None, 'pulled_before': 0.0, 'after_turn_s': None}
    before = [share for t, goal, share in trace if t < turned_at and goal == old]
    after = [t for t, goal, share in trace if turned_at <= t <= turned_at + 5.0 and goal == old and share > 0]
    return {'turned_at': turned_at, 'pulled_before': max(before, default=0.0),
            'after_turn_s': (max(after) - turned_at) if after else 0.0}


def trial_row(row, who=None):
    """A bench row as ``study_report`` reads it: participant U.. (users) or S.. (the scripted operator)."""
    from lfd_actions.study.trials_file import TrialRow
    if who is None:
        who = f'U{row["number"]:02d}' if row['kind'] == 'user' else f'S{row["number"]:02d}'
    return TrialRow(who, LAYOUT, row['task'], 1, row['seconds'], row['success'],
                    {'operator': 'simulated_user' if row['kind'] == 'user' else 'scripted',
                     'seed': str(row['number']), 'assist': row['assist'],
                     'input_effort': f'{row["input_effort"]:.2f}'})


def pooled(paths):
    """The first file's figures, its rows with the simulated users of every file, the walls summed."""
    files = []
    for path in paths:
        with open(path, encoding='utf-8') as handle:
            files.append(json.load(handle))
    rows = [row for row in files[0]['trials'] if row['kind'] != 'user']
    seen = {}
    for path, earlier in zip(paths, files):
        for row in earlier['trials']:
            if row['kind'] != 'user':
                continue
            key = (row['task'], row['number'], row['assist'])
            if key in seen:
                raise ValueError(f'user {row["number"]} ({row["task"]}, {row["assist"]}) is in {seen[key]} and in '
                                 f'{path}: pool folds of different users')
            seen[key] = path
            rows.append(row)
    return files[0], rows, sum(f['wall_s'] for f in files)


def users_met(figures):
    """The simulated users' targets against a ``compare_assistance`` of blend with none: which are met."""
    def lower(figure, percent):
        return (figure['lower_percent'] is not None and figure['lower_percent'] >= percent
                and figure['wilcoxon_p'] is not None and figure['wilcoxon_p'] < 0.01)
    success = figures['succeeded']
    return {'time': lower(figures['seconds'], 25), 'effort': lower(figures['input_effort'], 30),
            'success': success['blend'] >= success['none']}


def _compare(rows, task):
    from lfd_actions.study.report import compare_assistance
    return compare_assistance([trial_row(r, who) for who, r in rows if r['task'] == task], 'blend')


def by_play(rows, tasks):
    """The simulated users' comparison split by how they play: one stick axis at a time, or two at once."""
    from lfd_actions.study.simulated_user import draw_profile
    users = [r for r in rows if r['kind'] == 'user']
    axes = {n: draw_profile(n).axes for n in {r['number'] for r in users}}
    out = {}
    for name in tasks:
        for count, label in ((1, 'one axis at a time'), (2, 'two axes at once')):
            mine = [(f'U{r["number"]:02d}', r) for r in users if axes[r['number']] == count]
            if not any(r['task'] == name for _, r in mine):
                continue
            f = _compare(mine, name)
            out[f'{name}/{count}'] = f
            t, e = f['seconds'], f['input_effort']
            print(f'{name}, users playing {label}: {len({r["number"] for _, r in mine if r["task"] == name})} '
                  f'users, {t["pairs"]} pairs: time {_percent(t)} lower, input effort {_percent(e)} lower')
    return out


def _percent(figure):
    return '-' if figure['lower_percent'] is None else f'{figure["lower_percent"]:.1f}%'


def draws(rows, tasks, size, count, seed=2026):
    """How often a fold of ``size`` users drawn from the rows' users (with replacement) meets each target."""
    rng = random.Random(seed)
    users = [r for r in rows if r['kind'] == 'user']
    out = {}
    for name in tasks:
        numbers = sorted({r['number'] for r in users if r['task'] == name})
        by_number = {n: [r for r in users if r['task'] == name and r['number'] == n] for n in numbers}
        met = {'time': 0, 'effort': 0, 'success': 0, 'all': 0}
        for _ in range(count):
            # each drawn user a participant of its own: a user drawn twice counts twice
            fold = [(f'D{i:02d}', r) for i, n in enumerate(rng.choices(numbers, k=size)) for r in by_number[n]]
            ok = users_met(_compare(fold, name))
            ok['all'] = all(ok.values())
            for key, value in ok.items():
                met[key] += value
        out[name] = {key: value / count for key, value in met.items()}
        print(f'{name}: of {count} folds of {size} users drawn from {len(numbers)}, the time target met in '
              f'{100 * met["time"] / count:.0f}%, the effort target in {100 * met["effort"] / count:.0f}%, '
              f'success not lower in {100 * met["success"] / count:.0f}%, all three in {100 * met["all"] / count:.0f}%')
    return out


def quartiles(values):
    values = sorted(values)
    if len(values) < 2:
        return values * 3 if values else [None] * 3
    q = statistics.quantiles(values, n=4)
    return [q[0], statistics.median(values), q[2]]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--users', type=int, default=20)
    parser.add_argument('--first-user', type=int, default=1)
    parser.add_argument('--seeds', type=int, default=10, help='scenes of the scripted operator')
    parser.add_argument('--changes', type=int, default=6, help='goal-change trials (users)')
    parser.add_argument('--tasks', nargs='+', choices=TASKS, default=list(TASKS),
                        help='the tasks to run (default both; the goal change and nobody rows run with any)')
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--output', help='write the figures as JSON here')
    parser.add_argument('--rows', nargs='+', metavar='JSON',
                        help="report on the trials of earlier --output files instead of running them (several: "
                             "their simulated users pooled)")
    parser.add_argument('--draws', type=int, default=0,
                        help='folds of --users users drawn from the rows: how often each meets the targets')
    arguments = parser.parse_args(argv)
    sys.path.insert(0, os.path.join(ROOT, 'src'))
    from lfd_actions.study.report import summarize, text
    from lfd_actions.study.trials_file import append_row, read_rows
    users = range(arguments.first_user, arguments.first_user + arguments.users)
    tasks = [name for name in TASKS if name in arguments.tasks]
    jobs = [('user', name, u, a, 300.0) for name in tasks for u in users for a in CONDITIONS]
    jobs += [('scripted', name, s, a, 300.0) for name in tasks for s in range(arguments.seeds) for a in CONDITIONS]
    jobs += [('change', 'stack_three', u, 'blend', 300.0) for u in users[:arguments.changes]]
    jobs += [('nobody', 'place_in_bowl', 0, 'blend', 30.0)]
    if arguments.draws < 0:
        parser.error(f'--draws must be >= 0, got {arguments.draws}')
    if arguments.rows:
        try:
            earlier, rows, wall = pooled(arguments.rows)
        except (OSError, ValueError, KeyError) as error:
            parser.error(f'--rows: {error}')
        tasks = [name for name in tasks if any(r['kind'] == 'user' and r['task'] == name for r in rows)]
    else:
        wall = time.time()
        with Pool(arguments.workers) as pool:
            rows = pool.map(trial, jobs, chunksize=1)
        wall = time.time() - wall
    machine = earlier['machine'] if arguments.rows else {'cpus': os.cpu_count(), 'load_average': os.getloadavg()}
    results = {'machine': machine, 'wall_s': wall,
               'trials': rows, 'table': {}}
    folder = tempfile.mkdtemp(prefix='bench_assist.')
    # One trials file per operator: the targets are the simulated users' pairs alone, the scripted
    # operator's are a figure of their own (pooled, its ten practised pairs would dilute the users' twenty).
    reports = {}
    for kind in ('user', 'scripted'):
        trials_file = os.path.join(folder, f'trials_{kind}.csv')
        for row in rows:
            if row['kind'] == kind:
                append_row(trials_file, trial_row(row))
        reports[kind] = summarize(read_rows(trials_file)[0])
    report = reports['user']
    met = {}
    print(f'{"trials":44s} {"done":>6s} {"median s":>9s} {"quartiles s":>14s} {"effort s":>9s} {"CPU/trial":>9s}')
    for kind in ('user', 'scripted'):
        for name in tasks:
            for assist in CONDITIONS:
                mine = [r for r in rows if (r['kind'], r['task'], r['assist']) == (kind, name, assist)]
                if not mine:
                    continue
                done = [r for r in mine if r['success']]
                q = quartiles([r['seconds'] for r in done])
                key = f'{name}/{"simulated users" if kind == "user" else "scripted operator"}/{assist}'
                results['table'][key] = {'done': len(done), 'trials': len(mine), 'quartiles_s': q,
                                         'median_effort': (statistics.median(r['input_effort'] for r in done)
                                                           if done else None),
                                         'cpu_s_per_trial': statistics.fmean(r['cpu_s'] for r in mine)}
                f = results['table'][key]
                quart = '-' if q[0] is None else f'{q[0]:.1f}-{q[2]:.1f}'
                median = '-' if q[1] is None else f'{q[1]:.1f}'
                effort = '-' if f['median_effort'] is None else f'{f["median_effort"]:.1f}'
                print(f'{key:44s} {len(done):>3d}/{len(mine):<2d} {median:>9s} {quart:>14s} {effort:>9s} '
                      f'{f["cpu_s_per_trial"]:>8.2f}s')
    for name in tasks:
        users_figures = report['assistance'].get(f'{name}/{LAYOUT}/blend')
        scripted_rows = {a: [r for r in rows if (r['kind'], r['task'], r['assist']) == ('scripted', name, a)]
                         for a in CONDITIONS}
        if users_figures is None:
            met[name] = False
            continue
        t, e = users_figures['seconds'], users_figures['input_effort']
        success = users_figures['succeeded']
        scripted = [statistics.median(r['seconds'] for r in scripted_rows[a] if r['success'])
                    if any(r['success'] for r in scripted_rows[a]) else None for a in CONDITIONS]
        slower = None if None in scripted else 100.0 * (scripted[1] / scripted[0] - 1.0)
        figures = {'time_lower_percent': t['lower_percent'], 'time_p': t['wilcoxon_p'],
                   'effort_lower_percent': e['lower_percent'], 'effort_p': e['wilcoxon_p'],
                   'succeeded': success, 'scripted_slower_percent': slower}
        results[f'targets_{name}'] = figures
        ok = all(users_met(users_figures).values()) and slower is not None and slower <= 5.0
        met[name] = ok
        scripted_change = '-' if slower is None else f'{slower:+.1f}%'
        print(f'{name}: simulated users time {t["lower_percent"]:.0f}% lower (p = {t["wilcoxon_p"]:.2g}), input effort '
              f'{e["lower_percent"]:.0f}% lower (p = {e["wilcoxon_p"]:.2g}), succeeded {success["none"]} -> '
              f'{success["blend"]}; scripted operator {scripted_change} with blend: {"met" if ok else "MISSED"}')
    changes = [r for r in rows if r['kind'] == 'change']
    delays = [r['after_turn_s'] for r in changes if r['after_turn_s'] is not None]
    change_ok = bool(delays) and max(delays) <= 1.0 and len(delays) == len(changes)
    results['goal_change'] = {'after_turn_s': delays, 'pulled_before': [r['pulled_before'] for r in changes]}
    print(f'goal change (block_3, then block_1), {len(changes)} users: assistance towards block_3 over '
          f'{", ".join(f"{d:.2f}" for d in delays)} s after the turn (share before it at most '
          f'{max((r["pulled_before"] for r in changes), default=0):.2f}): '
          f'{"met" if change_ok else "MISSED"} (<= 1.0 s)')
    nobody = next(r for r in rows if r['kind'] == 'nobody')
    nobody_ok = nobody['drift'] < 0.001 and not nobody['success']
    print(f'nobody at the pad, assistance on, {nobody["sim_s"]:.0f} s: the tool got at most '
          f'{nobody["drift"] * 1000:.3f} mm from where it was: {"met" if nobody_ok else "MISSED"} (< 1 mm)')
    results['report'] = reports
    results['by_play'] = by_play(rows, tasks)
    if arguments.draws:
        results['draws'] = draws(rows, tasks, arguments.users, arguments.draws)
    for kind, who in (('user', 'simulated users U..'), ('scripted', 'the scripted operator S00..')):
        print(f'\nstudy_report on the trials of {who}:')
        print(text(reports[kind]))
    print(f'\nwall {wall:.0f} s with {arguments.workers} workers; load average {os.getloadavg()[0]:.2f} '
          f'on {os.cpu_count()} CPUs')
    write_figures(arguments.output, results, indent=2)
    return 0 if all(met.values()) and change_ok and nobody_ok else 1


if __name__ == '__main__':
    sys.exit(main())
