"""mico_sim: a simulated MICO that offers its driver's interface (node ``mico_arm_driver``).

``~driver`` picks the generation (``lfd_actions.arm.driver_profiles``): ``jaco``
(the 2016 lab driver, default) or ``kinova`` (kinova-ros noetic; run the node
as ``m1n6s200_driver``). Topics, the fingers action and the home service are
the driver's, under the node's private namespace; like the driver, the joint
states go out on ``~out/joint_state``, which the 2016 lab's launch remaps to
``/joint_states`` and Kinova's leaves there (``launch/sim.launch`` does the
same, ``DriverProfile.joint_states_topic``). Private services ``~reset``
(std_srvs/Empty) and ``~pause`` (std_srvs/SetBool) come on top, a new
pace on ``~set_real_time_factor`` (std_msgs/Float64; ``~real_time_factor``
then says it), and the
scene's objects on ``~objects`` (lfd_actions/SceneObjects) and as TF frames
(one per object, named after it, in the base frame), and drawn for RViz on
``~markers`` (visualization_msgs/MarkerArray, ``lfd_actions.arm.scene_markers``).
``~task`` sets up one of the study's scenes (``lfd_actions.study.tasks``).
``~gui`` shows the simulation in a PyBullet window of its own process
(``lfd_actions.arm.window``); whether it keeps real time is watched
(``lfd_actions.arm.pacing``) and said in the log when it does not.

With ``~publish_clock`` the node publishes ``/clock`` from the simulation and
stamps everything with simulated time (run the others with
``use_sim_time``); ``~real_time_factor`` 0 then runs as fast as it can.
"""
from __future__ import annotations

import math
import os
import threading
import time

import actionlib
import rospkg
import rospy
from geometry_msgs.msg import Point, Pose, PoseStamped, TransformStamped, Twist
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Empty, EmptyResponse, SetBool, SetBoolResponse
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from lfd_actions.arm import driver_profiles, kinematics
from lfd_actions.arm.driver_profiles import FingerGoal
from lfd_actions.arm.pacing import RealTimePacer
from lfd_actions.arm.scene import Scene, connect, disconnect
from lfd_actions.arm.scene_markers import scene_markers
from lfd_actions.arm.simulation import CommandRejected, MicoSimulation
from lfd_actions.arm.window import Window
from lfd_actions.drivers import GENERATIONS
from lfd_actions.msg import SceneObjects
from lfd_actions.nodes.driver_messages import driver_types, velocity_values
from lfd_actions.nodes.main_thread import work_beside_spin
from lfd_actions.nodes.node_parameters import private_parameters
from lfd_actions.parameters import Parameter, describe
from lfd_actions.study.tasks import spread_scene, task

PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation whose interface to offer', choices=GENERATIONS),
    Parameter('gui', False, '', 'open the PyBullet window (needs a display; its own process, the '
              'physics stays headless)'),
    Parameter('urdf', '', '', 'arm model in the 2016 naming and angles (both interfaces use it); '
              'empty: the package\'s urdf/mico.urdf'),
    Parameter('publish_clock', False, '', 'publish /clock and stamp with simulated time'),
    Parameter('real_time_factor', 1.0, '', 'simulated seconds per wall second; 0: as fast as possible',
              minimum=0.0),
    Parameter('time_step', 0.005, 's', 'physics and control step', minimum=0.001, maximum=0.02),
    Parameter('command_timeout', 0.25, 's', 'stop this long after the last velocity command', minimum=0.0),
    Parameter('max_linear_speed', 0.2, 'm/s', 'tool speed limit (faster commands are scaled down)',
              minimum=0.0),
    Parameter('max_angular_speed', 1.0, 'rad/s', 'tool turn-rate limit', minimum=0.0),
    Parameter('finger_speed', 0.85, 'rad/s', 'finger joint speed (the real hand\'s)', minimum=0.01),
    Parameter('home_speed', 0.349, 'rad/s', 'joint speed when homing (the lab driver\'s 20 deg/s)',
              minimum=0.01),
    Parameter('initial_joints', [-1.6631, -1.7876, 0.5688, -1.0616, 1.6958, 3.3891], 'rad',
              'arm joint angles at start and reset (2016 convention; default home)'),
    Parameter('fingers_closed', True, '', 'start with the fingers closed (else open)'),
    Parameter('table', True, '', 'put a table in front of the arm'),
    Parameter('table_height', 0.0, 'm', 'height of the table top in mico_link_base'),
    Parameter('blocks', [[0.45, -0.2], [0.45, 0.2]], 'm', 'x, y of each block on the table'),
    Parameter('block_size', 0.05, 'm', 'edge of the cubic blocks', minimum=0.005, maximum=0.3),
    Parameter('bowl', [0.55, 0.0], 'm', 'x, y of the bowl; [] for none'),
    Parameter('object_jitter', 0.0, 'm', 'random offset of each object (standard deviation)', minimum=0.0),
    Parameter('joint_noise', 0.0, 'rad', 'noise on measured joint angles (standard deviation)', minimum=0.0),
    Parameter('seed', 0, '', 'seeds object jitter and noise: same seed, same run'),
    Parameter('cup', [], 'm', 'x, y of a cup; [] for none'),
    Parameter('spheres', 0, '', 'small spheres in the cup (the pouring task\'s beans)', minimum=0,
              maximum=60),
    Parameter('task', '', '', 'one of the study\'s scenes (overrides ~blocks, ~block_size, ~bowl, '
              '~cup, ~spheres, ~object_jitter): place_in_bowl, stack_three or pour; "" = those parameters'),
    Parameter('spread', 0.0, 'm', 'with ~task: each object uniformly within this of its place, 12 cm apart '
              '(drawn from ~seed); 0: the task\'s own scene', minimum=0.0),
    Parameter('grasp_constraint', True, '', 'hold what both fingers squeeze (released when either '
              'lets go); false: friction alone'),
    Parameter('objects_rate', 20.0, 'Hz', 'rate of ~objects, ~markers and the objects\' TF frames; 0: none',
              minimum=0.0),
    Parameter('fingers_tolerance', -1.0, 'count', 'a fingers goal is reached with each finger this close, '
              'in the driver\'s counts; < 0 = the driver\'s as its launch runs it: 15 (jaco, the lab\'s '
              'mico_arm.launch), 64 (kinova, kinova-ros\'s default)'),
    Parameter('window_rate', 30.0, 'Hz', 'frames a second of the PyBullet window (~gui)', minimum=1.0,
              maximum=120.0),
]

MAX_REAL_TIME_FACTOR = 100.0  # what ~set_real_time_factor takes at most
MARKER_SHAPES = {'cube': Marker.CUBE, 'cylinder': Marker.CYLINDER, 'sphere_list': Marker.SPHERE_LIST}


