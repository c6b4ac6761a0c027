#!/usr/bin/env python3
"""The person at a computer, from a test: the recorder's and the classifier's services.

Reads one request a line on stdin and answers one JSON line on stdout:
``start``, ``stop`` (the recorder's Trigger services), ``save LABEL``,
``classify`` (an empty request: the latest demonstration on
``demonstrations``), ``classify_file PATH`` (the first demonstration of a
dataset file), ``confirm LABEL`` (the latest classification), ``quit``.
Each answer holds the response's fields, or ``{"error": ...}`` when the
service could not be called. Prints ``ready`` once it is a node; each
service is waited for (up to a minute) when first asked for.
"""
import json
import sys

import rospy
from std_srvs.srv import Trigger

from lfd_actions.dataset import read_dataset
from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.srv import ClassifyAction, ConfirmAction, SaveDemonstration

RECORDER = '/record_demonstration'


def fields(response):
    return {name: getattr(response, name) for name in response.__slots__}


def main():
    rospy.init_node('lab_calls', anonymous=True, disable_signals=True)
    services = {
        'start': (f'{RECORDER}/start', Trigger), 'stop': (f'{RECORDER}/stop', Trigger),
        'save': (f'{RECORDER}/save', SaveDemonstration),
        'classify': ('/classify_action', ClassifyAction),
        'confirm': ('/confirm_action', ConfirmAction),
    }
    proxies = {}

    def proxy(key):
        if key not in proxies:
            name, kind = services[key]
            rospy.wait_for_service(name, 60.0)
            proxies[key] = rospy.ServiceProxy(name, kind)
        return proxies[key]

    print('ready', flush=True)
    for line in sys.stdin:
        words = line.split()
        if not words:
            continue
        if words[0] == 'quit':
            print('{}', flush=True)
            break
        try:
            if words[0] in ('start', 'stop', 'classify'):
                response = proxy(words[0])()
            elif words[0] == 'classify_file':
                demo = read_dataset(words[1], strict=True).demonstrations[0]
                response = proxy('classify')(demonstration=demonstration_to_msg(demo))
            elif words[0] == 'save':
                response = proxy('save')(label=words[1])
            elif words[0] == 'confirm':
                response = proxy('confirm')(label=words[1])
            else:
                raise ValueError(f'unknown request {words[0]!r}')
            answer = fields(response)
        except (rospy.ServiceException, rospy.ROSException, ValueError, IndexError) as error:
            answer = {'error': str(error)}
        print(json.dumps(answer, default=str), flush=True)
    rospy.signal_shutdown('done')


if __name__ == '__main__':
    main()
