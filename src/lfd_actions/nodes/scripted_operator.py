"""scripted_operator: a scripted operator plays the pad for the study's tasks (lfd_actions.study.operator).

It watches what a person at the arm would see, the hand's pose
(``<arm>/out/tool_position``, kinova: ``out/tool_pose``), the fingers
(``<arm>/out/finger_position``), the objects (``<arm>/objects``) and the
layout's control mode (``xbox_teleop/control_mode``), and publishes
``joy`` (sensor_msgs/Joy) at ``~rate`` as the pad's driver would, so that
the whole chain (xbox_teleop, driver, physics, detector) does the work.
It rests the pad until it has seen all of these, and when its moves are done.
With ``~model: simulated_user`` it is the unpractised participant ``~user``
(``lfd_actions.study.simulated_user``) instead of the practised player.
"""
from __future__ import annotations

import threading

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import Joy
from std_msgs.msg import String

from lfd_actions.arm import driver_profiles
from lfd_actions.drivers import GENERATIONS
from lfd_actions.msg import SceneObjects
from lfd_actions.nodes.driver_messages import driver_types
from lfd_actions.nodes.node_parameters import private_parameters
from lfd_actions.nodes.study_messages import config_dir, objects_from_msg
from lfd_actions.parameters import Parameter, describe
from lfd_actions.rotations import quaternion_to_matrix
from lfd_actions.study.operator import Observation, ScriptedOperator
from lfd_actions.study.simulated_user import SimulatedUser
from lfd_actions.study.tasks import TASK_NAMES, task
from lfd_actions.teleop.joy_layout import layout_path, load_layout

PARAMETERS = [
    Parameter('task', 'place_in_bowl', '', 'the task to do', choices=TASK_NAMES),
    Parameter('layout', 'xbox360', '', 'the layout to play, `config/NAME.config.yaml` (the teleop\'s)'),
    Parameter('driver', 'jaco', '', 'driver generation of the arm', choices=GENERATIONS),
    Parameter('arm', '', '', 'the driver node\'s namespace; empty: mico_arm_driver or m1n6s200_driver'),
    Parameter('rate', 20.0, 'Hz', 'Joy rate (the joy node\'s autorepeat)', minimum=1.0, maximum=100.0),
    Parameter('scale', 0.6, 'm/s or rad/s', 'the teleop\'s ~scale', minimum=0.01),
    Parameter('deadzone', 0.2, '', 'the teleop\'s ~deadzone', minimum=0.0, maximum=0.95),
    Parameter('model', 'scripted', '', '`scripted` (a practised player) or `simulated_user` (an unpractised '
              'one, `~user`)', choices=('scripted', 'simulated_user')),
    Parameter('user', 0, '', 'the simulated user: its seed draws its reaction time, aim, speeds (docs/assist.md)',
              minimum=0),
]


class ScriptedOperatorNode:
    def __init__(self, params):
        profile = driver_profiles.profile(params['driver'])
        arm = params['arm'] or profile.node_name
        layout = load_layout(layout_path(config_dir(), params['layout']))
        if params['model'] == 'simulated_user':
            self.operator = SimulatedUser(task(params['task']), layout, params['user'], params['scale'],
                                          params['deadzone'], profile.finger_open, profile.finger_closed)
        else:
            self.operator = ScriptedOperator(task(params['task']), layout, params['scale'], params['deadzone'],
                                             profile.finger_open, profile.finger_closed)
        self.lock = threading.Lock()
        self.pose = self.fingers = self.objects = None
        self.mode = layout.modes[0] if layout.modes else ''
        self.logged = 0
        self.joy_pub = rospy.Publisher('joy', Joy, queue_size=1)
        rospy.Subscriber(f'{arm}/{profile.tool_pose_topic}', PoseStamped, self.on_pose, queue_size=1)
        rospy.Subscriber(f'{arm}/{profile.finger_topic}', driver_types(profile).finger_position,
                         self.on_fingers, queue_size=1)
        rospy.Subscriber(f'{arm}/objects', SceneObjects, self.on_objects, queue_size=1)
        rospy.Subscriber('xbox_teleop/control_mode', String, self.on_mode, queue_size=1)
        rospy.Timer(rospy.Duration(1.0 / params['rate']), self.on_tick)

    def on_pose(self, message):
        p, q = message.pose.position, message.pose.orientation
        with self.lock:
            self.pose = ((p.x, p.y, p.z), quaternion_to_matrix((q.x, q.y, q.z, q.w)))

    def on_fingers(self, message):
        with self.lock:
            self.fingers = float(message.finger1)

    def on_objects(self, message):
        states = objects_from_msg(message)
        with self.lock:
            self.objects = states

    def on_mode(self, message):
        with self.lock:
            self.mode = message.data

    def on_tick(self, _event):
        with self.lock:
            ready = None not in (self.pose, self.fingers, self.objects)
            if ready:
                seen = Observation(rospy.get_time(), np.array(self.pose[0]), self.pose[1],
                                   self.fingers, self.objects, self.mode)
        axes, buttons = self.operator.observe(seen) if ready else self.operator.player.rest()
        for line in self.operator.log[self.logged:]:
            rospy.loginfo(f'scripted_operator: {line}')
        self.logged = len(self.operator.log)
        message = Joy(axes=axes, buttons=buttons)
        message.header.stamp = rospy.Time.now()
        self.joy_pub.publish(message)


def main() -> None:
    rospy.init_node('scripted_operator')
    try:
        params = private_parameters(PARAMETERS)
        ScriptedOperatorNode(params)
    except ValueError as error:
        rospy.logfatal(f'scripted_operator: {error}')
        raise SystemExit(1) from None
    rospy.loginfo('scripted_operator parameters:\n' + describe(PARAMETERS, params))
    rospy.spin()
