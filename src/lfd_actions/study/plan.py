"""study_plan: a counterbalanced order of trials for a session with real participants.

Every participant does every task with every controller. The order of the
controllers is rotated from one participant to the next (with two: half
start with each, so learning and fatigue fall on both alike), and so is the
order of the tasks (a Latin square: each task comes first, second, ... for
as many participants as the others). With a number of participants that is
not a multiple of the controllers (or the tasks), the counts differ by one,
and the plan says so.

    study_plan --participants 8 --tasks place_in_bowl stack_three pour --controllers xbox360 kinova_joystick

prints ``participant,step,task,controller`` rows, one per trial in the
order to run them, and what to launch for each with ``--commands``.
"""
from __future__ import annotations

import argparse
import sys
from collections import Counter
from typing import List, Optional, Sequence, Tuple

from .tasks import TASK_NAMES

Step = Tuple[str, int, str, str]  # participant, step, task, controller


def participant_id(number: int) -> str:
    return f'P{number:02d}'


def plan(participants: int, tasks: Sequence[str], controllers: Sequence[str]) -> List[Step]:
    """Every participant's trials in order: tasks and controllers rotated by participant."""
    if participants < 1:
        raise ValueError(f'--participants must be at least 1, got {participants}')
    if not tasks or len(set(tasks)) != len(tasks):
        raise ValueError('--tasks must name one or more distinct tasks')
    unknown = [t for t in tasks if t not in TASK_NAMES]
    if unknown:
        raise ValueError(f'unknown task {unknown[0]!r} (choices: {", ".join(TASK_NAMES)})')
    if len(controllers) < 2 or len(set(controllers)) != len(controllers):
        raise ValueError('--controllers must name two or more distinct controllers')
    steps: List[Step] = []
    for index in range(participants):
        task_order = list(tasks[index % len(tasks):]) + list(tasks[:index % len(tasks)])
        shift = index % len(controllers)
        controller_order = list(controllers[shift:]) + list(controllers[:shift])
        step = 0
        for task in task_order:
            for controller in controller_order:
                step += 1
                steps.append((participant_id(index + 1), step, task, controller))
    return steps


def balance(steps: Sequence[Step], controllers: Sequence[str]) -> List[str]:
    """What the plan balances, in words; a line per imbalance."""
    first = Counter(controller for _, step, _, controller in steps if step == 1)
    counts = [first.get(c, 0) for c in controllers]
    lines = ['first controller: ' + ', '.join(f'{c} {n}' for c, n in zip(controllers, counts))]
    if max(counts) != min(counts):
        lines.append('not balanced: the number of participants is not a multiple of the controllers; '
                     'add participants to balance the order')
    return lines


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='study_plan', description=__doc__.split('\n\n')[0])
    parser.add_argument('--participants', type=int, required=True)
    parser.add_argument('--tasks', nargs='+', default=list(TASK_NAMES), help='default: all three')
    parser.add_argument('--controllers', nargs='+', required=True,
                        help='layouts (config/NAME.config.yaml), e.g. xbox360 kinova_joystick')
    parser.add_argument('--commands', action='store_true', help='print the roslaunch line of each trial')
    parser.add_argument('--trials', default='trials.csv', help='the trials file of --commands')
    arguments = parser.parse_args(argv)
    try:
        steps = plan(arguments.participants, arguments.tasks, arguments.controllers)
    except ValueError as error:
        print(f'study_plan: {error}', file=sys.stderr)
        return 2
    if arguments.commands:
        for participant, _, task, controller in steps:
            print(f'roslaunch lfd_actions study.launch task:={task} controller:={controller} '
                  f'participant:={participant} trials:={arguments.trials} operator:=pad')
    else:
        print('participant,step,task,controller')
        for participant, step, task, controller in steps:
            print(f'{participant},{step},{task},{controller}')
    for line in balance(steps, arguments.controllers):
        print(f'study_plan: {line}', file=sys.stderr)
    return 0
