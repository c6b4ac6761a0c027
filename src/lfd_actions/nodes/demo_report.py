"""demo_report: the client side of `make demo`.

Waits for /classify_action and /confirm_action, then follows the dataset
file the scripted demonstrator appends to: each new demonstration is sent to
/classify_action (its wall time per call measured) and the table of what was
performed against what was classified is printed. Finally one correction is
confirmed through /confirm_action (the last demonstration is taught a new
label), the dataset file is shown to have grown by one line, and the same
demonstration is classified again to show it now has the new label. Writes
``ok`` or the reason it failed to ``~status_file`` and exits.
"""
from __future__ import annotations

import json
import sys
import time

import rospy

from lfd_actions.dataset import count_lines, read_dataset
from lfd_actions.msg import Demonstration as DemonstrationMsg  # noqa: F401  (registers the type)
from lfd_actions.msg import LiveRecognition
from lfd_actions.nodes.conversions import demonstration_to_msg
from lfd_actions.nodes.node_parameters import private_parameters
from lfd_actions.parameters import Parameter, describe
from lfd_actions.record.recording import boundaries_path
from lfd_actions.service.demo_report import (DemoCall, format_calls, format_live_change, format_partition,
                                             format_performed)
from lfd_actions.srv import ClassifyAction, ClassifyActionRequest, ConfirmAction, ConfirmActionRequest

PARAMETERS = [
    Parameter('performed', '', '', 'dataset file the demonstrator appends to (required)'),
    Parameter('dataset', '', '', 'the classifier\'s dataset file, to show it grow (required)'),
    Parameter('expected', 8, '', 'demonstrations to wait for', minimum=1),
    Parameter('timeout', 300.0, 's', 'give up when no new demonstration came for this long',
              minimum=1.0),
    Parameter('correction_label', 'nudge', '', 'new label the last demonstration is taught'),
    Parameter('status_file', '', '', 'where to write "ok" or the reason for failing'),
    Parameter('live', False, '', 'follow recognize_live/state while a chain is performed, then '
              'show its final partition'),
]


class DemoReport:
    """Sends each performed demonstration to the service and reports."""

    def __init__(self, params):
        self.params = params
        for name in ('performed', 'dataset'):
            if not params[name]:
                raise ValueError(f'parameter ~{name} must name a dataset file')
        rospy.wait_for_service('classify_action', timeout=params['timeout'])
        rospy.wait_for_service('confirm_action', timeout=params['timeout'])
        self.classify = rospy.ServiceProxy('classify_action', ClassifyAction)
        self.confirm = rospy.ServiceProxy('confirm_action', ConfirmAction)

    def call(self, demo, k=0):
        started = time.monotonic()
        answer = self.classify(ClassifyActionRequest(demonstration=demonstration_to_msg(demo), k=k))
        return answer, time.monotonic() - started

    def run(self) -> str:
        calls, ids, demos = [], [], []
        seen, last_news = 0, time.monotonic()
        print(f'Waiting for {self.params["expected"]} scripted demonstrations...', flush=True)
        while len(calls) < self.params['expected'] and not rospy.is_shutdown():
            if time.monotonic() - last_news > self.params['timeout']:
                return f'only {len(calls)} demonstrations arrived within the timeout'
            lines = count_lines(self.params['performed'])
            if lines > seen:
                for demo in read_dataset(self.params['performed'], strict=True).demonstrations[seen:lines]:
                    answer, seconds = self.call(demo)
                    calls.append(DemoCall(demo.label, answer.label, answer.confidence, seconds,
                                          answer.success, answer.message))
                    ids.append(answer.id)
                    demos.append(demo)
                    print(f'  {demo.label:<8} -> {answer.label if answer.success else answer.message}'
                          f' ({1000 * seconds:.0f} ms)', flush=True)
                seen, last_news = lines, time.monotonic()
            time.sleep(0.2)
        print()
        print(format_calls(calls))
        if not all(call.success for call in calls):
            return 'some classification calls failed'
        return self.teach(demos[-1], ids[-1])

    def teach(self, demo, classification_id) -> str:
        label = self.params['correction_label']
        before = count_lines(self.params['dataset'])
        answer = self.confirm(ConfirmActionRequest(label=label, id=classification_id))
        after = count_lines(self.params['dataset'])
        print()
        print(f'Correction: a person says the last demonstration (performed as {demo.label}, '
              f'classified as {answer.guess or "?"}) is a "{label}".')
        if not answer.success:
            return f'the correction was refused: {answer.message}'
        print(f'Dataset {self.params["dataset"]}: {before} -> {after} lines '
              f'({answer.dataset_size} stored demonstrations)')
        if after != before + 1:
            return f'the dataset file did not grow by one line ({before} -> {after})'
        again, seconds = self.call(demo, k=1)
        print(f'Classified again with k = 1: {again.label}, nearest neighbour at distance '
              f'{again.neighbour_distances[0]:.4f} ({1000 * seconds:.1f} ms)')
        if again.label != label:
            return f'the taught label "{label}" is not the nearest neighbour'
        return 'ok'


