"""demonstrate: scripted demonstrations through the arm driver's interface, recorded to a dataset.

Drives the arm (the simulator, or a real arm if you dare) as a person with
the joystick would (``lfd_actions.arm.demonstrator``): the driver's Cartesian
velocity topic at the joystick's rate, its fingers action and home service.
It records what the driver publishes, the joint states (``joint_states``, or
``<arm>/out/joint_state`` for kinova) paired with the tool pose by approximate
time (message_filters), through
``lfd_actions.record.recording``, and appends each demonstration to ``~output``.
Chained demonstrations (``~chain``) are labelled ``a|b|c`` and their true
boundaries go to ``OUTPUT.boundaries.jsonl``. Run it on simulated time with
``launch/demonstrate.launch``; it exits when done.
"""
from __future__ import annotations

import importlib
import os
import threading

import actionlib
import message_filters
import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped, TwistStamped
from sensor_msgs.msg import JointState

from lfd_actions.arm import demonstrator, driver_profiles, kinematics, plans
from lfd_actions.dataset import append_demonstration, write_dataset
from lfd_actions.nodes.main_thread import work_beside_spin
from lfd_actions.nodes.node_parameters import private_parameters
from lfd_actions.parameters import Parameter, describe
from lfd_actions.record.recording import (DemonstrationRecorder, append_boundaries, boundaries_path,
                                          count_lines, joint_order)

PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation of the arm', choices=('jaco', 'kinova')),
    Parameter('arm', '', '', 'the driver node\'s namespace; empty: /mico_arm_driver or /m1n6s200_driver'),
    Parameter('output', '', '', 'dataset file to append to (required)'),
    Parameter('overwrite', False, '', 'start ~output afresh instead of appending'),
    Parameter('primitives', 'lift,push,sweep,grasp', '', 'comma-separated primitives to demonstrate'),
    Parameter('count', 10, '', 'demonstrations of each primitive (or chains)', minimum=1),
    Parameter('chain', False, '', 'perform the primitives one after another as one demonstration'),
    Parameter('pauses', True, '', 'rest 0.5-1.5 s between chained primitives'),
    Parameter('seed', 0, '', 'seeds start poses, distances, speeds and wobble'),
    Parameter('command_rate', 0.0, 'Hz', 'velocity command rate; 0: the driver\'s (40 jaco, 100 kinova)',
              minimum=0.0),
    Parameter('slop', 0.01, 's', 'joint states and tool pose pair when this close in time', minimum=0.0),
]


class _OrderedActionClient(actionlib.SimpleActionClient):
    """SimpleActionClient without its send_goal race.

    It learns its goal handle only when ``send_goal`` returns, but the
    server's answer may come first (a fast simulated arm, a busy machine):
    the client then drops the transition ("not tracking") and can miss the
    result. Transitions here wait until ``send_goal`` has returned.
    """

    def __init__(self, *args, **kwargs):
        self._sending = threading.RLock()
        super().__init__(*args, **kwargs)

    def send_goal(self, *args, **kwargs):
        with self._sending:
            super().send_goal(*args, **kwargs)

    def _handle_transition(self, gh):
        with self._sending:
            super()._handle_transition(gh)

    def _handle_feedback(self, gh, feedback):
        with self._sending:
            super()._handle_feedback(gh, feedback)


class RosDriver(demonstrator.Driver):
    """The demonstrator's view of the arm: the driver's topics, action and service."""

    def __init__(self, profile, arm: str, rate: float):
        self.profile, self.rate = profile, rate
        package = 'jaco_msgs' if profile.generation == 'jaco' else 'kinova_msgs'
        self.msgs = importlib.import_module(package + '.msg')
        srvs = importlib.import_module(package + '.srv')
        self.velocity_type = TwistStamped if profile.generation == 'jaco' else self.msgs.PoseVelocity
        self.velocity = rospy.Publisher(f'{arm}/{profile.velocity_topic}', self.velocity_type, queue_size=1)
        self.finger_client = _OrderedActionClient(f'{arm}/{profile.fingers_action}',
                                                          self.msgs.SetFingersPositionAction)
        self.home_service = rospy.ServiceProxy(f'{arm}/{profile.home_service}', srvs.HomeArm)
        self.home_name = f'{arm}/{profile.home_service}'
        self.latest_pose = None
        self.latest_joints = None
        self.latest_fingers = None
        self.joints_stamp = -1.0

    def wait_for_arm(self, timeout: float) -> str:
        """'' when the driver answers, else what is missing."""
        if not self.finger_client.wait_for_server(rospy.Duration(timeout)):
            return 'no fingers action server'
        try:
            rospy.wait_for_service(self.home_name, timeout)
        except rospy.ROSException:
            return 'no home service'
        deadline = rospy.get_time() + timeout
        while self.latest_pose is None or self.velocity.get_num_connections() == 0:
            if rospy.is_shutdown() or rospy.get_time() > deadline:
                return 'no tool pose, or nobody listens to the velocity topic'
            rospy.sleep(0.05)
        return ''

    def on_pose(self, message: PoseStamped) -> None:
        p, q = message.pose.position, message.pose.orientation
        self.latest_pose = (np.array([p.x, p.y, p.z]), kinematics.quaternion_to_matrix([q.x, q.y, q.z, q.w]))

    def on_joints(self, message: JointState) -> None:
        try:
            order = joint_order(message.name)
        except ValueError:
            return
        arm = np.array([message.position[i] for i in order[:6]])
        self.latest_fingers = np.array([message.position[i] for i in order[6:8]])
        self.latest_joints = arm if self.profile.generation == 'jaco' else kinematics.raw_to_joint(arm)
        self.joints_stamp = message.header.stamp.to_sec()

    def joints(self):
        return self.latest_joints

    def now(self) -> float:
        return rospy.get_time()

    def pose(self):
        return self.latest_pose

    def send_twist(self, twist) -> None:
        if self.profile.generation == 'jaco':
            message = TwistStamped()
            message.header.stamp = rospy.Time.now()
            (message.twist.linear.x, message.twist.linear.y, message.twist.linear.z,
             message.twist.angular.x, message.twist.angular.y, message.twist.angular.z) = twist.tolist()
        else:
            message = self.msgs.PoseVelocity(*twist.tolist())
        self.velocity.publish(message)

    def wait_until(self, time: float) -> None:
        remaining = time - rospy.get_time()
        if remaining > 0:
            rospy.sleep(remaining)

    def fingers(self, goal: str) -> bool:
        counts = self.profile.finger_open if goal == 'open' else self.profile.finger_closed
        span = self.profile.counts_to_angle(self.profile.finger_closed - self.profile.finger_open)
        asked = rospy.get_time()
        while self.joints_stamp < asked and not rospy.is_shutdown():  # a state from after now
            rospy.sleep(0.5 / self.profile.status_rate)
        if np.max(np.abs(self.latest_fingers - self.profile.counts_to_angle(counts))) < 0.01 * span:
            return True  # already there (and no goal that the server would finish at once)
        request = self.msgs.SetFingersPositionGoal()
        request.fingers.finger1 = request.fingers.finger2 = counts
        self.finger_client.send_goal(request)
        if not self.finger_client.wait_for_result(rospy.Duration(15.0)):
            self.finger_client.cancel_goal()
            return False
        return self.finger_client.get_state() in (actionlib.GoalStatus.SUCCEEDED, actionlib.GoalStatus.PREEMPTED)

    def home(self) -> bool:
        try:
            self.home_service()
        except rospy.ServiceException as error:
            rospy.logwarn(f'home failed: {error}')
            return False
        return True

    def ok(self) -> bool:
        return not rospy.is_shutdown()


