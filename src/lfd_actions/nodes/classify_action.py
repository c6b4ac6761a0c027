"""classify_action: the live ClassifyAction service, or the offline evaluator.

With ``-t TEST`` or ``--cross-validate`` it scores a classifier offline
(``lfd_actions.cli.offline``); with ``--via-service -t TEST`` it scores the running
service (``classify_via_service``); with no arguments it runs the node, whose
logic is ``lfd_actions.service.classification_service``:

* subscribes ``demonstrations`` (lfd_actions/Demonstration): finished
  demonstrations; an empty request classifies the most recent one;
* publishes ``~result`` (lfd_actions/ClassificationResult): every answer;
* serves ``classify_action`` (lfd_actions/ClassifyAction) and
  ``confirm_action`` (lfd_actions/ConfirmAction), advertised only once the
  dataset is loaded and the compiled kernels are warm.

rospy runs each service connection in a thread of its own, so calls are
classified side by side, never on the thread that receives demonstrations.
"""
from __future__ import annotations

import copy
import queue
import sys
import threading
from typing import List, Optional

import genpy
import rospkg
import rospy

from lfd_actions.classify.classifier import METHODS, KNeighborsDTW
from lfd_actions.classify.features import REPRESENTATIONS, FeatureOptions
from lfd_actions.classify.mirror import MIRRORS
from lfd_actions.cli import offline
from lfd_actions.cli.common import EXIT_FAILURE
from lfd_actions.dataset import DatasetError
from lfd_actions.msg import ClassificationResult, ClassifiedSegment
from lfd_actions.msg import Demonstration as DemonstrationMsg
from lfd_actions.nodes.conversions import demonstration_from_msg
from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.parameters import Parameter, resolve_overrides
from lfd_actions.segment.options import SEGMENTATION_PARAMETERS, SegmentationOptions
from lfd_actions.service.classification_service import (ClassificationService, ConfirmAnswer,
                                                        check_joint_names, describe_k,
                                                        describe_mirror, load_datasets)
from lfd_actions.srv import (ClassifyAction, ClassifyActionResponse, ConfirmAction,
                             ConfirmActionResponse)

PARAMETERS = [
    Parameter('dataset', '', '', 'dataset file, read at start; confirmed demonstrations are '
              'appended to it (supervised, it may not exist yet: the first one creates it); "": '
              'the embedded default dataset, read-only'),
    Parameter('more_datasets', [], '', 'further dataset files read at start, never written'),
    Parameter('k', 0, '', 'neighbours that vote when a request gives k = 0; 0: chosen from the '
              'dataset (3, never more than the smallest label\'s count), again after each '
              'confirmation', minimum=0),
    Parameter('supervised', True, '', 'ConfirmAction adds the demonstration; false: nothing '
              'is ever added'),
    Parameter('method', 'dtw', '', 'dtw, or the study\'s temporal-bins baseline (bins)',
              choices=METHODS),
    Parameter('band', 1.0, '', 'Sakoe-Chiba band as a fraction of the longer length; 1: no band',
              minimum=0.0, maximum=1.0),
    Parameter('features', 'travel', '', 'travel: the hand\'s motion seen from where it started; '
              'joints: the study\'s joint angles and velocities', choices=REPRESENTATIONS),
    Parameter('absolute', False, '', 'compare absolute positions and joint angles instead of '
              'motion relative to the start (the joints features)'),
    Parameter('mirror', 'auto', '', 'also compare each demonstration reflected left for right: '
              'auto (not between labels taught as mirror images), on, off; travel features '
              'only', choices=MIRRORS),
    Parameter('classify_on_arrival', False, '', 'also classify every demonstration arriving on '
              '`demonstrations` (in a worker thread) and publish it on ~result'),
    Parameter('segmentation', {}, '', 'overrides of the segmentation parameters for `segment: '
              'true` requests (a dict; names, defaults and units in "Segmenting group '
              'recordings")'),
]


