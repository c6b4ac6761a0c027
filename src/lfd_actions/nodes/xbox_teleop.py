"""xbox_teleop: the Xbox controller drives the MICO arm (and the base), safely.

Subscribes ``joy`` (sensor_msgs/Joy) and ``<prefix>/out/finger_position``;
publishes ``<prefix>/in/cartesian_velocity`` at ``~rate`` (``jaco``:
geometry_msgs/TwistStamped, ``kinova``: kinova_msgs/PoseVelocity),
``cmd_vel`` (geometry_msgs/Twist) in base mode and ``~mode``
(std_msgs/String, latched); sends goals to the driver's fingers action and
calls its ``<prefix>/in/home_arm`` service, both off the command loop. With
``~guard`` (a remote operator) all three go to that ``command_guard`` node on
the robot's computer instead: stamped TwistStamped commands on
``<guard>/cartesian_velocity``, finger goals to ``<guard>/finger_positions``,
home through ``<guard>/home_arm`` (lfd_actions/StampedHome). A layout with
control modes (``config/kinova_joystick.config.yaml``) also publishes
``~control_mode`` (std_msgs/String, latched). With ``~assist: blend`` the
arm commands are assisted (``assist_link``, docs/assist.md); with ``none``
(the default) they are the teleop core's. The logic lives in
``lfd_actions.teleop`` and ``lfd_actions.assist``; parameters are in
PARAMETERS (docs/teleop.md).
"""
from __future__ import annotations

import os
import threading
import time

import actionlib
import rospkg
import rospy
from geometry_msgs.msg import Twist, TwistStamped
from sensor_msgs.msg import Joy
from std_msgs.msg import String

from lfd_actions.drivers import GENERATIONS
from lfd_actions.nodes.driver_messages import driver_types, velocity_message
from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.parameters import Parameter
from lfd_actions.srv import StampedHome
from lfd_actions.teleop import BASE_TOPIC, TeleopCore, configure
from lfd_actions.teleop.config import MAX_DEADZONE, TeleopSettings
from lfd_actions.teleop.joy_layout import layout_from_dict, layout_path, load_layout

