"""perform_action: perform learned primitives from wherever the arm is (actionlib server).

Serves ``perform_action`` (lfd_actions/PerformAction): each goal's
primitives are planned from the label's stored demonstrations
(``lfd_actions.perform``; one that does not fit from where the arm is is
performed after a move to the nearest start from which it does, reported
in the feedback and the outcome, its samples apart from the primitive's)
and followed in closed loop through the driver's
Cartesian velocity topic at its command rate, the fingers through its
fingers action, both driver generations. What the driver publishes
(the joint states, ``joint_states`` or kinova's ``<arm>/out/joint_state``,
paired with the tool pose) is recorded as the recorder
does, and ``classify_action`` (when running) names each primitive's part.

Safety, as the teleop's: a cancel or a new goal sends a zero command at once
(from actionlib's callback thread, before the running goal even notices);
a non-zero command on the driver's velocity topic from any other node (the
teleop, the command guard, a person's script: told apart by the message's
``callerid``) aborts the goal, since the operator has taken over; the tool
speed never exceeds ``~max_linear_speed``/``~max_angular_speed``, which may
not exceed the teleop's limits. A second server, ``perform_task``
(``lfd_actions.nodes.perform_task``), performs a task's program with the
same arm and the same safety; one goal at a time, of either.
"""
from __future__ import annotations

import threading
import time
from dataclasses import asdict

import actionlib
import numpy as np
import rospkg
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from lfd_actions.arm.driver_profiles import profile as driver_profile
from lfd_actions.dataset import DatasetError, read_dataset
from lfd_actions.drivers import GENERATIONS
from lfd_actions.msg import (PerformActionAction, PerformActionFeedback, PerformActionResult,
                             PrimitiveOutcome)
from lfd_actions.nodes.conversions import demonstration_from_msg, demonstration_to_msg
from lfd_actions.nodes.driver_link import DriverLink, sample_values
from lfd_actions.nodes.driver_messages import velocity_values
from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.nodes.perform_classify import Namer
from lfd_actions.nodes.perform_task import TaskServer
from lfd_actions.parameters import Parameter
from lfd_actions.perform.library import MODES, Library, Limits
from lfd_actions.perform.performer import Options, Performer, Request, stretches
from lfd_actions.perform.primitive import Workspace
from lfd_actions.perform.results import goal_result
from lfd_actions.perform.tracking import POSE_TIMEOUT, Arm, Gains
from lfd_actions.record.recording import DemonstrationRecorder
from lfd_actions.teleop.config import TeleopSettings

TELEOP = TeleopSettings()
PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation of the arm', choices=GENERATIONS),
    Parameter('arm', '', '', 'the driver node\'s namespace; empty: /mico_arm_driver or /m1n6s200_driver'),
    Parameter('dataset', '', '', 'dataset file of the demonstrations to perform; "": the embedded default'),
    Parameter('mode', 'nearest', '', 'which demonstrations: the nearest start that fits, or all averaged',
              choices=MODES),
    Parameter('max_linear_speed', 0.2, 'm/s', 'tool speed limit (the MICO\'s; at most the teleop\'s)',
              minimum=0.01, maximum=TELEOP.max_linear_speed),
    Parameter('max_angular_speed', 0.6, 'rad/s', 'tool turn rate limit (at most the teleop\'s)',
              minimum=0.01, maximum=TELEOP.max_angular_speed),
    Parameter('position_gain', 4.0, '1/s', 'feedback on the position error', minimum=0.0),
    Parameter('orientation_gain', 3.0, '1/s', 'feedback on the orientation error', minimum=0.0),
    Parameter('reach', 0.70, 'm', 'the tool stays this close to the shoulder (then the kinematic check)',
              minimum=0.1),
    Parameter('floor', 0.02, 'm', 'the tool stays this high above the table (z in mico_link_base)'),
    Parameter('max_reposition', 0.40, 'm', 'farthest the hand first moves to a start from which a primitive '
              'fits (0: never)', minimum=0.0),
    Parameter('classify', True, '', 'have classify_action (if running) name what was performed'),
    Parameter('slop', 0.01, 's', 'joint states and tool pose pair when this close in time', minimum=0.0),
    Parameter('object_timeout', 1.0, 's', 'perform_task: an object\'s TF older than this is not where it is now',
              minimum=0.0),
]