class ClassifyActionNode:
    """Parameters, topic, services and result publisher around ClassificationService."""

    def __init__(self, values: dict):

        path = values['dataset'] or None
        default = rospkg.RosPack().get_path('lfd_actions') + '/data/default_demonstrations.csv'
        loaded = load_datasets(path or default, values['more_datasets'])
        for problem in loaded.problems:
            rospy.logwarn(f'classify_action: skipped {problem}')
        for doubt in loaded.warnings:
            rospy.logwarn(f'classify_action: {doubt}')
        if loaded.missing_dataset and not values['supervised']:
            raise DatasetError('no such file (and with ~supervised: false nothing would create '
                               'it)', path)
        if loaded.missing_dataset:
            rospy.logwarn(f'classify_action: {path} does not exist yet; the first confirmed '
                          'demonstration creates it')
        rospy.loginfo(f'classify_action: {loaded.summary()}')
        classifier = make_classifier(values)
        classifier.fit(loaded.demonstrations)
        rospy.loginfo(f'classify_action: {describe_k(classifier)}; {describe_mirror(classifier)}')
        self.core = ClassificationService(classifier, loaded.demonstrations, dataset_path=path,
                                          supervised=values['supervised'],
                                          segmentation=segmentation_options(values['segmentation']))
        seconds = self.core.warm_up(loaded.demonstrations[0] if loaded.demonstrations else None)
        rospy.loginfo(f'classify_action: warmed up in {seconds:.2f} s')

        self.results = rospy.Publisher('~result', ClassificationResult, queue_size=20)
        self.arrivals: Optional[queue.Queue] = None
        if values['classify_on_arrival']:
            self.arrivals = queue.Queue(maxsize=10)
            threading.Thread(target=self._classify_arrivals, daemon=True).start()
        rospy.Subscriber('demonstrations', DemonstrationMsg, self.on_demonstration, queue_size=5)
        rospy.Service('classify_action', ClassifyAction, self.on_classify)
        rospy.Service('confirm_action', ConfirmAction, self.on_confirm)
        rospy.loginfo('classify_action: ready (%s, %s)', rospy.resolve_name('classify_action'),
                      rospy.resolve_name('confirm_action'))

    def _demonstration(self, message, source: str):
        check_joint_names(message.joint_names)
        unlabelled = copy.copy(message)
        unlabelled.label = ''  # a request's own label plays no part in classifying it
        return demonstration_from_msg(unlabelled, source)

    def on_demonstration(self, message) -> None:
        try:
            demo = self._demonstration(message, 'topic')
        except ValueError as error:
            self.core.receive_invalid(str(error))
            rospy.logwarn_throttle(5, f'classify_action: unusable demonstration: {error}')
            return
        self.core.receive(demo)
        if self.arrivals is not None:
            try:
                self.arrivals.put_nowait(demo)
            except queue.Full:
                rospy.logwarn_throttle(5, 'classify_action: classifying too slowly, '
                                          'dropped an arriving demonstration')

    def _classify_arrivals(self) -> None:
        while not rospy.is_shutdown():
            try:
                demo = self.arrivals.get(timeout=0.5)
            except queue.Empty:
                continue
            try:
                self._publish(self.core.classify(demo), 'arrival')
            except Exception as error:  # keep the worker alive whatever happens
                rospy.logerr(f'classify_action: internal error on arrival: {error!r}')

    def on_classify(self, request):
        try:
            if request.demonstration.samples:
                demo = self._demonstration(request.demonstration, 'request')
                answer = self.core.classify(demo, request.k, request.segment)
            else:
                answer = self.core.classify(None, request.k, request.segment)
        except ValueError as error:
            answer = self.core.refusal(f'bad demonstration: {error}')
        except Exception as error:  # a node never dies on a request: answer and log it
            rospy.logerr(f'classify_action: internal error: {error!r}')
            answer = self.core.refusal(f'internal error: {error!r}')
        if not answer.success:
            rospy.logwarn_throttle(5, f'classify_action: refused: {answer.message}')
        self._publish(answer, 'service')
        return _fill(ClassifyActionResponse(), answer)

    def on_confirm(self, request):
        k_before = self.core.model.classifier.k_
        try:
            answer = self.core.confirm(request.label, request.id)
        except Exception as error:  # never die on a request: answer and log it
            rospy.logerr(f'classify_action: internal error: {error!r}')
            answer = ConfirmAnswer(False, f'internal error: {error!r}')
        if answer.success:
            rospy.loginfo(f'classify_action: learned classification {answer.id} as '
                          f'{request.label!r} (guess {answer.guess!r}); '
                          f'{answer.dataset_size} demonstrations')
            classifier = self.core.model.classifier
            if classifier.k_ != k_before:
                rospy.loginfo(f'classify_action: {describe_k(classifier)}')
        else:
            rospy.logwarn_throttle(5, f'classify_action: confirmation refused: {answer.message}')
        return ConfirmActionResponse(answer.success, answer.message, answer.id, answer.guess,
                                     answer.corrected, answer.dataset_size)

    def _publish(self, answer, trigger: str) -> None:
        result = _fill(ClassificationResult(), answer)
        result.header.stamp = rospy.Time.now()
        result.trigger = trigger
        result.samples = answer.samples
        result.duration = answer.duration
        self.results.publish(result)


