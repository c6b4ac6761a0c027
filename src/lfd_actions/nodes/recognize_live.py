"""recognize_live: the primitive in progress named while it is demonstrated.

Pairs the joint states (sensor_msgs/JointState: ``joint_states``, or
``<prefix>/out/joint_state`` for kinova) with the driver's tool pose
(``<prefix>/out/tool_position``, or ``out/tool_pose`` for kinova) by
approximate time, as ``record_demonstration`` does (the same conversion,
``record.recording.SampleConverter``), and feeds the samples to
``lfd_actions.live.recogniser.LiveRecogniser``. At ``~rate`` it publishes
``~state`` (lfd_actions/LiveRecognition) and ``~markers``
(visualization_msgs/MarkerArray: the label above the hand, an arrow to where
the matched primitive ends). It reads ``~dataset`` as ``classify_action``
does and reads it again when it grows (a confirmed demonstration), so an
empty dataset is not fatal: the state says why it is idle until then.
Bad samples are dropped with a throttled warning; the node never dies on one.
"""
from __future__ import annotations

import collections
import os
import threading
import time

import genpy
import rospkg
import rospy
from geometry_msgs.msg import Point, PoseStamped
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from lfd_actions.arm import driver_profiles
from lfd_actions.dataset import DatasetError
from lfd_actions.drivers import GENERATIONS
from lfd_actions.live.options import LIVE_PARAMETERS, LiveOptions
from lfd_actions.live.recogniser import EMPTY_DATASET, LiveRecogniser, LiveState, warm_up
from lfd_actions.live.stored import FileWatch, fitted, load
from lfd_actions.msg import ClassifiedSegment, LiveRecognition
from lfd_actions.nodes.classify_action import segmentation_options
from lfd_actions.nodes.conversions import TOOL_FRAME
from lfd_actions.nodes.driver_link import RECORDER_QUEUE, pair_with_tool_pose, sample_values
from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.parameters import Parameter, resolve_overrides
from lfd_actions.record.recording import JOINT_SUFFIXES, SampleConverter
from lfd_actions.record.recording_session import joint_names_problem

PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation: its tool pose topic and joint state '
              'convention (as record_demonstration\'s)', choices=GENERATIONS),
    Parameter('prefix', '', '', 'the driver\'s namespace; "" = `mico_arm_driver` (jaco) or '
              '`m1n6s200_driver` (kinova)'),
    Parameter('dataset', '', '', 'dataset file compared with, read again whenever it changes '
              '(give classify_action\'s: confirmed demonstrations count at once); it may not '
              'exist yet; "": the embedded default dataset'),
    Parameter('more_datasets', [], '', 'further dataset files read at start'),
    Parameter('k', 0, '', 'neighbours that vote; 0: chosen from the dataset as classify_action\'s '
              '(3, never more than the smallest label\'s count), again when it changes', minimum=0),
    Parameter('rate', 10.0, 'Hz', 'how often the state is updated and published', minimum=0.1),
    Parameter('slop', 0.01, 's', 'joint states and tool pose pair when this close in time',
              minimum=0.0),
    Parameter('poll', 1.0, 's', 'how often the dataset file is looked at for changes',
              minimum=0.05),
    Parameter('segmentation', {}, '', 'overrides of the segmentation parameters (a dict, as '
              'classify_action\'s): the proposals and part limits'),
    Parameter('live', {}, '', 'overrides of the live recogniser\'s settings (a dict; names, '
              'defaults and units in docs/live.md)'),
]
WARN_EVERY = 10.0  # s between warnings of one kind
CATCH_UP = 5.0    # s: updates this far behind are given up


def live_options(overrides: dict) -> LiveOptions:
    """LiveOptions from the ~live dict; ValueError naming a bad entry."""
    values = resolve_overrides('live', LIVE_PARAMETERS, overrides)
    return LiveOptions(**values)


