"""study_trial: times one trial of the study and appends its row to the trials file, then ends.

Checks at start, before anything is timed, and stops with one FATAL line
naming what is wrong: an unknown task or controller (naming the choices), an
operator that is not ``pad``, ``scripted``, ``simulated_user``, ``none`` or
``program``, a program that does not parse or is of another task, a trials file that
cannot be written. Then it waits for the scene (``<arm>/objects``) to stand
still for a second, and times from the first input on ``joy``
(``lfd_actions.study.trial``) to the task's success (``lfd_actions.study.tasks``)
or to ``~time_limit``; appends ``participant,controller,task,trial,seconds,
success`` and the extras (operator, seed, time limit, inputs, path length,
grasps, mode changes, when it finished, the objects' layout at the start,
assistance, input effort) to ``~trials``, and shuts down (``study.launch``
ends with it).

With ``~operator`` ``program`` the robot is the operator: once the scene is
ready it sends ``~program`` to ``perform_task``, and the clock starts at
the first motion command on the driver's topic; a program that ends without
the task done fails the trial ``GRACE`` later. With ``~record`` the trial is
recorded through ``record_demonstration`` (started when the scene is ready,
saved under the task's name when the trial succeeds).
"""
from __future__ import annotations

import datetime
import threading

import actionlib
import numpy as np
import rospy
from std_srvs.srv import Trigger
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Joy
from std_msgs.msg import String

from lfd_actions.drivers import GENERATIONS, driver_facts
from lfd_actions.msg import PerformTaskAction, PerformTaskGoal, SceneObjects
from lfd_actions.nodes.driver_messages import driver_types, velocity_values
from lfd_actions.nodes.node_parameters import private_parameters
from lfd_actions.nodes.study_messages import config_dir, objects_from_msg
from lfd_actions.parameters import Parameter, describe
from lfd_actions.srv import SaveDemonstration
from lfd_actions.study.tasks import Detector, resting, task
from lfd_actions.study.trial import DEFAULT_TIME_LIMIT, InputEffort, TrialClock, joy_active
from lfd_actions.study.trials_file import TrialRow, append_row, check_writable, format_layout, next_trial
from lfd_actions.task.program import ProgramError, load_program
from lfd_actions.task.simulated import GRACE, layout_of
from lfd_actions.teleop.joy_layout import layout_path, load_layout

OPERATORS = ('pad', 'scripted', 'simulated_user', 'none', 'program')
SETTLE = 1.0  # s the scene must stand still before the trial is ready

PARAMETERS = [
    Parameter('task', '', '', 'the task (place_in_bowl, stack_three, pour)'),
    Parameter('controller', '', '', 'the layout under test, `config/NAME.config.yaml`'),
    Parameter('participant', '', '', 'who does the trial (an ID, never a name)'),
    Parameter('trials', '', '', 'the trials file to append the row to'),
    Parameter('operator', 'pad', '', 'pad (a person), scripted, simulated_user, none or program (the robot '
              'performs ~program)'),
    Parameter('program', '', '', 'with operator program: the task\'s program (`learn_task`\'s YAML file)'),
    Parameter('record', False, '', 'record the trial through record_demonstration, saved as the task when done'),
    Parameter('seed', 0, '', 'the scene\'s seed (recorded in the row)'),
    Parameter('time_limit', DEFAULT_TIME_LIMIT, 's', 'a trial not done this long after the first input '
              'fails', minimum=1.0),
    Parameter('driver', 'jaco', '', 'driver generation of the arm', choices=GENERATIONS),
    Parameter('arm', '', '', 'the driver node\'s namespace; empty: mico_arm_driver or m1n6s200_driver'),
    Parameter('assist', 'none', '', 'the teleop\'s assistance (none or blend), recorded in the row',
              choices=('none', 'blend')),
]