def make_classifier(values: dict) -> KNeighborsDTW:
    """The unfitted classifier the parameters describe; ValueError if they clash."""
    features = FeatureOptions(relative_to_start=not values['absolute'],
                              representation='joints' if values['absolute'] else values['features'])
    mirror = values['mirror']
    if mirror == 'auto' and not features.mirrorable:
        mirror = 'off'
    return KNeighborsDTW(k=values['k'] or None, method=values['method'],
                         band=None if values['band'] >= 1 else values['band'],
                         features=features, mirror=mirror)


def segmentation_options(overrides: dict) -> SegmentationOptions:
    """SegmentationOptions from the ~segmentation dict; ValueError naming a bad entry."""
    values = resolve_overrides('segmentation', SEGMENTATION_PARAMETERS, overrides)
    return SegmentationOptions.from_parameters(values)


def _fill(target, answer):
    """The fields a ClassifyAction response and a ClassificationResult share."""
    target.success, target.message, target.id = answer.success, answer.message, answer.id
    target.label, target.confidence = answer.label, answer.confidence
    target.neighbour_labels = [n.label for n in answer.neighbours]
    target.neighbour_distances = [n.distance for n in answer.neighbours]
    target.neighbour_sources = [n.source for n in answer.neighbours]
    target.k, target.method, target.dataset_size = answer.k, answer.method, answer.dataset_size
    target.segments = [ClassifiedSegment(s.start, s.end, genpy.Time.from_sec(s.start_time),
                                         genpy.Time.from_sec(s.end_time), s.label, s.confidence)
                       for s in answer.segments]
    return target


def run_node() -> int:
    return run_adapter('classify_action', PARAMETERS, ClassifyActionNode, (DatasetError, ValueError))


def _without_ros_arguments(argv: List[str]) -> List[str]:
    # roslaunch and rosrun append remappings (name:=value) and __name, __log.
    return [a for a in argv if ':=' not in a]


def main(argv: Optional[List[str]] = None) -> int:
    argv = _without_ros_arguments(sys.argv[1:] if argv is None else argv)
    if '--via-service' in argv:
        from lfd_actions.nodes import classify_via_service
        return classify_via_service.main(argv)
    offline_flags = {'-t', '--test', '--cross-validate', '-h', '--help'}
    if any(a in offline_flags or a.startswith('--test=') or (a.startswith('-t') and len(a) > 2)
           for a in argv):
        return offline.main(argv)
    if argv:
        print(f'classify_action: {" ".join(argv)}: options are for the offline evaluator '
              '(with -t TEST or --cross-validate); the node takes parameters such as '
              '_dataset:=PATH (see -h and the README)', file=sys.stderr)
        return EXIT_FAILURE
    return run_node()
