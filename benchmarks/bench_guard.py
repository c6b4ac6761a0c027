#!/usr/bin/env python3
"""Which layer stops a late backlog after a network outage: the command guard's rules, measured.

Plays the outage of ``test/integration/outage.py`` (two network namespaces,
the stick held, the link cut for 3.5 s, the stick released and D-pad up and
Guide pressed during the outage) for each driver generation, with the link
coming back at once or as a weak wireless link (48 kbit/s for 3 s), and for
each guard set-up: none (the teleop straight to the driver), the pace rule
alone (``check_stamps`` off), the stamp rule alone (``check_pace`` off), and
both (the default). Prints the tool's travel after the link returned (the
stick released throughout), the moving commands the driver received late,
whether the late finger goal ran, and the delay of a fresh push.

Needs root (``ip netns``). ``./env.sh python benchmarks/bench_guard.py``
(``make bench BENCH=guard``); about 20 s per run.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', 'test', 'integration'))

import two_hosts  # noqa: E402
from outage import run_outage  # noqa: E402

SETUPS = {
    'none': (False, ()),
    'pace only': (True, ('_check_stamps:=false',)),
    'stamps only': (True, ('_check_pace:=false',)),
    'both (default)': (True, ()),
}
LINKS = {'at once': None, 'weak (48 kbit/s)': 48.0}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--drivers', nargs='+', default=['jaco', 'kinova'])
    parser.add_argument('--output', help='write the figures as JSON here')
    args = parser.parse_args()
    reason = two_hosts.unavailable()
    if reason:
        print(f'bench_guard: skipped: {reason}')
        return 0
    rows = []
    print(f'{"driver":7} {"link":17} {"guard":15} {"travel after":>12} {"late moving":>11} '
          f'{"late fingers":>12} {"fresh delay":>11}')
    for driver in args.drivers:
        for link, kbit in LINKS.items():
            for setup, (guard, guard_args) in SETUPS.items():
                with two_hosts.TwoHosts() as hosts:
                    figures = run_outage(hosts, driver, guard=guard, guard_args=guard_args,
                                         slow_kbit=kbit)
                late_fingers = abs(figures['fingers_before_fresh'] - figures['fingers_at_cut']) > 50
                rows.append(dict(figures, driver=driver, link=link, guard=setup,
                                 late_fingers_ran=late_fingers))
                print(f'{driver:7} {link:17} {setup:15} {figures["travel_after_restore"] * 1000:9.1f} mm '
                      f'{figures["late_moving_commands"]:11d} {"ran" if late_fingers else "no":>12} '
                      f'{figures["fresh_delay"]:9.3f} s', flush=True)
    if args.output:
        with open(args.output, 'w') as handle:
            json.dump({'date': time.strftime('%Y-%m-%d'), 'machine': platform.node(),
                       'runs': rows}, handle, indent=1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
