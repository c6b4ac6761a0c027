"""command_guard: on the robot's computer, only fresh operator commands reach the driver.

Subscribes ``~cartesian_velocity`` (geometry_msgs/TwistStamped, stamped by
the sender) and publishes what is fresh on ``<prefix>/in/cartesian_velocity``
in the driver's own type (``jaco``: TwistStamped, ``kinova``: PoseVelocity),
a zero when it refuses after motion or commands stop. Serves
``~finger_positions`` (the driver's SetFingersPosition action) and
``~home_arm`` (lfd_actions/StampedHome), passing on only fresh goals and
requests. Reports on ``diagnostics`` (diagnostic_msgs/DiagnosticArray).
The rules live in ``lfd_actions.teleop.guard``.
"""
from __future__ import annotations

import threading

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import TwistStamped

from lfd_actions.drivers import GENERATIONS
from lfd_actions.drivers import driver_facts
from lfd_actions.nodes.driver_messages import driver_types, twist_values, velocity_message
from lfd_actions.nodes.node_parameters import run_adapter
from lfd_actions.parameters import Parameter
from lfd_actions.srv import StampedHome, StampedHomeResponse
from lfd_actions.teleop.guard import CommandGuard, GuardSettings

REPORT_FOR = 2.0  # s a refusal stays in the diagnostics after the last one

PARAMETERS = [
    Parameter('driver', 'jaco', '', 'driver generation: `jaco` (TwistStamped) or `kinova` '
              '(PoseVelocity)', choices=GENERATIONS),
    Parameter('prefix', '', '', 'the driver\'s namespace; "" = `mico_arm_driver` (jaco) or '
              '`m1n6s200_driver` (kinova)'),
    Parameter('max_age', 0.2, 's', 'a command, finger goal or home request stamped more than '
              'this before (or after) the robot\'s clock is refused', minimum=0.001),
    Parameter('check_stamps', True, '', 'judge commands by their stamps (needs synchronised '
              'clocks)'),
    Parameter('check_pace', True, '', 'after a silence, wait for commands arriving at the pace '
              'they were sent (needs no clock)'),
    Parameter('silence', 0.25, 's', 'a gap between commands after which the pace is checked '
              'again', minimum=0.001),
    Parameter('resume_span', 0.1, 's', 'commands spanning this long must arrive paced after a '
              'silence before any is forwarded', minimum=0.001),
    Parameter('timeout', 0.2, 's', 'no fresh command for this long while moving: one zero',
              minimum=0.001),
    Parameter('clock_window', 1.0, 's', 'steadily aged commands over this long mean the clocks '
              'disagree (reported as such)', minimum=0.01),
    Parameter('service_timeout', 1.0, 's', 'how long to wait for the driver\'s fingers action '
              'or home service', minimum=0.0),
]


