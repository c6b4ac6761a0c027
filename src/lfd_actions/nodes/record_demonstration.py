"""record_demonstration: labelled demonstrations from the arm driver's topics.

Pairs the joint states (sensor_msgs/JointState: ``joint_states``, or
``<prefix>/out/joint_state`` for kinova, where Kinova's launch leaves them)
with the driver's tool pose (``<prefix>/out/tool_position``, or ``out/tool_pose`` for kinova,
geometry_msgs/PoseStamped) by approximate time (message_filters) into
``lfd_actions.record.recording.DemonstrationRecorder``; the rest of the logic is
``lfd_actions.record.recording_session``. Serves ``~start``, ``~stop``
(std_srvs/Trigger) and ``~save`` (lfd_actions/SaveDemonstration: appends to
``~dataset``, and with ``~save_bags`` or the request's ``bag`` writes a bag of
the paired messages); publishes each finished demonstration on
``demonstrations`` (lfd_actions/Demonstration, latched) for the classifier.
Optional: a terminal prompt (``~keyboard``, when stdin is a terminal) and a
pad button (``~button``, on ``joy``) that starts and stops recording. The
objects it is told to watch are kept with each demonstration
(``lfd_actions.tracked_objects``): ``~objects``, TF frames looked up in the
driver's base frame at ``~objects_rate``, and with ``~scene_objects`` all of
the simulator's ``<prefix>/objects``.
"""
from __future__ import annotations

import errno
import os
import sys
import threading
import time

import rosbag
import rospkg
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState, Joy
from std_srvs.srv import Trigger, TriggerResponse

from lfd_actions.arm import driver_profiles
from lfd_actions.drivers import GENERATIONS
from lfd_actions.msg import Demonstration as DemonstrationMsg
from lfd_actions.msg import SceneObjects
from lfd_actions.nodes.conversions import TOOL_FRAME, demonstration_to_msg
from lfd_actions.nodes.driver_link import RECORDER_QUEUE, pair_with_tool_pose, sample_values
from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.parameters import Parameter
from lfd_actions.record.recording import DemonstrationRecorder
from lfd_actions.record.recording_session import (ButtonToggle, RecordingSession, bag_file_name,
                                                  default_bag_directory, joint_names_problem,
                                                  keyboard_command, keyboard_prompt)
from lfd_actions.srv import SaveDemonstration, SaveDemonstrationResponse
from lfd_actions.tracked_objects import ObjectTracker

PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation: its tool pose topic and joint state '
              'convention (kinova\'s raw angles are converted to the 2016 ones)',
              choices=GENERATIONS),
    Parameter('prefix', '', '', 'the driver\'s namespace (relative, so remappable); "" = '
              '`mico_arm_driver` (jaco) or `m1n6s200_driver` (kinova)'),
    Parameter('dataset', '', '', 'dataset file saved demonstrations are appended to (created if '
              'missing); "": `$ROS_HOME/lfd_actions/demonstrations.csv`'),
    Parameter('min_samples', 20, '', 'a recording with fewer samples is refused (20: 0.5 s at '
              '40 Hz)', minimum=2),
    Parameter('max_samples', 100000, '', 'a recording takes no more samples than this (a guard '
              'against one left running; 41 min at 40 Hz)', minimum=2),
    Parameter('slop', 0.01, 's', 'joint states and tool pose pair when this close in time',
              minimum=0.0),
    Parameter('save_bags', False, '', 'also save each demonstration as a bag of its paired '
              'messages'),
    Parameter('bag_directory', '', '', 'where those bags go; "": `DATASET_bags/` beside the '
              'dataset (`.csv` dropped)'),
    Parameter('keyboard', True, '', 'prompt on the terminal when stdin is one: Enter starts, q '
              'stops, then the label'),
    Parameter('button', -1, '', 'Joy button whose press starts and stops recording (free on the '
              'lab layout: 0 A, 1 B, 2 X, 3 Y); -1: none', minimum=-1),
    Parameter('button_debounce', 0.3, 's', 'a press this soon after the last one is ignored',
              minimum=0.0),
    Parameter('objects', [], '', 'TF frames of the objects to keep with each demonstration (AR markers, '
              'a tabletop perception node), looked up in the driver\'s base frame'),
    Parameter('scene_objects', False, '', 'also keep every object of the simulator\'s `PREFIX/objects`'),
    Parameter('objects_rate', 20.0, 'Hz', 'how often the ~objects frames are looked up', minimum=0.1),
    Parameter('objects_timeout', 1.0, 's', 'a frame older than this is not where the object is now',
              minimum=0.0),
]


