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
``launch/demonstrate.launch``; it exits when done. When it falls behind a
simulator running faster than real time, it halves the simulator's pace
(``<arm>/set_real_time_factor``, down to real time) before making that
demonstration again.
"""
from __future__ import annotations

import os

import actionlib
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from lfd_actions.arm import demonstrator, driver_profiles, plans
from lfd_actions.dataset import append_demonstration, count_lines, write_dataset
from lfd_actions.drivers import GENERATIONS
from lfd_actions.nodes.driver_link import DriverLink, sample_values
from lfd_actions.nodes.main_thread import work_beside_spin
from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.parameters import Parameter
from lfd_actions.record.recording import DemonstrationRecorder, append_boundaries, boundaries_path

PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation of the arm', choices=GENERATIONS),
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


class RosDriver(demonstrator.Driver):
    """The demonstrator's view of the arm: the driver's topics, fingers action and home service."""

    def __init__(self, link: DriverLink, rate: float):
        self.link, self.profile, self.rate = link, link.driver, rate
        self.home_name = link.name(link.driver.home_service)
        self.home_service = rospy.ServiceProxy(self.home_name, link.types.home)
        # mico_sim's pace (slow_down); latched: it arrives whenever the simulator connects
        self.pace = rospy.Publisher(link.name('set_real_time_factor'), Float64, queue_size=1, latch=True)
        self.asked_factor = 0.0

    def wait_for_arm(self, timeout: float) -> str:
        """'' when the driver answers, else what is missing."""
        if not self.link.fingers_client.wait_for_server(rospy.Duration(timeout)):
            return 'no fingers action server'
        try:
            rospy.wait_for_service(self.home_name, timeout)
        except rospy.ROSException:
            return 'no home service'
        deadline = rospy.get_time() + timeout
        while self.link.pose is None or self.link.velocity.get_num_connections() == 0:
            if rospy.is_shutdown() or rospy.get_time() > deadline:
                return 'no tool pose, or nobody listens to the velocity topic'
            rospy.sleep(0.05)
        return ''

    def joints(self):
        return self.link.joints

    def now(self) -> float:
        return rospy.get_time()

    def pose(self):
        pose = self.link.pose
        return None if pose is None else pose[1:]

    def send_twist(self, twist) -> None:
        self.link.publish_velocity(twist)

    def wait_until(self, time: float) -> None:
        remaining = time - rospy.get_time()
        if remaining > 0:
            rospy.sleep(remaining)

    def fingers(self, goal: str) -> bool:
        counts = self.profile.finger_open if goal == 'open' else self.profile.finger_closed
        asked = rospy.get_time()
        while self.link.joints_stamp < asked and not rospy.is_shutdown():  # a state from after now
            rospy.sleep(0.5 / self.profile.status_rate)
        if self.link.fingers_at(counts):
            return True  # already there (and no goal that the server would finish at once)
        client = self.link.fingers_client
        client.send_goal(self.link.fingers_goal((counts, counts)))
        if not client.wait_for_result(rospy.Duration(15.0)):
            client.cancel_goal()
            return False
        return client.get_state() in (actionlib.GoalStatus.SUCCEEDED, actionlib.GoalStatus.PREEMPTED)

    def home(self) -> bool:
        try:
            self.home_service()
        except rospy.ServiceException as error:
            rospy.logwarn(f'home failed: {error}')
            return False
        return True

    def ok(self) -> bool:
        return not rospy.is_shutdown()

    def slow_down(self) -> str:
        """Halve the simulator's real-time factor, down to real time ('' for a real driver, which
        has no ``real_time_factor``, or a simulator at real time or flat out)."""
        factor = rospy.get_param(self.link.name('real_time_factor'), None)
        if isinstance(factor, bool) or not isinstance(factor, (int, float)):
            return ''
        factor = min(float(factor), self.asked_factor or float(factor))
        if factor <= 1.0:
            return ''
        self.asked_factor = max(1.0, factor / 2.0)
        self.pace.publish(Float64(self.asked_factor))
        return (f'the simulator asked to run at {self.asked_factor:g}x real time, not {factor:g}x '
                '(this machine cannot keep up with it)')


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
        link = DriverLink(self.profile, params['arm'] or '/' + self.profile.node_name)
        self.driver = RosDriver(link, params['command_rate'] or self.profile.command_rate)
        self.recorder = DemonstrationRecorder(convention=self.profile.generation)
        self.pairing = link.pair(params['slop'], self.on_pair)

    def on_pair(self, joints: JointState, pose: PoseStamped) -> None:
        try:
            self.recorder.add(*sample_values(joints, pose))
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
    return run_adapter('demonstrate', PARAMETERS, Demonstrate, node_name='demonstrator',
                       run=lambda node: work_beside_spin(node.run, 'demonstrator', interrupted=1))