DEFAULTS = TeleopSettings()  # the teleop's defaults are its settings'
PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation: `jaco` (2016 lab driver, TwistStamped) '
              'or `kinova` (kinova-ros, PoseVelocity)', choices=GENERATIONS),
    Parameter('prefix', '', '', 'the driver\'s namespace (relative, so remappable); "" = '
              '`mico_arm_driver` (jaco) or `m1n6s200_driver` (kinova)'),
    Parameter('rate', 0.0, 'Hz', 'command rate; 0 = the driver\'s: 40 (jaco), 100 (kinova, '
              'which needs exactly 100)', minimum=0.0, maximum=1000.0),
    Parameter('scale', DEFAULTS.scale, 'm/s or rad/s', 'speed of a fully deflected stick axis (a layout '
              'entry of value 1)', minimum=0.0),
    Parameter('deadzone', DEFAULTS.deadzone, '', 'axis values below this count as 0; motion starts smoothly '
              'from its edge', minimum=0.0, maximum=MAX_DEADZONE),
    Parameter('max_linear_speed', DEFAULTS.max_linear_speed, 'm/s', 'clamp on the norm of the linear velocity',
              minimum=0.001),
    Parameter('max_angular_speed', DEFAULTS.max_angular_speed, 'rad/s', 'clamp on the norm of the angular velocity',
              minimum=0.001),
    Parameter('max_linear_acceleration', DEFAULTS.max_linear_acceleration, 'm/s^2',
              'how fast a linear component may speed up (slowing down is immediate); 0 = no limit',
              minimum=0.0),
    Parameter('max_angular_acceleration', DEFAULTS.max_angular_acceleration, 'rad/s^2',
              'how fast an angular component may speed up (slowing down is immediate); 0 = no limit',
              minimum=0.0),
    Parameter('joy_timeout', DEFAULTS.joy_timeout, 's', 'no Joy message for this long (by arrival time): '
              'command zero until fresh input', minimum=0.01),
    Parameter('mode_hold', DEFAULTS.mode_hold, 's', 'how long Back+Start must be held to toggle arm/base mode',
              minimum=0.0),
    Parameter('base_speed', DEFAULTS.base_speed, 'm/s', 'base speed (cmd_vel linear x) at full deflection',
              minimum=0.0),
    Parameter('base_turn', DEFAULTS.base_turn, 'rad/s', 'base turn rate (cmd_vel angular z) at full deflection',
              minimum=0.0),
    Parameter('finger_open', -1.0, 'count', 'finger goal of D-pad up, raw driver units; < 0 = '
              'the driver\'s: 100 (jaco), 0 (kinova)'),
    Parameter('finger_closed', -1.0, 'count', 'finger goal of D-pad down, raw driver units; '
              '< 0 = the driver\'s: 7200 (jaco), 6800 (kinova)'),
    Parameter('finger_step', DEFAULTS.finger_step, 'count', 'finger step of D-pad left (close) and right (open)',
              minimum=0.0),
    Parameter('finger_step_interval', DEFAULTS.finger_step_interval, 's',
              'a held D-pad left/right steps again after this', minimum=0.01),
    Parameter('service_timeout', 1.0, 's', 'how long a Guide press or finger goal waits for the '
              'driver\'s home service or fingers action to appear', minimum=0.0),
    Parameter('mapping', [], '', 'the layout entries (`config/*.config.yaml`, loaded by '
              '`teleop.launch`); [] = `config/xbox360.config.yaml`'),
    Parameter('trigger_axes', [2, 5], '', 'axes that rest at +1 but read 0 until first touched '
              '(with `~mapping`)'),
    Parameter('modes', [], '', 'control modes of `~mapping` (entries with a `mode` work only in '
              'theirs; `next_mode` steps); [] = none'),
    Parameter('layout', '', '', 'a layout by name, `config/NAME.config.yaml` (overrides `~mapping`); '
              'an unknown name stops the node, naming the choices'),
    Parameter('guard', '', '', 'a `command_guard` node on the robot\'s computer to send through '
              '(stamped commands, finger goals, home requests: a remote operator); "" = straight '
              'to the driver'),
    Parameter('assist', 'none', '', 'assistance: `none` (the commands as they are) or `blend` (bent '
              'towards the most likely goal of the scene; docs/assist.md)', choices=('none', 'blend')),
    Parameter('assist_threshold', 0.5, '', 'confidence up to which assistance takes no share',
              minimum=0.0, maximum=0.99),
    Parameter('assist_full', 0.8, '', 'confidence from which assistance takes `~assist_most`',
              minimum=0.01, maximum=1.0),
    Parameter('assist_most', 0.8, '', 'the largest share of the assistance in a command (< 1: the '
              'operator\'s share is at least 1 - this)', minimum=0.0, maximum=0.95),
    Parameter('assist_carry_turn', 0.5, 'rad/s', 'the fastest the wrist comes round towards a grasp with the '
              'hand while the operator drives only the hand towards it; 0 = the wrist only as the operator '
              'turns it', minimum=0.0, maximum=3.0),
    Parameter('assist_centre_gain', 3.0, '1/s', 'going down to a goal, the speed across towards its centre per '
              'metre off it (leaning at most 45 deg, never faster than the operator); 0 = straight at the goal',
              minimum=0.0, maximum=20.0),
    Parameter('assist_objects', '', '', 'the scene\'s objects (lfd_actions/SceneObjects); "" = '
              '`<prefix>/objects` (mico_sim\'s)'),
    Parameter('assist_objects_timeout', 1.0, 's', 'older object poses give no goals (said once)',
              minimum=0.05),
    Parameter('assist_block_size', 0.05, 'm', 'the edge of the scene\'s blocks (where a grasp and a place are)',
              minimum=0.005),
    Parameter('assist_recognition', 'recognize_live/state', '', 'the live recogniser\'s state, evidence of '
              'the goal; "" = none'),
]