class RecordDemonstration:
    """Topics, services, prompt and button around a RecordingSession."""

    def __init__(self, params: dict):
        self.params = params
        profile = driver_profiles.profile(params['driver'])
        prefix = params['prefix'] or profile.node_name
        dataset = params['dataset'] or os.path.join(rospkg.get_ros_home(), 'lfd_actions',
                                                    'demonstrations.csv')
        self.dataset = os.path.abspath(os.path.expanduser(dataset))
        self.bag_directory = (os.path.abspath(os.path.expanduser(params['bag_directory']))
                              if params['bag_directory'] else default_bag_directory(self.dataset))
        self.convention = profile.generation
        frames = [str(name) for name in params['objects']]
        watching = bool(frames) or params['scene_objects']
        self.session = RecordingSession(
            DemonstrationRecorder(self.convention, params['max_samples']), self.dataset,
            params['min_samples'], source='record_demonstration',
            tracker=ObjectTracker(None if params['scene_objects'] else frames) if watching else None)
        self.base_frame = profile.base_frame
        if params['scene_objects']:
            rospy.Subscriber(f'{prefix}/objects', SceneObjects, self.on_scene, queue_size=5)
        if frames:
            self.tf = tf2_ros.Buffer()
            self.tf_listener = tf2_ros.TransformListener(self.tf)
            self.timer = rospy.Timer(rospy.Duration(1.0 / params['objects_rate']),
                                     lambda _: self.look_up(frames))
        self.frame_id = TOOL_FRAME
        self._checked_names, self._names_problem = None, ''
        self.publisher = rospy.Publisher('demonstrations', DemonstrationMsg, queue_size=2,
                                         latch=True)
        self.pairing = pair_with_tool_pose(profile, prefix, params['slop'], self.on_pair,
                                           on_joints=self.on_joints, on_pose=self.on_pose,
                                           queue_size=RECORDER_QUEUE)
        self.topics = self.pairing.topics
        self.button = ButtonToggle(params['button'], params['button_debounce'])
        if params['button'] >= 0:
            rospy.Subscriber('joy', Joy, self.on_joy, queue_size=10)
        rospy.Service('~start', Trigger, lambda _: self._trigger(self.session.start))
        rospy.Service('~stop', Trigger, lambda _: self._trigger(self.session.stop))
        rospy.Service('~save', SaveDemonstration, self.on_save)
        # roslaunch hands its nodes its own stdin: a terminal only when run in one.
        self.keyboard = params['keyboard'] and sys.stdin is not None and sys.stdin.isatty()
        rospy.on_shutdown(self._on_shutdown)
        rospy.loginfo(f'record_demonstration: pairing {self.topics[0]} with {self.topics[1]}; '
                      f'saving to {self.dataset}' + ('; keyboard prompt on' if self.keyboard else ''))

    # -- topics -------------------------------------------------------------
    def on_joints(self, message: JointState) -> None:
        self.session.on_joint_state(message.header.stamp.to_sec())
        names = tuple(message.name)
        if names != self._checked_names:
            self._checked_names = names
            self._names_problem = joint_names_problem(names, self.convention)
        if self._names_problem:
            rospy.logwarn_throttle(10, f'record_demonstration: {self._names_problem}')

    def on_pose(self, message: PoseStamped) -> None:
        self.session.on_tool_pose(message.header.stamp.to_sec())
        self.frame_id = message.header.frame_id or TOOL_FRAME

    def on_pair(self, joints: JointState, pose: PoseStamped) -> None:
        try:
            self.session.add(*sample_values(joints, pose), payload=(joints, pose),
                             pose_stamp=pose.header.stamp.to_sec())
        except ValueError as error:
            rospy.logwarn_throttle(5, f'record_demonstration: sample dropped: {error}')

    def on_scene(self, message) -> None:
        stamp = message.header.stamp.to_sec()
        for name, pose in zip(message.names, message.poses):
            self._object(stamp, name, pose.position, pose.orientation)

    def look_up(self, frames) -> None:
        """Each watched frame's latest transform, if fresh, as the object's pose."""
        if not self.session.recording:
            return
        now = rospy.get_time()
        for name in frames:
            try:
                found = self.tf.lookup_transform(self.base_frame, name, rospy.Time(0))
            except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
                continue
            stamp = found.header.stamp.to_sec() or now  # a chain of static transforms has no time
            if now - stamp <= self.params['objects_timeout']:
                self._object(stamp, name, found.transform.translation, found.transform.rotation)

    def _object(self, stamp, name, p, q) -> None:
        try:
            self.session.on_object(stamp, name, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
        except ValueError as error:
            rospy.logwarn_throttle(5, f'record_demonstration: object pose dropped: {error}')

    def on_joy(self, message: Joy) -> None:
        if self.button.update(message.buttons, time.monotonic()):
            self._done(self.session.toggle(), 'button')
        elif self.button.problem:
            rospy.logwarn_throttle(30, f'record_demonstration: {self.button.problem}')

    # -- requests -------------------------------------------------------------
    def _done(self, answer, source: str):
        """Log an answer, publish what it finished, re-prompt; return it."""
        if answer.finished is not None:
            self.publisher.publish(demonstration_to_msg(answer.finished, self.frame_id))
        log = rospy.loginfo if answer.success else rospy.logwarn
        log(f'record_demonstration ({source}): {answer.message}')
        if self.keyboard:
            print('\n' + keyboard_prompt(self.session.recording, self.session.pending), end='',
                  flush=True)
        return answer

    def _trigger(self, request):
        try:
            answer = self._done(request(), 'service')
            return TriggerResponse(answer.success, answer.message)
        except Exception as error:  # a node never dies on a request: answer and log it
            rospy.logerr(f'record_demonstration: internal error: {error!r}')
            return TriggerResponse(False, f'internal error: {error!r}')

    def on_save(self, request):
        try:
            extra = self._write_bag if (request.bag or self.params['save_bags']) else None
            answer = self._done(self.session.save(request.label, extra), 'service')
            return SaveDemonstrationResponse(answer.success, answer.message, answer.samples,
                                             answer.duration, answer.path, answer.extra_path)
        except Exception as error:
            rospy.logerr(f'record_demonstration: internal error: {error!r}')
            return SaveDemonstrationResponse(success=False, message=f'internal error: {error!r}')

    def _write_bag(self, demo, payloads) -> str:
        """The paired messages as a bag, at their stamps; named .active until closed."""
        os.makedirs(self.bag_directory, exist_ok=True)
        path = bag_file_name(self.bag_directory, demo.label)
        try:
            with rosbag.Bag(path + '.active', 'w') as bag:
                for joints, pose in payloads:
                    bag.write(self.topics[0], joints, joints.header.stamp)
                    bag.write(self.topics[1], pose, pose.header.stamp)
        except (OSError, rosbag.ROSBagException, ValueError) as error:
            if os.path.exists(path + '.active'):
                os.unlink(path + '.active')  # half a bag (a full disk): none at all
            raise OSError(getattr(error, 'errno', None) or errno.EIO,
                          getattr(error, 'strerror', None) or str(error), path) from error
        os.replace(path + '.active', path)
        return path

    def run(self) -> None:
        if self.keyboard:
            threading.Thread(target=self._keyboard, daemon=True).start()
        rospy.spin()

    def _keyboard(self) -> None:
        print(keyboard_prompt(False, False), end='', flush=True)
        while not rospy.is_shutdown():
            line = sys.stdin.readline()
            if not line:
                rospy.loginfo('record_demonstration: end of input, keyboard prompt off')
                self.keyboard = False
                return
            command, argument = keyboard_command(line, self.session.recording, self.session.pending)
            if command == 'save':
                extra = self._write_bag if self.params['save_bags'] else None
                self._done(self.session.save(argument, extra), 'keyboard')
            elif command:
                self._done(getattr(self.session, command)(), 'keyboard')
            else:
                print(argument + '\n' + keyboard_prompt(self.session.recording,
                                                        self.session.pending), end='', flush=True)

    def _on_shutdown(self) -> None:
        if self.session.recording or self.session.pending:
            rospy.logwarn(f'record_demonstration: shutting down with an unsaved demonstration '
                          f'({len(self.session.recorder)} samples): not saved')


def main() -> int:
    return run_adapter('record_demonstration', PARAMETERS, RecordDemonstration, run=lambda node: node.run() or 0)