class LiveReport:
    """Prints the live label as it changes while the demonstrator performs a chain."""

    def __init__(self, params):
        self.params = params
        rospy.wait_for_service('classify_action', timeout=params['timeout'])
        self.classify = rospy.ServiceProxy('classify_action', ClassifyAction)
        self.changes = []
        self.origin = None
        self.shown = None
        rospy.Subscriber('recognize_live/state', LiveRecognition, self.on_state, queue_size=50)

    def on_state(self, message) -> None:
        now = message.header.stamp.to_sec()
        if self.origin is None:
            self.origin = now
        if message.label != self.shown:
            self.shown = message.label
            self.changes.append(message.label)
            print('  ' + format_live_change(now - self.origin, message.label, message.progress,
                                            message.confidence), flush=True)

    @staticmethod
    def _performed(path):
        """(label, first time, last time) of each part the demonstrator performed."""
        try:
            with open(boundaries_path(path), encoding='utf-8') as handle:
                record = json.loads(handle.readline())
            return [(s['label'], s['start_time'], s['stop_time']) for s in record['segments']]
        except (OSError, ValueError, KeyError):
            return []

    def run(self) -> str:
        path = self.params['performed']
        print('Live recognition while the demonstrator performs a chain (time, label, progress):',
              flush=True)
        deadline = time.monotonic() + self.params['timeout']
        while count_lines(path) < 1 and not rospy.is_shutdown():
            if time.monotonic() > deadline:
                return 'the chain did not arrive within the timeout'
            time.sleep(0.2)
        time.sleep(1.0)  # the last states
        demo = read_dataset(path, strict=True).demonstrations[0]
        answer = self.classify(ClassifyActionRequest(demonstration=demonstration_to_msg(demo),
                                                     segment=True))
        print()
        if not answer.success:
            return f'the final partition was refused: {answer.message}'
        print(format_partition(demo.labels, answer.segments))
        print(format_performed(self._performed(path), self.origin or 0.0))
        if not self.changes:
            return 'no state arrived from recognize_live'
        missing = [label for label in demo.labels if label not in self.changes]
        if missing:
            print(f'(the live label never said {", ".join(missing)})')
        return 'ok'


def main() -> int:
    rospy.init_node('demo_report')
    status_file = ''
    try:
        params = private_parameters(PARAMETERS)
        status_file = params['status_file']
        rospy.loginfo('demo_report parameters:\n' + describe(PARAMETERS, params))
        status = (LiveReport(params) if params['live'] else DemoReport(params)).run()
    except (ValueError, rospy.ROSException, rospy.ServiceException, OSError) as error:
        status = f'{type(error).__name__}: {error}'
    if status != 'ok':
        print(f'make demo FAILED: {status}', file=sys.stderr)
    if status_file:
        with open(status_file, 'w') as handle:
            handle.write(status + '\n')
    rospy.signal_shutdown('done')
    return 0 if status == 'ok' else 1