class MicoSimNode:
    """The adapter: parameters, driver topics, services and action around MicoSimulation."""

    def __init__(self, params: dict):
        self.params = params
        profile = self.profile = driver_profiles.profile(params['driver'])
        types = self.types = driver_types(profile)
        urdf = params['urdf'] or os.path.join(rospkg.RosPack().get_path('lfd_actions'), 'urdf', 'mico.urdf')
        if params['task']:
            scene = spread_scene(task(params['task']), params['spread'], params['seed'])
        else:
            scene = Scene(table=params['table'], table_height=params['table_height'],
                          blocks=tuple(tuple(b) for b in params['blocks']), block_size=params['block_size'],
                          bowl=tuple(params['bowl']), object_jitter=params['object_jitter'],
                          cup=tuple(params['cup']), spheres=params['spheres'])
        fingers = profile.finger_closed if params['fingers_closed'] else profile.finger_open
        self.scene = scene
        self.client = connect(False)  # the window, if any, shows it from a process of its own
        self.sim = MicoSimulation(
            self.client, urdf, initial_joints=params['initial_joints'],
            initial_fingers=float(profile.counts_to_angle(fingers)),
            home_fingers=float(profile.counts_to_angle(profile.finger_open)), scene=scene,
            seed=params['seed'], time_step=params['time_step'], command_timeout=params['command_timeout'],
            max_linear_speed=params['max_linear_speed'], max_angular_speed=params['max_angular_speed'],
            finger_speed=params['finger_speed'], home_speed=params['home_speed'],
            joint_noise=params['joint_noise'], grasp_constraint=params['grasp_constraint'])
        period_steps = 1.0 / (profile.status_rate * self.sim.time_step)
        if abs(period_steps - round(period_steps)) > 1e-6:
            raise ValueError(f'~time_step {params["time_step"]} s must divide the {profile.generation} '
                             f'driver\'s status period ({1.0 / profile.status_rate:g} s)')
        self.window = None
        if params['gui']:
            names = [name for name in self.sim.objects if name != 'table']
            self.window = Window(urdf, scene, params['seed'], names, params['window_rate'])
        self.finger_tolerance = None if params['fingers_tolerance'] < 0 else params['fingers_tolerance']
        self.stepped = threading.Condition()
        self.paused = False
        self.joint_state_pub = rospy.Publisher('~' + profile.joint_state_topic, JointState, queue_size=10)
        self.tool_pub = rospy.Publisher('~' + profile.tool_pose_topic, PoseStamped, queue_size=10)
        self.finger_pub = rospy.Publisher('~' + profile.finger_topic, types.finger_position, queue_size=10)
        self.effort_pub = rospy.Publisher('~' + profile.effort_topic, types.effort, queue_size=10)
        self.angles_pub = (rospy.Publisher('~' + profile.joint_angles_topic, types.joint_angles, queue_size=10)
                           if types.joint_angles else None)
        rospy.Subscriber('~' + profile.velocity_topic, types.velocity, self.on_velocity, queue_size=1)
        self.asked_factor = None  # a real-time factor asked on ~set_real_time_factor, not yet taken
        self.asked_lock = threading.Lock()  # the callback's write and the loop's take-and-clear
        rospy.Subscriber('~set_real_time_factor', Float64, self.on_real_time_factor, queue_size=1)
        self.clock_pub = rospy.Publisher('/clock', Clock, queue_size=10) if params['publish_clock'] else None
        self.objects_pub = rospy.Publisher('~objects', SceneObjects, queue_size=2)
        self.markers_pub = rospy.Publisher('~markers', MarkerArray, queue_size=2)
        self.tf_pub = rospy.Publisher('/tf', TFMessage, queue_size=10)
        self.home_response = types.home_response
        rospy.Service('~' + profile.home_service, types.home, self.on_home)
        rospy.Service('~reset', Empty, self.on_reset)
        rospy.Service('~pause', SetBool, self.on_pause)
        self.fingers = actionlib.SimpleActionServer('~' + profile.fingers_action,
                                                    types.fingers_action,
                                                    execute_cb=self.on_fingers, auto_start=False)
        self.fingers.start()

    # --- inputs ----------------------------------------------------------------------

    def on_velocity(self, message) -> None:
        """A command in the driver's type (TwistStamped or PoseVelocity)."""
        values = velocity_values(message)
        try:
            self.sim.command_twist(values[:3], values[3:])
        except CommandRejected as error:
            rospy.logwarn_throttle(2.0, f'{error}; the arm holds')

    def on_real_time_factor(self, message) -> None:
        """Another pace from now on (the demonstrator slows a simulation it cannot keep up with)."""
        factor = message.data
        if not (math.isfinite(factor) and 0.0 <= factor <= MAX_REAL_TIME_FACTOR):
            rospy.logwarn(f'mico_sim: ~set_real_time_factor {factor!r} ignored: from 0 (as fast as '
                          f'possible) to {MAX_REAL_TIME_FACTOR:g}')
            return
        with self.asked_lock:
            self.asked_factor = factor

    def on_home(self, _request):
        self.sim.request_home()
        done = self._wait(lambda: not self.sim.homing, 120.0)
        opened = done and self._wait(lambda: max(abs(self.sim.state.finger_angles - self.sim.finger_goal()))
                                     < 0.01, 10.0)
        if not opened:
            return self.home_response('home did not complete (paused or blocked?)')
        return self.home_response(self.profile.home_result)

    def on_reset(self, _request):
        self.sim.request_reset()
        return EmptyResponse()

    def on_pause(self, request):
        self.paused = bool(request.data)
        return SetBoolResponse(True, 'paused' if self.paused else 'running')

    def on_fingers(self, goal) -> None:
        result, wanted = self.types.fingers_result(), (goal.fingers.finger1, goal.fingers.finger2)
        try:
            target = FingerGoal(self.profile, wanted, goal.fingers.finger3, self.sim.time,
                                self.sim.state.finger_angles, self.finger_tolerance)
        except ValueError as error:
            rospy.logwarn_throttle(2.0, f'finger goal refused: {error}')
            self.fingers.set_aborted(self._finger_result(result), f'refused: {error}')
            return
        if target.notes:
            rospy.logwarn(f'finger goal {wanted}: {"; ".join(target.notes)}')
        self.sim.command_fingers(target.angles)
        feedback, next_feedback = self.types.fingers_feedback(), self.sim.time
        while not rospy.is_shutdown():
            if self.fingers.is_preempt_requested():
                if not self.fingers.is_new_goal_available():  # cancelled: stop where they are
                    self.sim.command_fingers(self.sim.state.finger_angles)
                self.fingers.set_preempted(self._finger_result(result), 'preempted')
                return
            now = self.sim.time
            if self.profile.fingers_feedback and now >= next_feedback:  # as the 2016 driver's loop does
                feedback.fingers.finger1, feedback.fingers.finger2, feedback.fingers.finger3 = \
                    self.profile.finger_counts(self.sim.state.finger_angles)
                self.fingers.publish_feedback(feedback)
                next_feedback = max(next_feedback + 1.0 / self.profile.FEEDBACK_RATE, now)
            outcome = target.check(now, self.sim.state.finger_angles)
            if outcome == 'reached':
                self.fingers.set_succeeded(self._finger_result(result), '; '.join(target.notes) or 'reached')
                return
            if outcome == 'stalled':  # the driver's action gives up the same way
                self.fingers.set_preempted(self._finger_result(result), 'fingers stalled (holding an object?)')
                return
            self._wait(lambda: self.sim.time > now, 1.0)

    def _finger_result(self, result):
        result.fingers.finger1, result.fingers.finger2, result.fingers.finger3 = \
            self.profile.finger_counts(self.sim.state.finger_angles)
        return result

    def _wait(self, predicate, sim_seconds: float) -> bool:
        deadline = self.sim.time + sim_seconds
        with self.stepped:
            while not predicate():
                if rospy.is_shutdown() or self.sim.time > deadline:
                    return False
                self.stepped.wait(0.5)
        return True

    # --- the loop --------------------------------------------------------------------

    def spin(self) -> None:
        pacer = RealTimePacer(self.params['real_time_factor'])
        status_every = max(1, int(round(1.0 / (self.profile.status_rate * self.sim.time_step))))
        objects_rate = self.params['objects_rate']
        objects_every = max(1, int(round(1.0 / (objects_rate * self.sim.time_step)))) if objects_rate else 0
        window_every = max(1, int(round(1.0 / (self.params['window_rate'] * self.sim.time_step))))
        steps, offset, last, paused = 0, 0.0, 0.0, False
        try:
            while not rospy.is_shutdown():
                if self.paused:
                    time.sleep(0.01)
                    paused = True
                    continue
                if paused:  # the wall time of a pause is no delay
                    pacer.restart(time.monotonic(), offset + self.sim.time)
                    paused = False
                asked = None
                if self.asked_factor is not None:
                    with self.asked_lock:
                        asked, self.asked_factor = self.asked_factor, None
                if asked is not None and asked != pacer.factor:
                    rospy.loginfo(f'mico_sim: {asked:g}x real time from now on (was {pacer.factor:g}x; '
                                  'asked on ~set_real_time_factor)')
                    pacer.set_factor(asked, time.monotonic(), offset + self.sim.time)
                    rospy.set_param('~real_time_factor', asked)
                state = self.sim.step()
                steps += 1
                if state.time < last:  # a reset: simulated time goes on, never back
                    offset += last
                last = state.time
                with self.stepped:
                    self.stepped.notify_all()
                if objects_every and steps % objects_every == 0:
                    stamp = rospy.Time.from_sec(offset + state.time) if self.clock_pub else rospy.Time.now()
                    self.publish_objects(stamp)
                if self.window is not None and steps % window_every == 0:
                    self.show_window(state)
                if steps % status_every:
                    continue
                # /clock ticks with the status messages (the driver's rate): every
                # node on simulated time handles each tick, so no more than needed.
                stamp = rospy.Time.from_sec(offset + state.time) if self.clock_pub else rospy.Time.now()
                if self.clock_pub:
                    self.clock_pub.publish(Clock(clock=stamp))
                self.publish_status(state, stamp)
                report = pacer.step(time.monotonic(), offset + state.time)
                if report.message and report.behind:
                    asked = self.profile.status_rate * max(pacer.factor, 1e-9)
                    rospy.logwarn(f'mico_sim: {report.message}: the driver\'s topics come at about '
                                  f'{report.speed * asked:.0f} Hz, not {asked:g} Hz'
                                  + (' (the PyBullet window is open)' if self.window else ''))
                elif report.message:
                    rospy.loginfo(f'mico_sim: {report.message}')
                if report.sleep > 0:
                    time.sleep(report.sleep)
        finally:
            if self.window is not None:
                self.window.close()
            disconnect(self.client)

    def show_window(self, state) -> None:
        """Hand the arm and the objects to the window's process; say once if a person closed it."""
        if not self.window.alive:
            rospy.logwarn(f'mico_sim: {self.window.why_gone()}; the simulation goes on without it')
            self.window = None
            return
        poses = {name: (o.position, o.orientation) for name, o in self.sim.object_states().items()}
        self.window.show(state.joint_positions, poses)

    def publish_objects(self, stamp) -> None:
        """The objects' poses on ~objects and as TF frames; what the grasp did, to the log."""
        for event in self.sim.take_events():
            rospy.loginfo(f'mico_sim: {event}')
        # Built only for a subscriber (rospy drops a message nobody takes): at 20 Hz the
        # markers alone were about a fifth of an idle simulated arm's CPU (make test runs
        # one in most of its tests, RViz in few of them).
        markers, objects = self.markers_pub.get_num_connections(), self.objects_pub.get_num_connections()
        frames = self.tf_pub.get_num_connections()
        if not (markers or objects or frames):
            return
        states = self.sim.object_states()
        message = SceneObjects()
        message.header.stamp, message.header.frame_id = stamp, self.profile.base_frame
        if markers:
            self.publish_markers(message.header, {name: (s.position, s.orientation) for name, s in states.items()})
        if not states or not (objects or frames):
            return
        transforms = []
        for name, state in states.items():
            pose, twist = Pose(), Twist()
            (pose.position.x, pose.position.y, pose.position.z) = state.position.tolist()
            (pose.orientation.x, pose.orientation.y, pose.orientation.z,
             pose.orientation.w) = state.orientation.tolist()
            (twist.linear.x, twist.linear.y, twist.linear.z) = state.linear_velocity.tolist()
            (twist.angular.x, twist.angular.y, twist.angular.z) = state.angular_velocity.tolist()
            message.names.append(name)
            message.poses.append(pose)
            message.twists.append(twist)
            message.held.append(bool(state.held))
            frame = TransformStamped()
            frame.header = message.header
            frame.child_frame_id = name
            (frame.transform.translation.x, frame.transform.translation.y,
             frame.transform.translation.z) = state.position.tolist()
            frame.transform.rotation = pose.orientation
            transforms.append(frame)
        self.objects_pub.publish(message)
        self.tf_pub.publish(TFMessage(transforms=transforms))

    def publish_markers(self, header, poses) -> None:
        """The scene as RViz markers (the table too), in the base frame."""
        array = MarkerArray()
        for spec in scene_markers(self.scene, poses):
            marker = Marker(header=header, ns=spec.namespace, id=spec.id, type=MARKER_SHAPES[spec.shape],
                            action=Marker.ADD)
            (marker.pose.position.x, marker.pose.position.y, marker.pose.position.z) = spec.position
            (marker.pose.orientation.x, marker.pose.orientation.y, marker.pose.orientation.z,
             marker.pose.orientation.w) = spec.orientation
            marker.scale.x, marker.scale.y, marker.scale.z = spec.scale
            marker.color.r, marker.color.g, marker.color.b, marker.color.a = spec.colour
            for x, y, z in spec.points:
                marker.points.append(Point(x, y, z))
            array.markers.append(marker)
        self.markers_pub.publish(array)

    def publish_status(self, state, stamp) -> None:
        profile = self.profile
        positions, velocities, efforts = profile.joint_state(state.joint_positions, state.joint_velocities,
                                                             state.joint_efforts)
        joints = JointState(name=profile.joint_names, position=positions, velocity=velocities, effort=efforts)
        joints.header.stamp = stamp
        self.joint_state_pub.publish(joints)
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, profile.base_frame
        (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z) = state.tool_position.tolist()
        (pose.pose.orientation.x, pose.pose.orientation.y, pose.pose.orientation.z,
         pose.pose.orientation.w) = state.tool_orientation.tolist()
        self.tool_pub.publish(pose)
        self.finger_pub.publish(self.types.finger_position(*profile.finger_counts(state.finger_angles)))
        if self.types.effort is JointState:
            effort = JointState(name=profile.joint_names, effort=efforts)
            effort.header.stamp = stamp
            self.effort_pub.publish(effort)
        else:  # kinova-ros: the torques of the six joints (and a seventh)
            self.effort_pub.publish(self.types.effort(*(efforts[:6] + [0.0])))
        if self.angles_pub is not None:
            raw_degrees = [math.degrees(v) for v in kinematics.joint_to_raw(state.joint_positions[:6])]
            self.angles_pub.publish(self.types.joint_angles(*(raw_degrees + [0.0])))


def main() -> None:
    rospy.init_node('mico_arm_driver')
    try:
        params = private_parameters(PARAMETERS)
        node = MicoSimNode(params)
    except (ValueError, TypeError, rospkg.ResourceNotFound) as error:
        rospy.logfatal(f'mico_sim: {error}')
        raise SystemExit(1)
    rospy.loginfo(f'mico_sim: simulating the {params["driver"]} driver as {rospy.get_name()}\n'
                  + describe(PARAMETERS, params))
    work_beside_spin(node.spin, 'simulation')