class RecognizeLive:
    """Topics and timer around a LiveRecogniser."""

    def __init__(self, params: dict):
        self.params = params
        profile = driver_profiles.profile(params['driver'])
        prefix = params['prefix'] or profile.node_name
        self.convention = profile.generation
        self.joint_names = {profile.prefix + suffix for suffix in JOINT_SUFFIXES}
        self.converter = SampleConverter(self.convention)
        default = os.path.join(rospkg.RosPack().get_path('lfd_actions'), 'data',
                               'default_demonstrations.csv')
        self.dataset = os.path.abspath(os.path.expanduser(params['dataset'])) if params['dataset'] \
            else default
        self.watch = FileWatch(self.dataset)
        self.recogniser = LiveRecogniser(self._classifier(), segmentation_options(params['segmentation']),
                                         live_options(params['live']))
        rospy.loginfo(f'recognize_live: warmed up in {warm_up():.2f} s')
        self.lock = threading.Lock()
        self.pending = collections.deque(maxlen=10000)
        self.frame_id = TOOL_FRAME
        self.last_pair = None
        self.last_joints = None
        self._names, self._names_problem = None, ''
        self.state_publisher = rospy.Publisher('~state', LiveRecognition, queue_size=10)
        self.marker_publisher = rospy.Publisher('~markers', MarkerArray, queue_size=2)
        self.pairing = pair_with_tool_pose(profile, prefix, params['slop'], self.on_pair,
                                           on_joints=self.on_joints, queue_size=RECORDER_QUEUE)
        self.topics = self.pairing.topics
        self.next_poll = time.monotonic() + params['poll']
        threading.Thread(target=self._loop, daemon=True).start()
        rospy.loginfo(f'recognize_live: pairing {self.topics[0]} with {self.topics[1]}; '
                      f'comparing with {self.dataset}; ~state at {params["rate"]:g} Hz')

    def _classifier(self):
        """The stored demonstrations as they are now (an empty dataset is allowed)."""
        loaded = load(self.dataset, self.params['more_datasets'])
        for problem in loaded.problems:
            rospy.logwarn(f'recognize_live: skipped {problem}')
        if loaded.missing:
            rospy.logwarn(f'recognize_live: {self.dataset} does not exist yet: idle until it does')
        rospy.loginfo(f'recognize_live: {loaded.summary()}')
        return fitted(loaded.demonstrations, self.params['k'] or None)

    # -- topics ---------------------------------------------------------------------
    def on_joints(self, message: JointState) -> None:
        self.last_joints = time.monotonic()
        names = tuple(message.name)
        if names != self._names:
            self._names = names
            self._names_problem = joint_names_problem(names, self.convention)
            if not self._names_problem and not self.joint_names <= set(names):
                self._names_problem = (f'joint names other than the MICO\'s ({", ".join(names)}; '
                                       f'expected {", ".join(sorted(self.joint_names))})')
        if self._names_problem:
            rospy.logwarn_throttle(WARN_EVERY, f'recognize_live: joint states ignored: '
                                               f'{self._names_problem}')

    def on_pair(self, joints: JointState, pose: PoseStamped) -> None:
        self.last_pair = time.monotonic()
        if tuple(joints.name) == self._names and self._names_problem:
            return  # warned about in on_joints
        self.frame_id = pose.header.frame_id or TOOL_FRAME
        try:
            row = self.converter.row(*sample_values(joints, pose))
        except ValueError as error:
            rospy.logwarn_throttle(WARN_EVERY, f'recognize_live: sample ignored: {error}')
            return
        self.pending.append(row)

    # -- the update ---------------------------------------------------------------------
    def _loop(self) -> None:
        """``~rate`` updates per second of the node's clock (simulated time, if in use).

        An update that ran long is made up for at once rather than skipped
        (rospy.Timer would skip it), so the rate holds on average; after a
        stall of more than ``CATCH_UP`` seconds (a paused clock) it starts again from now.
        """
        period = 1.0 / self.params['rate']
        while not rospy.is_shutdown() and rospy.get_time() == 0.0:
            time.sleep(0.01)  # no /clock yet
        due = rospy.get_time()
        while not rospy.is_shutdown():
            try:
                now = rospy.get_time()
                if now < due:
                    rospy.sleep(due - now)
                    continue
                self.update()
                due += period
                if now - due > CATCH_UP:
                    due = now
            except rospy.ROSTimeMovedBackwardsException:
                due = rospy.get_time()
            except rospy.ROSInterruptException:
                return

    def update(self) -> None:
        try:
            self._poll()
            started = time.monotonic()
            with self.lock:
                while self.pending:
                    problem = self.recogniser.add(self.pending.popleft())
                    if problem:
                        rospy.logwarn_throttle(WARN_EVERY, f'recognize_live: sample dropped: {problem}')
                state = self.recogniser.update(rospy.get_time())
            self._warn_about_pairing()
            self.publish(state, time.monotonic() - started)
        except Exception as error:  # never die on an update: say so and go on
            rospy.logerr_throttle(WARN_EVERY, f'recognize_live: internal error: {error!r}')

    def _poll(self) -> None:
        now = time.monotonic()
        if now < self.next_poll:
            return
        self.next_poll = now + self.params['poll']
        if not self.watch.changed():
            return
        try:
            classifier = self._classifier()
        except (DatasetError, ValueError) as error:
            rospy.logwarn_throttle(WARN_EVERY, f'recognize_live: dataset not read again: {error}')
            return
        with self.lock:
            self.recogniser.use(classifier)

    def _warn_about_pairing(self) -> None:
        now = time.monotonic()
        if self.last_joints is not None and now - self.last_joints < 1.0 and \
                (self.last_pair is None or now - self.last_pair > 1.0):
            rospy.logwarn_throttle(WARN_EVERY, f'recognize_live: joint states arrive but no tool '
                                               f'pose pairs with them (on {self.topics[1]})')

    def publish(self, state: LiveState, seconds: float) -> None:
        message = state_message(state, self.frame_id, len(self.recogniser.classifier), seconds)
        self.state_publisher.publish(message)
        self.marker_publisher.publish(markers(state, message.header))


