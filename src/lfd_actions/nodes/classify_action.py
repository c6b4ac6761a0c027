"""classify_action: the offline evaluator, and (later) the live service.

With ``-t TEST`` or ``--cross-validate`` it scores a classifier offline
(``lfd_actions.offline``); without them it will run the ``/classify_action``
service, which comes with the service work.
"""
from __future__ import annotations

import sys
from typing import List, Optional

from lfd_actions import offline


def _without_ros_arguments(argv: List[str]) -> List[str]:
    # roslaunch and rosrun append remappings (name:=value) and __name, __log.
    return [a for a in argv if ':=' not in a]


def main(argv: Optional[List[str]] = None) -> int:
    argv = _without_ros_arguments(sys.argv[1:] if argv is None else argv)
    offline_flags = {'-t', '--test', '--cross-validate', '-h', '--help'}
    if any(a in offline_flags or a.startswith('--test=') or (a.startswith('-t') and len(a) > 2)
           for a in argv):
        return offline.main(argv)
    print('classify_action: the live /classify_action service is not available yet; '
          'give -t TEST or --cross-validate to evaluate offline', file=sys.stderr)
    return offline.EXIT_FAILURE