def check(params) -> tuple:
    """The task and layout, or ValueError saying what is wrong with the parameters."""
    chosen = task(params['task'])
    layout = load_layout(layout_path(config_dir(), params['controller']))
    if params['operator'] not in OPERATORS:
        raise ValueError(f'unknown operator {params["operator"]!r} (choices: {", ".join(OPERATORS)})')
    if not params['participant'].strip() or ',' in params['participant']:
        raise ValueError(f'participant must be an ID without commas, got {params["participant"]!r}')
    if not params['trials']:
        raise ValueError('~trials (the trials file) is required')
    check_writable(params['trials'])
    program = None
    if params['operator'] == 'program':
        if not params['program']:
            raise ValueError('operator program needs ~program (a program file, learn_task\'s)')
        program = load_program(params['program'])
        if program.task != chosen.name:
            raise ValueError(f'{params["program"]} is a program of {program.task!r}, the trial is of {chosen.name!r}')
    return chosen, layout, program


class StudyTrial:
    def __init__(self, params, chosen, layout, program=None):
        self.params, self.task, self.layout, self.program = params, chosen, layout, program
        profile = driver_facts(params['driver'])
        arm = params['arm'] or profile.node_name
        self.clock, self.detector = TrialClock(params['time_limit']), Detector(chosen)
        self.effort = InputEffort(layout.trigger_axes)
        self.lock = threading.Lock()
        self.still_since = None
        self.path, self.last_position, self.grasps, self.mode_changes = 0.0, None, 0, 0
        self.held = set()
        self.mode = None
        self.finished = False
        self.layout_text = ''
        self.program_ended = None  # when the program's goal ended without success
        self.arm_topic = f'{arm}/{profile.velocity_topic}'
        if params['record']:
            threading.Thread(target=self.start_recording, daemon=True).start()
        if program is not None:
            self.performer = actionlib.SimpleActionClient('perform_task', PerformTaskAction)
            rospy.Subscriber(self.arm_topic, driver_types(profile).velocity, self.on_command, queue_size=10)
        rospy.Subscriber(f'{arm}/objects', SceneObjects, self.on_objects, queue_size=5)
        rospy.Subscriber(f'{arm}/{profile.tool_pose_topic}', PoseStamped, self.on_pose, queue_size=5)
        rospy.Subscriber('joy', Joy, self.on_joy, queue_size=20)
        rospy.Subscriber('xbox_teleop/control_mode', String, self.on_mode, queue_size=5)
        self.timer = rospy.Timer(rospy.Duration(0.1), self.on_tick)

    def on_objects(self, message):
        now = rospy.get_time()
        states = objects_from_msg(message)
        with self.lock:
            if self.clock.ready_at is None:
                still = all(resting(s) for s in states.values())
                self.still_since = (self.still_since or now) if still else None
                if self.still_since is not None and now - self.still_since >= SETTLE:
                    self.clock.ready(now)
                    self.layout_text = format_layout(layout_of(states))
                    rospy.loginfo(f'study_trial: {self.task.name} ready ({self.layout_text}); timing from the '
                                  f'{"first motion" if self.program is not None else "first input"}')
                    threading.Thread(target=self.begin, daemon=True).start()
                return
            held = {name for name, s in states.items() if s.held}
            self.grasps += len(held - self.held)
            self.held = held
            since = self.detector.update(now, states)
            if since is not None:
                self.clock.success(since)

    def start_recording(self) -> None:
        """From the start, before any operator moves (the scripted one starts before the scene is ready)."""
        answer = self.call('record_demonstration/start', Trigger)
        if answer is not None:
            rospy.loginfo(f'study_trial: record_demonstration: {answer.message}')

    def begin(self) -> None:
        """Once the scene is ready: send the program."""
        if self.program is not None:
            if not self.performer.wait_for_server(rospy.Duration(30.0)):
                rospy.logerr('study_trial: no perform_task server: the program cannot be performed')
                self.end_program(None, None)
                return
            with open(self.params['program'], encoding='utf-8') as handle:
                goal = PerformTaskGoal(program=handle.read(), source=self.params['program'])
            self.performer.send_goal(goal, done_cb=self.end_program)

    def call(self, name, kind, *request):
        try:
            rospy.wait_for_service(name, 10.0)
            return rospy.ServiceProxy(name, kind)(*request)
        except (rospy.ROSException, rospy.ServiceException) as error:
            rospy.logerr(f'study_trial: {name}: {error}')
            return None

    def end_program(self, _state, result) -> None:
        if result is not None and result.success:
            rospy.loginfo(f'study_trial: the program: {result.message}')
            return
        rospy.logwarn(f'study_trial: the program ended without success: '
                      f'{result.message if result is not None else "no result"}')
        with self.lock:
            self.program_ended = rospy.get_time()

    def on_command(self, message):
        """The program's first motion command starts the clock."""
        if any(v != 0.0 for v in velocity_values(message)):
            with self.lock:
                if self.clock.ready_at is not None:
                    self.clock.joy(rospy.get_time(), True)

    def on_pose(self, message):
        p = message.pose.position
        position = np.array([p.x, p.y, p.z])
        with self.lock:
            if self.clock.started_at is not None and self.last_position is not None:
                self.path += float(np.linalg.norm(position - self.last_position))
            if self.clock.started_at is not None:
                self.last_position = position

    def on_joy(self, message):
        with self.lock:
            if self.clock.ready_at is not None and self.program is None:
                now = rospy.get_time()
                self.clock.joy(now, joy_active(message.axes, message.buttons, self.layout.trigger_axes))
                if self.clock.started_at is not None:
                    self.effort.add(message.axes, message.buttons, now)

    def _effort(self, outcome) -> float:
        start = self.clock.started_at
        return 0.0 if start is None else self.effort.total(start, start + outcome.seconds)

    def on_mode(self, message):
        with self.lock:
            if self.mode is not None and message.data != self.mode and self.clock.started_at is not None:
                self.mode_changes += 1
            self.mode = message.data

    def on_tick(self, _event):
        with self.lock:
            if self.finished:
                return
            if self.program_ended is not None and rospy.get_time() - self.program_ended > GRACE \
                    and self.detector.since is None:
                self.clock.abandon()
            outcome = self.clock.outcome(rospy.get_time())
            if outcome is None:
                return
            self.finished = True
            p = self.params
            row = TrialRow(p['participant'], p['controller'], self.task.name,
                           next_trial(p['trials'], p['participant'], p['controller'], self.task.name),
                           outcome.seconds, outcome.success,
                           {'operator': p['operator'], 'seed': p['seed'], 'time_limit': f'{p["time_limit"]:g}',
                            'inputs': outcome.inputs, 'path_length': f'{self.path:.3f}',
                            'grasps': self.grasps, 'mode_changes': self.mode_changes,
                            'finished': datetime.datetime.now().isoformat(timespec='seconds'),
                            'layout': self.layout_text,
                            'assist': p['assist'], 'input_effort': f'{self._effort(outcome):.2f}'})
        try:
            append_row(p['trials'], row)
        except (OSError, ValueError) as error:
            rospy.logerr(f'study_trial: the row was not written to {p["trials"]}: {error}')
        else:
            rospy.loginfo(f'study_trial: {"done" if row.success else "failed"} in {row.seconds:.2f} s '
                          f'({self.detector.verdict[1]}); row {row.trial} of {row.participant}, '
                          f'{row.controller}, {row.task} appended to {p["trials"]}')
        if p['record']:
            self.save(row.success)
        rospy.signal_shutdown('trial over')

    def save(self, success: bool) -> None:
        if not success:
            rospy.logwarn('study_trial: the trial failed: its recording is not saved')
            return
        answer = self.call('record_demonstration/save', SaveDemonstration, self.task.name, False)
        if answer is not None:
            (rospy.loginfo if answer.success else rospy.logerr)(f'study_trial: record_demonstration: {answer.message}')


def main() -> None:
    rospy.init_node('study_trial')
    try:
        params = private_parameters(PARAMETERS)
        chosen, layout, program = check(params)
    except (ValueError, ProgramError) as error:
        rospy.logfatal(f'study_trial: {error}')
        raise SystemExit(1) from None
    rospy.loginfo('study_trial parameters:\n' + describe(PARAMETERS, params))
    StudyTrial(params, chosen, layout, program)
    rospy.spin()
