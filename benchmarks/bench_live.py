#!/usr/bin/env python3
"""Live recognition: how soon and how well the primitive in progress is named, and what it costs.

Sections (each printed as a table and written to ``--output`` as JSON):

* ``real``: the segmentation benchmark's real chains of 3 primitives, drawn
  as a person makes them (``real_folds``: the same folds, holds and seeds),
  each replayed sample by sample at its own time stamps through the live
  recogniser with an update every 0.1 s (``classify_action -g --online``
  does the same). Every choice among ``CANDIDATES`` (the live settings) is
  made on one fold's chains, its own primitives stored, by frame accuracy
  (among the settings that meet the delay and flips targets), and reported
  on the other fold's chains (the reported fold's other primitives and all of
  the choosing fold stored): chosen on A, reported on
  B, and the other way round. Frame accuracy, median delay, early fraction,
  flips per primitive, update time, and the final partitions' exact rate
  (which is ``-g``'s).
* ``sim``: the same on the simulator's chains (the scripted demonstrator,
  in-process, seeded; the embedded default dataset stored). The rostests
  ``recognize_live_jaco`` and ``recognize_live_kinova`` measure the same
  through the node.
* ``cost``: all 103 real labelled demonstrations stored; recordings of about
  60 s (chains of real primitives, with and without rests) replayed at
  10 Hz. Per update: wall time (median, p95) and the process's CPU time per
  second of recording; side by side, what segmenting the recording so far
  with ``-g`` at the same moments costs (what re-running the offline
  segmentation live would cost), and the update time in the first and the
  last 20 s (bounded: their ratio stays near 1).

Usage: ./env.sh python benchmarks/bench_live.py [--output PATH] [--count N] [--sections real,sim,cost]
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from typing import Dict, List

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
sys.path.insert(0, os.path.join(ROOT, 'src'))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bench_segmentation import DEFAULT_DATASET, read_chain_file, simulate_chains  # noqa: E402
from lfd_actions.classify.classifier import KNeighborsDTW  # noqa: E402
from lfd_actions.dataset import Demonstration, read_dataset  # noqa: E402
from lfd_actions.live.evaluation import LiveSummary, replay, score  # noqa: E402
from lfd_actions.live.options import LiveOptions  # noqa: E402
from lfd_actions.live.recogniser import LiveRecogniser  # noqa: E402
from lfd_actions.segment.chaining import random_chains  # noqa: E402
from lfd_actions.segment.folds import HOLDS, unseen  # noqa: E402
from lfd_actions.segment.options import SegmentationOptions  # noqa: E402
from real_folds import SELECT_SEED, available, classifier_for, load, real_folds, report_cases  # noqa: E402
from lfd_actions.segment.segmentation import segment_and_classify  # noqa: E402
from figures import write_figures  # noqa: E402

TARGETS = {'frame_accuracy': ('>=', 0.90), 'median_delay': ('<=', 1.0), 'early_fraction': ('>=', 0.8),
           'flips_per_primitive': ('<=', 0.3)}
CANDIDATES = {
    # name: changes to LiveOptions; the first is the default, and wins ties.
    'default (min_travel 0.005 m, commit_after 0.5 s)': {},
    'min_travel 0.01 m': {'min_travel': 0.01},
    'min_travel 0.02 m (the default before 2026-12-24)': {'min_travel': 0.02},
    'first_margin 0 (named at the first strict lead)': {'first_margin': 0.0},
    'first_margin 0.05': {'first_margin': 0.05},
    'commit_after 1 s (the default before 2026-12-24)': {'commit_after': 1.0},
}


def measure(recordings, live: LiveOptions = LiveOptions()) -> dict:
    """recordings: [(classifier, demo, labels, boundaries)] -> the live figures and the final exact rate."""
    summary = LiveSummary()
    exact = 0
    for classifier, demo, labels, boundaries in recordings:
        result = replay(LiveRecogniser(classifier, SegmentationOptions(), live), demo)
        summary.primitives.extend(score(result.timeline, demo, labels, boundaries))
        summary.update_seconds.extend(result.update_seconds)
        exact += result.final.labels == list(labels)
    figures = summary.as_json()
    figures['final_exact'] = exact / len(recordings) if recordings else None
    figures['recordings'] = len(recordings)
    return figures


def report(section: str, name: str, row: dict) -> None:
    marks = []
    for key, (sense, bound) in TARGETS.items():
        value = row[key]
        ok = value is not None and (value >= bound if sense == '>=' else value <= bound)
        marks.append('' if ok else '*')
    print(f'{section:14s} {name:28s} n={row["recordings"]:3d} frames {100 * row["frame_accuracy"]:5.1f}%{marks[0]} '
          f'delay {row["median_delay"]:.2f} s{marks[1]} early {100 * row["early_fraction"]:5.1f}%{marks[2]} '
          f'flips {row["flips_per_primitive"]:.2f}{marks[3]}  update p95 {row["update_ms_p95"]:.1f} ms  '
          f'final exact {100 * row["final_exact"]:5.1f}%   (whole primitives: frames '
          f'{100 * row["frame_accuracy_all"]:.1f}%, delay {row["median_delay_from_start"]:.2f} s)', flush=True)


def frame_accuracy(live: LiveOptions, chosen_on) -> float:
    """What a choice is made by: the share of the chains' moving time named right.

    A setting that misses the delay or the flips target (``TARGETS``) ranks
    below every one that meets both.
    """
    row = measure([(classifier_for(c), c.chain.demo, c.chain.labels, c.chain.boundaries)
                   for c in chosen_on], live)
    admissible = row['median_delay'] <= TARGETS['median_delay'][1] and \
        row['flips_per_primitive'] <= TARGETS['flips_per_primitive'][1]
    return row['frame_accuracy'] - (0.0 if admissible else 1.0)


def real_section(arguments) -> Dict[str, dict]:
    """Each fold reported with the live settings chosen on the other (``lfd_actions.segment.folds``)."""
    folds = real_folds()
    by_name = {fold.name: fold for fold in folds}
    candidates = {name: LiveOptions(**changes) for name, changes in CANDIDATES.items()}
    rows = {}
    for choice in unseen(folds, candidates, frame_accuracy, arguments.select_count, 3, SELECT_SEED):
        if choice.reported not in arguments.folds:
            continue
        print(f'chosen on fold {choice.chosen_on} ({arguments.select_count} chains of 3 per hold, '
              f'its own primitives stored), to report on fold {choice.reported}:', flush=True)
        for name, value in choice.scores.items():
            mark = '' if value >= 0 else ' (misses the delay or flips target)'
            print(f'    frames {100 * (value % 1.0):5.1f}%{mark}  {name}'
                  f'{"   <- chosen" if name == choice.chosen else ""}')
        for hold in HOLDS:
            made = report_cases(by_name[choice.reported], by_name[choice.chosen_on], arguments.count, 3, hold)
            name = f'fold {choice.reported}, {hold}'
            rows[name] = measure([(classifier_for(c), c.chain.demo, c.chain.labels, c.chain.boundaries)
                                  for c in made], candidates[choice.chosen])
            rows[name].update(chosen_on=choice.chosen_on, chosen=choice.chosen, choice_scores=choice.scores)
            report('real chains', name, rows[name])
    return rows


def sim_section(arguments) -> Dict[str, dict]:
    classifier = KNeighborsDTW().fit([d for d in read_dataset(DEFAULT_DATASET) if d.label])
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        for mode, pauses in (('no pause', False), ('pause', True)):
            path = os.path.join(folder, f'sim_{mode.replace(" ", "_")}.csv')
            simulate_chains(path, 3, arguments.sim_count, pauses, 5150 + 30 + pauses)
            recordings = [(classifier, demo, demo.labels, truth) for demo, truth in read_chain_file(path, None)]
            rows[mode] = measure(recordings)
            report('sim chains', mode, rows[mode])
    return rows


def long_recordings(demos, count: int, seconds: float) -> List[Demonstration]:
    """Chains of real primitives of about ``seconds`` each, with and without rests between."""
    rng = np.random.default_rng(60)
    out = []
    for index in range(count):
        pause = (0.0, 0.0) if index % 2 == 0 else (0.5, 2.0)
        primitives = 2
        while True:
            made = random_chains(demos, 1, primitives, np.random.default_rng(rng.integers(2 ** 32)),
                                 pause=pause, trim=index % 2 == 0)[0].demo
            if made.times[-1] - made.times[0] >= seconds or primitives > 40:
                break
            primitives += 2
        out.append(made)
    return out


def cost_section(arguments) -> dict:
    demos = load([name for name in ('test_set_1', 'test_set_2', 'test_set_3', 'demo_set', 'extra_set')])
    classifier = KNeighborsDTW().fit(demos)
    recogniser = LiveRecogniser(classifier)
    recordings = long_recordings(demos, arguments.long_count, 60.0)
    replay(recogniser, recordings[0].sliced(0, 200))  # kernels loaded before timing
    wall, cpu_updates, cpu_share, early, late, offline = [], [], [], [], [], []
    for demo in recordings:
        duration = float(demo.times[-1] - demo.times[0])
        timed = replay(recogniser, demo, clock=time.perf_counter)
        cpu = replay(recogniser, demo, clock=time.process_time)
        seconds = np.array(timed.update_seconds)
        wall.extend(seconds)
        cpu_share.append(sum(cpu.update_seconds) / duration)
        cpu_updates.extend(cpu.update_seconds)
        times = timed.timeline.times - demo.times[0]
        early.extend(seconds[times < 20.0])
        late.extend(seconds[times > duration - 20.0])
        # Side by side: -g on the recording so far, at 10, 30 and 60 s.
        for upto in (10.0, 30.0, duration):
            end = int(np.searchsorted(demo.times, demo.times[0] + upto))
            started = time.perf_counter()
            segment_and_classify(classifier, demo.sliced(0, max(end, 2)))
            offline.append((upto, time.perf_counter() - started))
    result = {
        'stored': len(classifier),
        'recordings': len(recordings),
        'seconds': [float(d.times[-1] - d.times[0]) for d in recordings],
        'update_ms_median': 1000 * float(np.median(wall)),
        'update_ms_p95': 1000 * float(np.percentile(wall, 95)),
        'update_ms_max': 1000 * float(np.max(wall)),
        'update_cpu_ms_p95': 1000 * float(np.percentile(cpu_updates, 95)),
        'load_average': os.getloadavg()[0],
        'cpu_share_of_one_core': float(np.mean(cpu_share)),
        'cpu_share_max': float(np.max(cpu_share)),
        'p95_first_20s_ms': 1000 * float(np.percentile(early, 95)),
        'p95_last_20s_ms': 1000 * float(np.percentile(late, 95)),
        'g_seconds_at': {f'{int(u)} s': float(np.median([s for v, s in offline if v == u]))
                         for u in (10.0, 30.0)},
        'g_seconds_whole': float(np.median([s for v, s in offline if v > 30.0])),
    }
    result['late_over_early_p95'] = result['p95_last_20s_ms'] / result['p95_first_20s_ms']
    result['g_whole_over_update_p95'] = 1000 * result['g_seconds_whole'] / result['update_ms_p95']
    print(f'cost: {result["stored"]} stored, {len(recordings)} recordings of '
          f'{min(result["seconds"]):.0f}-{max(result["seconds"]):.0f} s at 10 Hz: update median '
          f'{result["update_ms_median"]:.1f} ms, p95 {result["update_ms_p95"]:.1f} ms (target 50), max '
          f'{result["update_ms_max"]:.1f} ms (its CPU time: p95 {result["update_cpu_ms_p95"]:.1f} ms; load '
          f'average {result["load_average"]:.1f}); CPU {100 * result["cpu_share_of_one_core"]:.1f}% of one core '
          f'(max {100 * result["cpu_share_max"]:.1f}%, target under 25%)')
    print(f'cost: p95 in the first 20 s {result["p95_first_20s_ms"]:.1f} ms, in the last 20 s '
          f'{result["p95_last_20s_ms"]:.1f} ms (ratio {result["late_over_early_p95"]:.2f}); -g on the '
          f'recording so far: {result["g_seconds_at"]["10 s"]:.2f} s at 10 s, '
          f'{result["g_seconds_at"]["30 s"]:.2f} s at 30 s, {result["g_seconds_whole"]:.2f} s at the end '
          f'({result["g_whole_over_update_p95"]:.0f} times an update\'s p95)', flush=True)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--output', help='write the figures as JSON here')
    parser.add_argument('--count', type=int, default=40, help='real chains reported per fold and hold (default 40)')
    parser.add_argument('--sim-count', type=int, default=10, help='simulated chains per mode (default 10)')
    parser.add_argument('--long-count', type=int, default=4, help='60 s recordings for the cost (default 4)')
    parser.add_argument('--folds', default='AB', help='folds of the real chains reported (default AB)')
    parser.add_argument('--select-count', type=int, default=20,
                        help='real chains per hold a choice is made on (default 20)')
    parser.add_argument('--sections', default='real,sim,cost', help='which sections to run')
    arguments = parser.parse_args(argv)
    sections = arguments.sections.split(',')
    if {'real', 'cost'} & set(sections) and not available():
        print('the real demonstrations are not there (real_folds.REAL): skipping real and cost')
        sections = [s for s in sections if s not in ('real', 'cost')]
    results = {'date': time.strftime('%Y-%m-%d'), 'targets': TARGETS}
    if 'real' in sections:
        results['real'] = real_section(arguments)
    if 'sim' in sections:
        results['sim'] = sim_section(arguments)
    if 'cost' in sections:
        results['cost'] = cost_section(arguments)
    write_figures(arguments.output, results, indent=1, sort_keys=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
