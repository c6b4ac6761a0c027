#!/usr/bin/env python3
"""``make demo`` with its defaults and with other demonstrator seeds: does the main job pass on any seed?

Each run is ``make -s demo`` (``DEMO_SEED=s make -s demo``), as a new lab
member types it, one after another: whether it passed, its wall time, and
what its last step (``perform lift push sweep grasp --require-recognized``)
made of each primitive: performed (after a repositioning?) and named as
asked. Run inside the project's environment: ``./env.sh python
benchmarks/bench_demo.py`` (``--seeds default 1 2 3 4 5``, ``--runs 1``);
``BENCH=demo make bench``. Each run takes one to two minutes.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
PRIMITIVES = ('lift', 'push', 'sweep', 'grasp')


def run(seed: str) -> dict:
    env = {name: value for name, value in os.environ.items() if not name.startswith('DEMO_')}
    if seed != 'default':
        env['DEMO_SEED'] = seed
    started = time.perf_counter()
    result = subprocess.run(['make', '-s', '-C', ROOT, 'demo'], capture_output=True, text=True, env=env,
                            timeout=1200)
    seconds = time.perf_counter() - started
    last = {}
    for primitive in PRIMITIVES:
        line = next((line for line in result.stdout.splitlines() if line.startswith(f'{primitive:<10} ')), '')
        named = re.search(r'\(recognized (\w+)\)', line)
        last[primitive] = {'performed': line[11:].startswith('performed'), 'repositioned': 'repositioned' in line,
                           'recognized': named.group(1) if named else '', 'line': line.strip()}
    return {'seed': seed, 'passed': result.returncode == 0, 'returncode': result.returncode, 'seconds': seconds,
            'last_step': last, 'tail': '' if result.returncode == 0 else (result.stdout + result.stderr)[-1500:]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--seeds', nargs='+', default=['default', '1', '2', '3', '4', '5'],
                        help='DEMO_SEED values ("default": unset, the demo\'s own 7)')
    parser.add_argument('--runs', type=int, default=1, help='runs of each seed')
    parser.add_argument('--output', help='write the figures as JSON')
    args = parser.parse_args()
    rows = [run(seed) for seed in args.seeds for _ in range(args.runs)]
    print(f'make demo ({time.strftime("%Y-%m-%d")}): {sum(r["passed"] for r in rows)} of {len(rows)} passed')
    for row in rows:
        steps = ', '.join(f'{p} {"performed" if s["performed"] else "NOT performed"}'
                          f'{" after repositioning" if s["repositioned"] else ""}'
                          f'{"" if s["recognized"] == p else " (recognized " + (s["recognized"] or "-") + ")"}'
                          for p, s in row['last_step'].items())
        print(f'  seed {row["seed"]:>7}: {"passed" if row["passed"] else "FAILED"} in {row["seconds"]:.0f} s; '
              f'last step: {steps}')
        if not row['passed']:
            print('    ' + row['tail'].replace('\n', '\n    '))
    if args.output:
        with open(args.output, 'w', encoding='utf-8') as handle:
            json.dump({'date': time.strftime('%Y-%m-%d'), 'runs': rows}, handle, indent=2)
    return 0 if all(r['passed'] for r in rows) else 1


if __name__ == '__main__':
    sys.exit(main())
