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
not exceed the teleop's limits.
"""
from __future__ import annotations

import threading
import time

import actionlib
import message_filters
import numpy as np
import rospkg
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

from lfd_actions.arm import kinematics as kin
from lfd_actions.arm.driver_profiles import profile as driver_profile
from lfd_actions.dataset import DatasetError, read_dataset
from lfd_actions.msg import (PerformActionAction, PerformActionFeedback, PerformActionResult,
                             PrimitiveOutcome)
from lfd_actions.nodes.conversions import demonstration_from_msg, demonstration_to_msg
from lfd_actions.nodes.demonstrate import _OrderedActionClient
from lfd_actions.nodes.driver_messages import driver_types, twist_values, velocity_message
from lfd_actions.nodes.node_parameters import private_parameters
from lfd_actions.nodes.perform_classify import Namer
from lfd_actions.parameters import Parameter, describe
from lfd_actions.perform.library import MODES, Library, Limits
from lfd_actions.perform.performer import Options, Performer, Request, stretches
from lfd_actions.perform.primitive import Workspace
from lfd_actions.perform.tracking import POSE_TIMEOUT, Arm, Gains
from lfd_actions.record.recording import KINOVA_TO_JACO_FINGER, DemonstrationRecorder, joint_order
from lfd_actions.teleop.config import TeleopSettings

TELEOP = TeleopSettings()
PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation of the arm', choices=('jaco', 'kinova')),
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
]


class RosArm(Arm):
    """The driver's topics and fingers action; ``halt`` makes every later command a zero one."""

    def __init__(self, profile, arm: str):
        self.profile, self.rate = profile, profile.command_rate
        self.types = driver_types(profile.generation)
        self.velocity = rospy.Publisher(f'{arm}/{profile.velocity_topic}', self.types.velocity, queue_size=1)
        self.finger_client = _OrderedActionClient(f'{arm}/{profile.fingers_action}',
                                                          self.types.fingers_action)
        self.lock = threading.Lock()
        self.halted = False
        self.latest_pose = self.latest_joints = self.latest_fingers = None
        self.pose_arrival = 0.0  # time.monotonic() of the latest pose's arrival

    def on_pose(self, message: PoseStamped) -> None:
        p, q = message.pose.position, message.pose.orientation
        self.latest_pose = (message.header.stamp.to_sec(), np.array([p.x, p.y, p.z]),
                            kin.quaternion_to_matrix([q.x, q.y, q.z, q.w]))
        self.pose_arrival = time.monotonic()

    def pose_stale(self, timeout: float = POSE_TIMEOUT) -> bool:
        """Stale on the driver's clock and on the wall clock: on simulated time a busy machine can
        deliver /clock ahead of the poses, and a simulator running fast makes 2 s of its clock short."""
        return super().pose_stale(timeout) and time.monotonic() - self.pose_arrival > timeout

    def on_joints(self, message: JointState) -> None:
        try:
            order = joint_order(message.name)
        except ValueError:
            return
        arm = np.array([message.position[i] for i in order[:6]])
        fingers = np.array([message.position[i] for i in order[6:8]])
        if self.profile.generation == 'kinova':
            arm, fingers = kin.raw_to_joint(arm), fingers * KINOVA_TO_JACO_FINGER
        self.latest_joints, self.latest_fingers = arm, fingers

    def now(self) -> float:
        return rospy.get_time()

    def pose(self):
        return self.latest_pose

    def joints(self):
        return self.latest_joints

    def fingers(self):
        return self.latest_fingers

    def send_twist(self, twist) -> None:
        with self.lock:
            values = [0.0] * 6 if self.halted else [float(v) for v in twist]
            self.velocity.publish(velocity_message(self.types.velocity, values))

    def halt(self) -> None:
        """Zero now, and nothing but zero until ``resume``."""
        with self.lock:
            self.halted = True
            self.velocity.publish(velocity_message(self.types.velocity, [0.0] * 6))
        self.finger_client.cancel_all_goals()

    def resume(self) -> None:
        with self.lock:
            self.halted = False

    def send_fingers(self, angles) -> None:
        open_angle = kin.JACO_FINGER_OPEN * kin.JACO_RAD_PER_COUNT
        closed_angle = kin.JACO_FINGER_CLOSED * kin.JACO_RAD_PER_COUNT
        share = np.clip((np.asarray(angles) - open_angle) / (closed_angle - open_angle), 0.0, 1.0)
        counts = self.profile.finger_open + share * (self.profile.finger_closed - self.profile.finger_open)
        goal = self.types.fingers_goal()
        goal.fingers.finger1, goal.fingers.finger2 = float(counts[0]), float(counts[1])
        with self.lock:
            if not self.halted:
                self.finger_client.send_goal(goal)

    def fingers_busy(self) -> bool:
        return self.finger_client.simple_state != actionlib.SimpleGoalState.DONE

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
        arm = params['arm'] or '/' + self.profile.node_name
        self.arm = RosArm(self.profile, arm)
        self.recorder = DemonstrationRecorder(convention=self.profile.generation)
        self.last_pair = 0.0  # the stamp of the latest joint states paired with a tool pose
        joints = message_filters.Subscriber(self.profile.joint_states_topic(arm), JointState)
        poses = message_filters.Subscriber(f'{arm}/{self.profile.tool_pose_topic}', PoseStamped)
        poses.registerCallback(self.arm.on_pose)
        joints.registerCallback(self.arm.on_joints)
        self.sync = message_filters.ApproximateTimeSynchronizer([joints, poses], 50, params['slop'])
        self.sync.registerCallback(self.on_pair)
        self.operator = ''
        self.operator_topic = f'{arm}/{self.profile.velocity_topic}'
        rospy.Subscriber(self.operator_topic, self.arm.types.velocity, self.on_command, queue_size=10)
        self.namer = Namer() if params['classify'] else None
        self.server = actionlib.SimpleActionServer('perform_action', PerformActionAction, self.execute,
                                                   auto_start=False)
        self.server.register_preempt_callback(self.arm.halt)
        self.server.start()
        rospy.loginfo(f'perform_action: ready, {len(dataset)} demonstrations of '
                      f'{", ".join(self.library.labels) or "no label"} from {path}')

    def on_pair(self, joints: JointState, pose: PoseStamped) -> None:
        p, q = pose.pose.position, pose.pose.orientation
        self.last_pair = joints.header.stamp.to_sec()
        try:
            self.recorder.add(joints.header.stamp.to_sec(), joints.name, joints.position, joints.velocity,
                              joints.effort, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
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
        values = twist_values(message) if hasattr(message, 'twist') else (
            message.twist_linear_x, message.twist_linear_y, message.twist_linear_z,
            message.twist_angular_x, message.twist_angular_y, message.twist_angular_z)
        if any(v != 0.0 for v in values) and self.server.is_active() and not self.operator:
            self.operator = caller or 'another node'
            self.arm.halt()

    def should_stop(self) -> str:
        if self.operator:
            return f'the operator took over ({self.operator} commands the arm)'
        if self.server.is_preempt_requested():
            return 'cancelled'
        return ''

    def execute(self, goal) -> None:
        self.operator = ''
        self.arm.resume()
        result = PerformActionResult()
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
        self.wait_for_samples(max((o.end for o in outcomes), default=0.0))
        self.finish(result, outcomes)
        if self.server.is_preempt_requested():
            self.server.set_preempted(result, result.message)
        elif result.success:
            self.server.set_succeeded(result, result.message)
        else:
            self.server.set_aborted(result, result.message)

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
        try:
            recording = self.recorder.finish('x')
        except ValueError:
            recording = None
        errors, performed = [], []
        for outcome in outcomes:
            moved = outcome.reposition
            entry = PrimitiveOutcome(label=outcome.label, success=outcome.success, message=outcome.message,
                                     tracking_error_rms=outcome.tracking_error_rms,
                                     tracking_error_max=outcome.tracking_error_max, seconds=outcome.seconds,
                                     scale=outcome.plan.scale if outcome.plan else 0.0, repositioned=moved is not None,
                                     reposition_distance=outcome.reposition_distance,
                                     reposition_seconds=max(0.0, moved.end - moved.start) if moved else 0.0)
            if outcome.tracking is not None:
                errors.extend(outcome.tracking.errors)
            if recording is not None and outcome.plan is not None:
                entry.start_index = int(np.searchsorted(recording.times, outcome.start, 'left'))
                entry.end_index = int(np.searchsorted(recording.times, outcome.end, 'right'))
                if moved is not None:
                    entry.reposition_start_index = int(np.searchsorted(recording.times, moved.start, 'left'))
                    entry.reposition_end_index = min(entry.start_index, int(np.searchsorted(recording.times,
                                                                                            moved.end, 'right')))
                if entry.end_index - entry.start_index >= 2:
                    performed.append((entry, recording.sliced(entry.start_index, entry.end_index)))
            result.outcomes.append(entry)
        if recording is not None and performed:
            # the whole: from the first part (or the move to its start) to the last part's end
            first = performed[0][0].reposition_start_index if performed[0][0].repositioned else \
                performed[0][0].start_index
            last = performed[-1][0].end_index
            whole = recording.sliced(first, last, '|'.join(entry.label for entry, _ in performed))
            for entry, _ in performed:
                entry.start_index, entry.end_index = entry.start_index - first, entry.end_index - first
                if entry.repositioned:
                    entry.reposition_start_index -= first
                    entry.reposition_end_index -= first
            result.performed = demonstration_to_msg(whole)
            if self.namer is not None:
                runs = [[performed[k] for k in run] for run in stretches([e.repositioned for e, _ in performed])]
                result.recognized = self.namer.name(
                    [(entry, part) for entry, part in performed],
                    [whole.sliced(run[0][0].start_index, run[-1][0].end_index) for run in runs],
                    [len(run) for run in runs])
        result.tracking_error_rms = float(np.sqrt(np.mean(np.square(errors)))) if errors else 0.0
        result.tracking_error_max = float(np.max(errors)) if errors else 0.0
        failed = [o for o in outcomes if not o.success]
        result.success = bool(outcomes) and not failed
        moves = [f'{o.label} after repositioning {100 * o.reposition_distance:.0f} cm' for o in outcomes
                 if o.success and o.reposition is not None]
        result.message = ('performed ' + ', '.join(o.label for o in outcomes) +
                          (f' ({"; ".join(moves)})' if moves else '')) if not failed else \
            '; '.join(f'{o.label}: {o.message}' for o in failed)


def main() -> int:
    rospy.init_node('perform_action')
    try:
        params = private_parameters(PARAMETERS)
        PerformActionNode(params)
    except (ValueError, DatasetError) as error:
        rospy.logfatal(f'perform_action: {error}')
        return 1
    rospy.loginfo('perform_action:\n' + describe(PARAMETERS, params))
    rospy.spin()
    return 0