def _time(seconds: float) -> genpy.Time:
    return genpy.Time.from_sec(seconds) if seconds == seconds and seconds > 0 else genpy.Time()


def state_message(state: LiveState, frame_id: str, stored: int, seconds: float) -> LiveRecognition:
    message = LiveRecognition()
    message.header.stamp = _time(state.stamp) if state.stamp == state.stamp else rospy.Time.now()
    message.header.frame_id = frame_id
    message.label, message.confidence, message.progress = state.label, state.confidence, state.progress
    message.started = _time(state.started)
    message.has_prediction = state.predicted_position is not None
    if message.has_prediction:
        pose = message.predicted_end
        pose.position.x, pose.position.y, pose.position.z = state.predicted_position
        (pose.orientation.x, pose.orientation.y, pose.orientation.z,
         pose.orientation.w) = state.predicted_orientation
    else:
        message.predicted_end.orientation.w = 1.0
    message.moving = state.moving
    message.reason = state.reason if stored else EMPTY_DATASET
    message.parts = [ClassifiedSegment(p.start, p.end, _time(p.start_time), _time(p.end_time),
                                       p.label, p.confidence) for p in state.parts]
    message.samples = state.samples
    message.dataset_size = stored
    message.update_duration = seconds
    return message


def markers(state: LiveState, header) -> MarkerArray:
    """The label and vote share above the hand; an arrow from the hand to where it seems to go."""
    text = Marker(header=header, ns='recognize_live', id=0, type=Marker.TEXT_VIEW_FACING)
    arrow = Marker(header=header, ns='recognize_live', id=1, type=Marker.ARROW)
    if state.tool_position is None:
        text.action = arrow.action = Marker.DELETE
        return MarkerArray([text, arrow])
    x, y, z = state.tool_position
    text.pose.position = Point(x, y, z + 0.12)
    text.pose.orientation.w = 1.0
    text.scale.z = 0.05
    text.text = (f'{state.label} {100 * state.confidence:.0f}% ({100 * state.progress:.0f}%)'
                 if not state.idle else 'idle')
    text.color.r, text.color.g, text.color.b, text.color.a = (0.2, 0.9, 0.2, 1.0) if not state.idle \
        else (0.7, 0.7, 0.7, 1.0)
    if state.predicted_position is None:
        arrow.action = Marker.DELETE
    else:
        arrow.points = [Point(x, y, z), Point(*state.predicted_position)]
        arrow.pose.orientation.w = 1.0
        arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.01, 0.02, 0.03
        arrow.color.r, arrow.color.g, arrow.color.b, arrow.color.a = 1.0, 0.6, 0.1, 0.9
    return MarkerArray([text, arrow])


def main() -> int:
    return run_adapter('recognize_live', PARAMETERS, RecognizeLive, (DatasetError, ValueError))