class RosArm(Arm):
    """The driver through its link (``nodes.driver_link``); ``halt`` makes every later command a zero one."""

    def __init__(self, link: DriverLink):
        self.link, self.rate = link, link.driver.command_rate
        self.lock = threading.Lock()
        self.halted = False

    def pose_stale(self, timeout: float = POSE_TIMEOUT) -> bool:
        """Stale on the driver's clock and on the wall clock: on simulated time a busy machine can
        deliver /clock ahead of the poses, and a simulator running fast makes 2 s of its clock short."""
        return super().pose_stale(timeout) and time.monotonic() - self.link.pose_arrival > timeout

    def now(self) -> float:
        return rospy.get_time()

    def pose(self):
        return self.link.pose

    def joints(self):
        return self.link.joints

    def fingers(self):
        return self.link.fingers

    def send_twist(self, twist) -> None:
        with self.lock:
            self.link.publish_velocity([0.0] * 6 if self.halted else twist)

    def halt(self) -> None:
        """Zero now, and nothing but zero until ``resume``."""
        with self.lock:
            self.halted = True
            self.link.publish_velocity([0.0] * 6)
        self.link.fingers_client.cancel_all_goals()

    def resume(self) -> None:
        with self.lock:
            self.halted = False

    def send_fingers(self, angles) -> None:
        goal = self.link.fingers_goal(self.link.driver.counts_from_2016(angles))
        with self.lock:
            if not self.halted:
                self.link.fingers_client.send_goal(goal)

    def fingers_busy(self) -> bool:
        return self.link.fingers_client.simple_state != actionlib.SimpleGoalState.DONE

    def wait_until(self, time: float) -> None:
        remaining = time - rospy.get_time()
        if remaining > 0:
            rospy.sleep(remaining)

    def ok(self) -> bool:
        return not rospy.is_shutdown()


