"""classify_action --via-service: score the running ClassifyAction service on a file.

Each demonstration of the ``-t`` files goes to the service as a
lfd_actions/Demonstration message (its label left out); the answers are
scored and printed by the offline evaluator's own code (same table, same
``--json`` fields), so a lab can check a live service against a file.
"""
from __future__ import annotations

import argparse
import os
from typing import List, Optional

import rospy

from lfd_actions.classify.voting import Classification, Neighbour
from lfd_actions.classify.evaluation import evaluate_with
from lfd_actions.cli import offline
from lfd_actions.cli.common import UsageError, run_command
from lfd_actions.dataset import Demonstration
from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest

def build_parser() -> argparse.ArgumentParser:
    parser = offline.build_parser()
    parser.prog = 'classify_action --via-service'
    parser.set_defaults(k=0)
    parser.add_argument('--via-service', action='store_true',
                        help='send each -t demonstration to the running service and score its '
                             'answers like an offline run')
    parser.add_argument('--service', default='classify_action',
                        help='the service to call (default classify_action, i.e. '
                             '/classify_action in the root namespace)')
    parser.add_argument('--timeout', type=float, default=30.0, metavar='S',
                        help='seconds to wait for the service to appear (default 30)')
    return parser


def run(arguments: argparse.Namespace) -> int:
    if arguments.dataset:
        raise UsageError('--via-service classifies with the service\'s own dataset: leave out -d')
    if arguments.cross_validate or arguments.supervised or arguments.group:
        raise UsageError('--via-service scores a test file (-t TEST); --cross-validate, -s and '
                         '-g are offline only')
    if (arguments.method != 'dtw' or arguments.band is not None or arguments.absolute
            or arguments.features != 'travel' or arguments.mirror != 'auto'):
        raise UsageError('--method, --band, --features, --absolute and --mirror are the node\'s '
                         'parameters (~method, ~band, ~features, ~absolute, ~mirror), not the '
                         'client\'s')
    if arguments.few_shot is not None:
        raise UsageError('--few-shot trains its own classifiers: it is offline only')
    if not arguments.test:
        raise UsageError('no test file given (-t TEST)')
    if arguments.k < 0:
        raise UsageError(f'-k must be at least 0 (0: the node\'s ~k), got {arguments.k}')
    tests = offline.load_tests(arguments)

    name = rospy.resolve_name(arguments.service)
    try:
        rospy.wait_for_service(name, timeout=arguments.timeout)
    except rospy.ROSException:
        raise UsageError(f'service {name} did not appear within {arguments.timeout:g} s (is '
                         f'classify_action running? ROS_MASTER_URI='
                         f'{os.environ.get("ROS_MASTER_URI", "unset")})') from None
    except rospy.ROSInterruptException:
        raise KeyboardInterrupt() from None
    proxy = rospy.ServiceProxy(name, ClassifyAction, persistent=True)
    answered = {}

    def classify(demo: Demonstration) -> Classification:
        message = demonstration_to_msg(Demonstration(demo.samples, '', demo.source))
        try:
            response = proxy(ClassifyActionRequest(demonstration=message, k=arguments.k))
        except (rospy.ServiceException, rospy.ROSException) as error:
            raise UsageError(f'{demo.source}: the call to {name} failed: {error}') from None
        if not response.success:
            raise UsageError(f'{demo.source}: {name} refused it: {response.message}')
        answered.setdefault('k', response.k)
        answered.setdefault('method', response.method)
        neighbours = [Neighbour(-1, label, distance, source) for label, distance, source in
                      zip(response.neighbour_labels, response.neighbour_distances,
                          response.neighbour_sources)]
        return Classification(response.label, response.confidence, neighbours)

    try:
        evaluation = evaluate_with(classify, tests, arguments.k, 'dtw',
                                   on_outcome=offline.reporter(len(tests), arguments))
    finally:
        proxy.close()
    evaluation.k = answered.get('k', arguments.k)
    evaluation.method = answered.get('method', 'dtw')
    # Without -k the service chose k: automatically when its ~k is 0 (its default).
    evaluation.automatic_k = not arguments.k and rospy.get_param(f'{name}/k', 0) == 0
    return offline.print_results(evaluation, arguments)


def main(argv: Optional[List[str]] = None) -> int:
    return run_command(run, build_parser().parse_args(argv))