class GuardNode:
    """Wires lfd_actions.teleop.guard.CommandGuard between the operator and the driver."""

    def __init__(self, values: dict):
        self.core = CommandGuard(GuardSettings(**{name: values[name] for name in (
            'max_age', 'check_stamps', 'check_pace', 'silence', 'resume_span', 'timeout',
            'clock_window')}))
        driver = driver_facts(values['driver'])
        prefix = (values['prefix'] or driver.node_name).rstrip('/')
        self.types = driver_types(driver)
        self.wait = rospy.Duration(values['service_timeout'] or 0.001)
        self.lock = threading.Lock()
        self.last_problem, self.last_refusal = '', 0.0
        self.driver_pub = rospy.Publisher(f'{prefix}/{driver.velocity_topic}', self.types.velocity,
                                          queue_size=10)
        self.diagnostics = rospy.Publisher('diagnostics', DiagnosticArray, queue_size=10)
        self.home_name = rospy.resolve_name(f'{prefix}/{driver.home_service}')
        self.fingers = actionlib.ActionClient(f'{prefix}/{driver.fingers_action}',
                                              self.types.fingers_action)
        self.relayed = {}
        self.finger_server = actionlib.ActionServer('~finger_positions', self.types.fingers_action,
                                                    self.on_finger_goal, self.on_finger_cancel,
                                                    auto_start=False)
        self.finger_server.start()
        rospy.Service('~home_arm', StampedHome, self.on_home)
        # Every command counts (queue 100): a backlog must be seen to be judged.
        rospy.Subscriber('~cartesian_velocity', TwistStamped, self.on_command, queue_size=100,
                         tcp_nodelay=True)
        rospy.Timer(rospy.Duration(0.02), self.on_tick)
        rospy.Timer(rospy.Duration(1.0), lambda _event: self.report())
        rospy.on_shutdown(lambda: self.driver_pub.publish(
            velocity_message(self.types.velocity, (0.0,) * 6)))
        rospy.loginfo('command_guard: %s -> %s, fingers -> %s, home -> %s (driver position topic %s)',
                      rospy.resolve_name('~cartesian_velocity'), self.driver_pub.resolved_name,
                      rospy.resolve_name(f'{prefix}/{driver.fingers_action}'), self.home_name,
                      rospy.resolve_name(f'{prefix}/{driver.finger_topic}'))

    # -- velocity ---------------------------------------------------------------
    def on_command(self, message: TwistStamped) -> None:
        with self.lock:
            verdict = self.core.on_command(message.header.stamp.to_sec(), rospy.get_time(),
                                           twist_values(message))
            self._send(verdict)

    def on_tick(self, _event) -> None:
        with self.lock:
            self._send(self.core.tick(rospy.get_time()))

    def _send(self, verdict) -> None:
        if verdict.command is not None:
            self.driver_pub.publish(velocity_message(self.types.velocity, verdict.command))
        if verdict.routine:
            rospy.logdebug(f'command_guard: {verdict.refused}')
        elif verdict.refused:
            changed = verdict.refused != self.last_problem
            self.last_problem, self.last_refusal = verdict.refused, rospy.get_time()
            log = rospy.logerr_throttle if self.core.clock_offset is not None \
                else rospy.logwarn_throttle
            log(2.0, f'command_guard: {verdict.refused}')
            if changed:
                self.report()

    def report(self) -> None:
        offset = self.core.clock_offset
        recent = bool(self.last_problem) and rospy.get_time() - self.last_refusal < REPORT_FOR
        status = DiagnosticStatus(name=rospy.get_name(), hardware_id='operator commands')
        status.level = DiagnosticStatus.ERROR if offset is not None else \
            DiagnosticStatus.WARN if recent else DiagnosticStatus.OK
        status.message = self.last_problem if recent or offset is not None \
            else 'forwarding fresh commands'
        status.values = [KeyValue('forwarded', str(self.core.forwarded)),
                         KeyValue('refused', str(self.core.refused)),
                         KeyValue('clock_offset', '' if offset is None else f'{offset:.3f}')]
        array = DiagnosticArray(status=[status])
        array.header.stamp = rospy.Time.now()
        self.diagnostics.publish(array)

    # -- fingers and home -----------------------------------------------------
    def on_finger_goal(self, handle) -> None:
        problem = self.core.fresh_request(handle.get_goal_id().stamp.to_sec(), rospy.get_time())
        if not problem and not self.fingers.wait_for_server(self.wait):
            problem = 'the driver\'s fingers action is not available'
        if problem:
            rospy.logwarn(f'command_guard: finger goal refused: {problem}')
            handle.set_rejected(self.types.fingers_result(), problem)
            return
        handle.set_accepted()
        self.relayed[handle.get_goal_id().id] = self.fingers.send_goal(
            handle.get_goal(), transition_cb=lambda downstream: self._relay(handle, downstream))

    def _relay(self, upstream, downstream) -> None:
        if downstream.get_comm_state() != actionlib.CommState.DONE:
            return
        self.relayed.pop(upstream.get_goal_id().id, None)
        status, text = downstream.get_goal_status(), downstream.get_goal_status_text()
        result = downstream.get_result() or self.types.fingers_result()
        if status == GoalStatus.SUCCEEDED:
            upstream.set_succeeded(result, text)
        elif status in (GoalStatus.PREEMPTED, GoalStatus.RECALLED):
            upstream.set_canceled(result, text)
        else:
            upstream.set_aborted(result, text)

    def on_finger_cancel(self, handle) -> None:
        downstream = self.relayed.get(handle.get_goal_id().id)
        if downstream is not None:
            downstream.cancel()

    def on_home(self, request) -> StampedHomeResponse:
        problem = self.core.fresh_request(request.stamp.to_sec(), rospy.get_time())
        if problem:
            rospy.logwarn(f'command_guard: home refused: {problem}')
            return StampedHomeResponse(False, problem)
        try:
            rospy.wait_for_service(self.home_name, timeout=self.wait.to_sec())
            answer = rospy.ServiceProxy(self.home_name, self.types.home)()
        except (rospy.ROSException, rospy.ServiceException) as error:
            return StampedHomeResponse(False, f'home service {self.home_name} failed: {error}')
        return StampedHomeResponse(True, answer.homearm_result or 'done')


def main() -> None:
    raise SystemExit(run_adapter('command_guard', PARAMETERS, GuardNode))
