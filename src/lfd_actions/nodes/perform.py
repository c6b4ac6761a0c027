"""perform LABEL [LABEL ...]: send the labels to perform_action as one goal and say what became of each.

Prints one line per primitive (performed or why not, the classifier's name
for it, tracking error, duration), or with ``--json`` one object at the end.
``--output FILE`` appends each performed primitive (its own part of the
recording) to FILE as a labelled demonstration. Ctrl-C cancels the goal
(the arm stops at once). Exit status 0 only if every primitive was performed.

``perform --task PROGRAM.yaml`` sends a task's program (``learn_task``'s) to
perform_action's ``perform_task`` server instead and prints one line per
step; a program that does not parse is refused here (file, line, reason),
before anything is sent.
"""
from __future__ import annotations

import argparse
import sys
import time

import rospy

from lfd_actions.dataset import append_demonstration
from lfd_actions.msg import PerformActionAction, PerformActionGoal, PerformTaskAction, PerformTaskGoal
from lfd_actions.nodes.conversions import demonstration_from_msg
from lfd_actions.nodes.driver_link import OrderedActionClient
from lfd_actions.perform.report import json_report, outcome_line, parse_speed
from lfd_actions.task.program import ProgramError, load_program
from lfd_actions.task.report import step_line, task_json


def arguments(argv):
    parser = argparse.ArgumentParser(prog='perform', description='Perform learned primitives from '
                                     'wherever the arm is, through the perform_action server.')
    parser.add_argument('labels', nargs='*', metavar='LABEL', help='primitives, performed in this order')
    parser.add_argument('--task', metavar='PROGRAM.yaml', help='perform a task\'s program (learn_task\'s) instead')
    parser.add_argument('--output', metavar='FILE', help='append each performed primitive to FILE')
    parser.add_argument('--json', action='store_true', help='print one JSON object at the end')
    parser.add_argument('--speed', default='1', help='of the demonstrated speed, (0, 3] (default 1)')
    parser.add_argument('--require-recognized', action='store_true',
                        help='fail also when the classifier names a performed primitive otherwise')
    parser.add_argument('--server', help='the action server (default perform_action, with --task perform_task)')
    parser.add_argument('--timeout', type=float, default=10.0, help='s to wait for the server')
    return parser.parse_args(argv)


def wait_for_server(client, seconds: float) -> bool:
    """Whether the server answered within ``seconds`` of the wall clock.

    actionlib's own wait counts on the ROS clock, which on simulated time
    starts at 0 until the first /clock arrives: its deadline is then already
    past, and a server that is up but not yet heard from counts as missing.
    """
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if rospy.get_time() > 0 and client.wait_for_server(rospy.Duration(0.2)):
            return True
        time.sleep(0.05)
    return False


def send(server: str, action, goal, timeout: float):
    """The server's result for ``goal`` (None, said on stderr, if there is no server or no result);
    Ctrl-C cancels the goal."""
    rospy.init_node('perform', anonymous=True, disable_signals=True)
    client = OrderedActionClient(server, action)
    if not wait_for_server(client, timeout):
        print(f'perform: no {server} server (is perform.launch running?)', file=sys.stderr)
        return None
    client.send_goal(goal)
    try:
        while not client.wait_for_result(rospy.Duration(0.1)):
            if rospy.is_shutdown():
                break
    except KeyboardInterrupt:
        client.cancel_goal()
        client.wait_for_result(rospy.Duration(2.0))
        print('perform: cancelled', file=sys.stderr)
    result = client.get_result()
    if result is None:
        print('perform: no result from the server', file=sys.stderr)
    return result


def perform_task(args, speed: float) -> int:
    try:
        program = load_program(args.task)
    except ProgramError as error:
        print(f'perform: {error}', file=sys.stderr)
        return 1
    with open(args.task, encoding='utf-8') as handle:
        text = handle.read()
    result = send(args.server or 'perform_task', PerformTaskAction,
                  PerformTaskGoal(program=text, source=args.task, speed_scale=speed), args.timeout)
    if result is None:
        return 1
    steps = [{'label': s.label, 'frame': s.frame, 'success': s.success, 'message': s.message,
              'seconds': s.seconds, 'error': s.error} for s in result.steps]
    if args.json:
        print(task_json(program.task, result.success, result.message, steps))
    else:
        for number, step in enumerate(steps, start=1):
            print(step_line(number, step))
        print(f'{program.task}: {result.message}')
    return 0 if result.success else 1


def main(argv=None) -> int:
    args = arguments(rospy.myargv(sys.argv if argv is None else argv)[1:])
    try:
        speed = parse_speed(args.speed)
        if bool(args.task) == bool(args.labels):
            raise ValueError('give the labels of primitives, or --task PROGRAM.yaml, not both')
    except ValueError as error:
        print(f'perform: {error}', file=sys.stderr)
        return 2
    if args.task:
        return perform_task(args, speed)
    result = send(args.server or 'perform_action', PerformActionAction,
                  PerformActionGoal(primitives=args.labels, speed_scale=speed), args.timeout)
    if result is None:
        return 1
    outcomes = [{'label': o.label, 'success': o.success, 'message': o.message, 'recognized': o.recognized,
                 'tracking_error_rms': o.tracking_error_rms, 'tracking_error_max': o.tracking_error_max,
                 'seconds': o.seconds, 'reposition_distance': o.reposition_distance} for o in result.outcomes]
    if not outcomes:
        outcomes = [{'label': label, 'success': False, 'message': result.message, 'recognized': '',
                     'tracking_error_rms': 0.0, 'tracking_error_max': 0.0, 'seconds': 0.0}
                    for label in args.labels]
    if args.output and result.performed.samples:
        whole = demonstration_from_msg(result.performed, 'perform_action')
        for entry in result.outcomes:
            if entry.success and entry.end_index > entry.start_index + 1:
                append_demonstration(args.output, whole.sliced(entry.start_index, entry.end_index, entry.label))
    if args.json:
        print(json_report(outcomes))
    else:
        for outcome in outcomes:
            print(outcome_line(outcome))
    if args.require_recognized:
        return 0 if all(o['success'] and o['recognized'] == o['label'] for o in outcomes) else 1
    return 0 if all(o['success'] for o in outcomes) else 1