def _load_layout(values):
    config = os.path.join(rospkg.RosPack().get_path('lfd_actions'), 'config')
    if values['layout']:
        return load_layout(layout_path(config, values['layout']))
    if values['mapping']:
        return layout_from_dict({'mapping': values['mapping'], 'trigger_axes': values['trigger_axes'],
                                 'modes': values['modes']}, source=rospy.resolve_name('~mapping'))
    return load_layout(os.path.join(config, 'xbox360.config.yaml'))


class XboxTeleop:
    """Wires lfd_actions.teleop.TeleopCore to topics, the fingers action and home service."""

    def __init__(self, values: dict):
        self.config = configure(values)
        layout = _load_layout(values)
        types = driver_types(self.config.driver)
        self.finger_type, self.goal_type = types.finger_position, types.fingers_goal
        # Through a guard: always stamped (kinova's PoseVelocity has no header), and a home
        # request that carries its time.
        self.velocity_type = TwistStamped if self.config.guarded else types.velocity
        self.home_type = StampedHome if self.config.guarded else types.home
        action_type = types.fingers_action
        self.service_timeout = values['service_timeout']
        self.core = TeleopCore(layout, self.config.settings)
        self.assist = None
        if values['assist'] != 'none':
            from lfd_actions.nodes.assist_link import AssistLink
            prefix = (str(values['prefix']) or self.config.driver.node_name).rstrip('/')
            self.assist = AssistLink(values, prefix, self.config.driver)
        self.lock = threading.Lock()
        self.stopped = False
        self.arm_pub = rospy.Publisher(self.config.velocity_topic, self.velocity_type, queue_size=1)
        self.base_pub = rospy.Publisher(BASE_TOPIC, Twist, queue_size=1)
        self.mode_pub = rospy.Publisher('~mode', String, queue_size=1, latch=True)
        self.control_mode_pub = (rospy.Publisher('~control_mode', String, queue_size=1, latch=True)
                                 if layout.modes else None)
        # Send and forget: the plain ActionClient, as SimpleActionClient's goal tracking races
        # with a fast server and logs spurious errors (ros/actionlib#206).
        self.fingers = actionlib.ActionClient(self.config.fingers_action, action_type)
        self.finger_handle = None
        self.finger_goal = None
        self.finger_wakeup = threading.Condition()
        self.home_thread = None
        rospy.loginfo('xbox_teleop: %s driver, %s at %g Hz, fingers action %s, home service %s; '
                      'mapping from %s:\n%s', self.config.driver.generation,
                      rospy.resolve_name(self.config.velocity_topic), self.config.settings.rate,
                      rospy.resolve_name(self.config.fingers_action),
                      rospy.resolve_name(self.config.home_service), layout.source, layout.describe())
        for warning in self.config.warnings:
            rospy.logwarn('xbox_teleop: %s', warning)
        self.mode_pub.publish(String(self.core.mode))
        if self.control_mode_pub:
            self.control_mode_pub.publish(String(self.core.control_mode))
        threading.Thread(target=self._finger_worker, name='fingers', daemon=True).start()
        rospy.Subscriber(self.config.finger_position_topic, self.finger_type, self.on_finger_position,
                         queue_size=1)
        rospy.Subscriber('joy', Joy, self.on_joy, queue_size=10)
        self.timer = rospy.Timer(rospy.Duration(1.0 / self.config.settings.rate), self.on_tick)
        rospy.on_shutdown(self.on_shutdown)

    def on_joy(self, message: Joy) -> None:
        try:
            with self.lock:
                problems = self.core.on_joy(message.axes, message.buttons, rospy.get_time())
        except Exception as error:  # a bad message must never stop the arm's safety loop
            rospy.logwarn_throttle(5.0, f'xbox_teleop: Joy message ignored: {error}')
            return
        for problem in problems:
            rospy.logwarn('xbox_teleop: %s', problem)

    def on_finger_position(self, message) -> None:
        with self.lock:
            self.core.set_finger_position(message.finger1)

    def on_tick(self, _event) -> None:
        with self.lock:
            if self.stopped:
                return
            try:
                now = rospy.get_time()
                commands = self.core.tick(now)
                if self.assist is not None:
                    commands = self.assist.apply(commands, now, 1.0 / self.config.settings.rate)
            except Exception as error:  # the loop must go on, and a fault stops the arm
                rospy.logerr_throttle(5.0, f'xbox_teleop: command loop fault ({error!r}): '
                                           'commanding zero')
                commands = self.core.shutdown()
            self._publish(commands)
        for level, text in commands.log:
            getattr(rospy, 'logwarn' if level == 'warn' else 'loginfo')('xbox_teleop: %s', text)
        if commands.mode is not None:
            self.mode_pub.publish(String(commands.mode))
        if commands.control_mode is not None and self.control_mode_pub:
            self.control_mode_pub.publish(String(commands.control_mode))
        if commands.fingers is not None:
            with self.finger_wakeup:
                self.finger_goal = commands.fingers
                self.finger_wakeup.notify()
        if commands.home:
            self._start_home(rospy.Time.now())

    def _publish(self, commands) -> None:
        if commands.arm is not None:
            self.arm_pub.publish(velocity_message(self.velocity_type, commands.arm))
        if commands.base is not None:
            twist = Twist()
            twist.linear.x, twist.angular.z = commands.base
            self.base_pub.publish(twist)

    def _finger_worker(self) -> None:
        name = rospy.resolve_name(self.config.fingers_action)
        while not rospy.is_shutdown():
            with self.finger_wakeup:
                self.finger_wakeup.wait(0.5)
                goal, self.finger_goal = self.finger_goal, None
            if goal is None:
                continue
            if not self.fingers.wait_for_server(rospy.Duration(self.service_timeout or 0.001)):
                rospy.logerr('xbox_teleop: fingers action %s is not available: finger goal %g '
                             'not sent (the teleop keeps running)', name, goal)
                continue
            # Non-blocking; the driver's action server preempts the previous goal.
            self.finger_handle = self.fingers.send_goal(
                self.goal_type(fingers=self.finger_type(goal, goal, 0.0)))

    def _start_home(self, requested) -> None:
        if self.home_thread is not None and self.home_thread.is_alive():
            rospy.logwarn('xbox_teleop: homing is already in progress')
            return
        self.home_thread = threading.Thread(target=self._home, args=(requested,), name='home',
                                            daemon=True)
        self.home_thread.start()

    def _home(self, requested) -> None:
        name = rospy.resolve_name(self.config.home_service)
        rospy.loginfo('xbox_teleop: Guide: homing the arm through %s', name)
        try:
            rospy.wait_for_service(name, timeout=self.service_timeout or None)
            proxy = rospy.ServiceProxy(name, self.home_type)
            if self.config.guarded:
                # Stamped with the press, not the call: a call held up by a dropped
                # link must look as old as it is.
                response = proxy(requested)
                report = rospy.loginfo if response.success else rospy.logerr
                report('xbox_teleop: home: %s', response.message)
            else:
                rospy.loginfo('xbox_teleop: home: %s', proxy().homearm_result or 'done')
        except rospy.ROSInterruptException:
            pass
        except (rospy.ROSException, rospy.ServiceException) as error:
            rospy.logerr('xbox_teleop: home service %s is not available or failed (%s): the arm '
                         'was not homed (the teleop keeps running)', name, error)

    def on_shutdown(self) -> None:
        with self.lock:
            self.stopped = True
            self.timer.shutdown()
            self._publish(self.core.shutdown())
        time.sleep(0.1)   # let the publishers' queues reach the driver before the node exits


def main() -> None:
    raise SystemExit(run_adapter('xbox_teleop', PARAMETERS, XboxTeleop))