class PerformActionNode:
    """Parameters, the driver's topics, the recorder and the action server around ``Performer``."""

    def __init__(self, params: dict):
        self.params = params
        self.profile = driver_profile(params['driver'])
        path = params['dataset'] or rospkg.RosPack().get_path('lfd_actions') + '/data/default_demonstrations.csv'
        dataset = read_dataset(path)
        for problem in dataset.problems:
            rospy.logwarn(f'perform_action: skipped {problem}')
        self.library = Library(dataset.demonstrations, path)
        options = Options(Workspace(params['reach'], params['floor']),
                          Limits(params['max_linear_speed'], params['max_angular_speed']),
                          Gains(params['position_gain'], params['orientation_gain']), params['mode'],
                          params['max_reposition'])
        self.performer = Performer(self.library, options)
        link = DriverLink(self.profile, params['arm'] or '/' + self.profile.node_name)
        self.arm = RosArm(link)
        self.recorder = DemonstrationRecorder(convention=self.profile.generation)
        self.last_pair = 0.0  # the stamp of the latest joint states paired with a tool pose
        self.pairing = link.pair(params['slop'], self.on_pair)
        self.operator = ''
        self.busy = threading.Lock()  # one goal at a time, of either server
        self.server = actionlib.SimpleActionServer('perform_action', PerformActionAction, self.execute,
                                                   auto_start=False)
        self.server.register_preempt_callback(self.arm.halt)
        self.tasks = TaskServer(self)
        self.operator_topic = link.name(self.profile.velocity_topic)
        rospy.Subscriber(self.operator_topic, link.types.velocity, self.on_command, queue_size=10)
        self.namer = Namer() if params['classify'] else None
        self.server.start()
        rospy.loginfo(f'perform_action: ready, {len(dataset)} demonstrations of '
                      f'{", ".join(self.library.labels) or "no label"} from {path}')

    def on_pair(self, joints: JointState, pose: PoseStamped) -> None:
        self.last_pair = joints.header.stamp.to_sec()
        try:
            self.recorder.add(*sample_values(joints, pose))
        except ValueError as error:
            rospy.logwarn_throttle(2.0, f'perform_action: sample skipped: {error}')

    def wait_for_samples(self, end: float) -> None:
        """Until a pair stamped at or after ``end`` is recorded (the last samples in flight), or POSE_TIMEOUT."""
        started, wall = self.arm.now(), time.monotonic()
        while self.last_pair < end and not rospy.is_shutdown() and \
                (self.arm.now() - started < POSE_TIMEOUT or time.monotonic() - wall < POSE_TIMEOUT):
            rospy.sleep(1.0 / self.profile.status_rate)

    def on_command(self, message) -> None:
        """Another node's non-zero command on the driver's topic: the operator takes over."""
        caller = message._connection_header.get('callerid', '') if message._connection_header else ''
        if caller == rospy.get_name():
            return
        if any(v != 0.0 for v in velocity_values(message)) and (self.server.is_active() or self.tasks.active()) \
                and not self.operator:
            self.operator = caller or 'another node'
            self.arm.halt()

    def should_stop(self, server=None) -> str:
        """Why the goal of ``server`` (perform_action's by default) must stop now, or ''."""
        if self.operator:
            return f'the operator took over ({self.operator} commands the arm)'
        if (server or self.server).is_preempt_requested():
            return 'cancelled'
        return ''

    def execute(self, goal) -> None:
        result = PerformActionResult()
        if not self.busy.acquire(blocking=False):
            result.success, result.message = False, 'another goal is being performed'
            self.server.set_aborted(result, result.message)
            return
        try:
            self.operator = ''
            self.arm.resume()
            requests, problem = self.requests(goal)
            if not problem and self.arm.pose_stale():
                problem = f'no driver: no fresh tool pose on {self.profile.tool_pose_topic} of the arm'
            speed = goal.speed_scale or 1.0
            if not problem and not 0 < speed <= 3.0:
                problem = f'speed_scale must be in (0, 3], got {goal.speed_scale:g}'
            if problem:
                self.arm.send_twist(np.zeros(6))
                result.success, result.message = False, problem
                self.server.set_aborted(result, problem)
                return
            self.recorder.start()
            outcomes = self.performer.perform(
                self.arm, requests, speed, self.should_stop,
                lambda index, progress, error, moving: self.server.publish_feedback(
                    PerformActionFeedback(index, requests[index].label, progress, error, moving)),
                lambda index, label, time: self.recorder.mark(label, time))
        finally:
            self.busy.release()
        self.wait_for_samples(max((o.end for o in outcomes), default=0.0))
        self.finish(result, outcomes)
        self.end_goal(self.server, result)

    @staticmethod
    def end_goal(server, result) -> None:
        """``server``'s goal answered with ``result``: preempted if it was cancelled, else by its success."""
        if server.is_preempt_requested():
            server.set_preempted(result, result.message)
        elif result.success:
            server.set_succeeded(result, result.message)
        else:
            server.set_aborted(result, result.message)

    def requests(self, goal):
        if goal.demonstration.samples:
            try:
                demo = demonstration_from_msg(goal.demonstration)
            except ValueError as error:
                return [], f'the demonstration cannot be used: {error}'
            label = demo.label or (goal.primitives[0] if goal.primitives else 'demonstration')
            requests = [Request(label, demonstration=demo)]
        else:
            requests = [Request(label) for label in goal.primitives]
        if not requests:
            return [], 'no primitives given (and no demonstration)'
        if goal.use_goal_pose:
            if len(requests) > 1:
                return [], 'a goal pose needs exactly one primitive'
            p, q = goal.goal_pose.position, goal.goal_pose.orientation
            requests[0].goal = (np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w]))
        return requests, ''

    def finish(self, result, outcomes) -> None:
        """The result of ``outcomes`` (``perform.results``), with the recording and the classifier's names."""
        try:
            recording = self.recorder.finish('x')
        except ValueError:
            recording = None
        answer = goal_result(outcomes, recording)
        result.outcomes = [PrimitiveOutcome(**asdict(part)) for part in answer.parts]
        if answer.whole is not None:
            result.performed = demonstration_to_msg(answer.whole)
            if self.namer is not None:
                named = [(result.outcomes[index], part) for index, part in answer.performed]
                runs = [[named[k] for k in run] for run in stretches([entry.repositioned for entry, _ in named])]
                result.recognized = self.namer.name(
                    named, [answer.whole.sliced(run[0][0].start_index, run[-1][0].end_index) for run in runs],
                    [len(run) for run in runs])
        result.tracking_error_rms, result.tracking_error_max = answer.tracking_error_rms, answer.tracking_error_max
        result.success, result.message = answer.success, answer.message


def main() -> int:
    return run_adapter('perform_action', PARAMETERS, PerformActionNode, (ValueError, DatasetError))