class Demonstrate:
    """The adapter: parameters, pairing of the driver's topics, the recording loop."""

    def __init__(self, params: dict):
        self.params = params
        self.profile = driver_profiles.profile(params['driver'])
        self.labels = [p.strip() for p in params['primitives'].split(',') if p.strip()]
        self.plan = plans.schedule(self.labels, params['count'], params['chain'])
        if not params['output']:
            raise ValueError('parameter ~output must name the dataset file to write')
        self.output = os.path.abspath(params['output'])
        arm = params['arm'] or '/' + self.profile.node_name
        rate = params['command_rate'] or self.profile.command_rate
        self.driver = RosDriver(self.profile, arm, rate)
        self.recorder = DemonstrationRecorder(convention=self.profile.generation)
        joints = message_filters.Subscriber(self.profile.joint_states_topic(arm), JointState)
        poses = message_filters.Subscriber(f'{arm}/{self.profile.tool_pose_topic}', PoseStamped)
        poses.registerCallback(self.driver.on_pose)
        joints.registerCallback(self.driver.on_joints)
        self.sync = message_filters.ApproximateTimeSynchronizer([joints, poses], 50, params['slop'])
        self.sync.registerCallback(self.on_pair)

    def on_pair(self, joints: JointState, pose: PoseStamped) -> None:
        p, q = pose.pose.position, pose.pose.orientation
        try:
            self.recorder.add(joints.header.stamp.to_sec(), joints.name, joints.position,
                              joints.velocity, joints.effort, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
        except ValueError as error:
            rospy.logwarn_throttle(2.0, f'sample skipped: {error}')

    def run(self) -> int:
        missing = self.driver.wait_for_arm(30.0)
        if missing:
            rospy.logfatal(f'demonstrate: the arm driver does not answer: {missing}')
            return 1
        if self.params['overwrite']:
            write_dataset(self.output, [])
        recordings = demonstrator.make_demonstrations(
            self.driver, self.recorder, self.plan, self.params['seed'], self.params['pauses'],
            self.profile.status_rate, log=rospy.logwarn)
        for number, recording in enumerate(recordings, start=1):
            demo = recording.demonstration
            try:
                append_demonstration(self.output, demo)
                if self.params['chain']:
                    append_boundaries(boundaries_path(self.output), {
                        'line': count_lines(self.output), 'label': demo.label,
                        'segments': recording.segments, 'seed': self.params['seed'],
                        'parameters': [p.parameters for p in recording.plans]})
            except OSError as error:  # a full disk: what is written stays, the rest is not made
                rospy.logfatal(f'demonstrate: could not append demonstration {number} to '
                               f'{self.output}: {error.strerror or error}; the {number - 1} '
                               'before it are there; stopping')
                return 1
            rospy.loginfo(f'demonstration {number}/{len(self.plan)}: {demo.label}, {len(demo)} samples, '
                          f'{demo.times[-1] - demo.times[0]:.1f} s')
        if rospy.is_shutdown():
            return 1
        rospy.loginfo(f'demonstrate: wrote {len(self.plan)} demonstrations to {self.output}')
        return 0


def main() -> int:
    rospy.init_node('demonstrator')
    try:
        params = private_parameters(PARAMETERS)
        node = Demonstrate(params)
    except ValueError as error:
        rospy.logfatal(f'demonstrate: {error}')
        return 1
    rospy.loginfo('demonstrate:\n' + describe(PARAMETERS, params))
    return work_beside_spin(node.run, 'demonstrator', interrupted=1)
