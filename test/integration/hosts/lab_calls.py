#!/usr/bin/env python3
"""The person at a computer, from a test: the recorder's and the classifier's services.

Reads one request a line on stdin and answers one JSON line on stdout:
``start``, ``stop`` (the recorder's Trigger services), ``save LABEL``,
``classify`` (an empty request: the latest demonstration on
``demonstrations``), ``confirm LABEL`` (the latest classification), ``quit``.
Each answer holds the response's fields, or ``{"error": ...}`` when the
service could not be called. Prints ``ready`` once both nodes' services are
there (it waits for them as long as it takes; the test has its own limit).
"""
import json
import sys

import rospy
from std_srvs.srv import Trigger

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
    for name, _type in services.values():
        rospy.wait_for_service(name)
    proxies = {key: rospy.ServiceProxy(name, kind) for key, (name, kind) in services.items()}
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
                response = proxies[words[0]]()
            elif words[0] == 'save':
                response = proxies['save'](label=words[1])
            elif words[0] == 'confirm':
                response = proxies['confirm'](label=words[1])
            else:
                raise ValueError(f'unknown request {words[0]!r}')
            answer = fields(response)
        except (rospy.ServiceException, ValueError, IndexError) as error:
            answer = {'error': str(error)}
        print(json.dumps(answer, default=str), flush=True)
    rospy.signal_shutdown('done')


if __name__ == '__main__':
    main()
