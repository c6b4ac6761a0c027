"""xbox_teleop's assistance: the hand's pose, the scene's objects and the recogniser in, markers out.

Built by ``xbox_teleop`` when ``~assist`` is ``blend`` (with ``none`` it does
not exist, and the teleop's commands are untouched). It subscribes the
driver's tool pose (``<prefix>/out/tool_position``, kinova
``out/tool_pose``), the objects (``~assist_objects``, by default
``<prefix>/objects``, as ``mico_sim`` publishes them) and, if
``~assist_recognition`` names one, the live recogniser's ``~state``
(lfd_actions/LiveRecognition); it publishes the goals as RViz markers on
``~assist_goals`` (visualization_msgs/MarkerArray). The logic is
``lfd_actions.assist.Assistant``; the goals are ``study.goals``'s.
"""
from __future__ import annotations

import threading
from functools import partial

import rospy
from geometry_msgs.msg import PoseStamped
from visualization_msgs.msg import Marker, MarkerArray

from lfd_actions.drivers import DriverFacts
from lfd_actions.rotations import quaternion_to_matrix
from lfd_actions.assist.assistant import AssistSettings, Assistant, goal_markers
from lfd_actions.assist.blending import BlendSettings
from lfd_actions.msg import LiveRecognition, SceneObjects
from lfd_actions.nodes.study_messages import objects_from_msg
from lfd_actions.study.goals import goals_from_objects

MARKER_PERIOD = 0.2  # s between two publications of the goals' markers


class AssistLink:
    """The topics of assistance, and each tick's command through the assistant."""

    def __init__(self, values, prefix: str, driver: DriverFacts, frame: str = ''):
        settings = AssistSettings(
            mode=values['assist'], objects_timeout=values['assist_objects_timeout'],
            blend=BlendSettings(threshold=values['assist_threshold'], full=values['assist_full'],
                                most=values['assist_most'], carry_turn=values['assist_carry_turn'],
                                centre_gain=values['assist_centre_gain']))
        self.assistant = Assistant(settings, partial(goals_from_objects, block_size=values['assist_block_size']))
        self.lock = threading.Lock()
        self.frame = frame or driver.base_frame
        self.markers_pub = rospy.Publisher('~assist_goals', MarkerArray, queue_size=1)
        self.next_markers = 0.0
        self.shown = 0
        rospy.Subscriber(f'{prefix}/{driver.tool_pose_topic}', PoseStamped, self.on_pose, queue_size=1)
        rospy.Subscriber(values['assist_objects'] or f'{prefix}/objects', SceneObjects, self.on_objects,
                         queue_size=1)
        if values['assist_recognition']:
            rospy.Subscriber(values['assist_recognition'], LiveRecognition, self.on_recognition, queue_size=1)

    def on_pose(self, message) -> None:
        p, q = message.pose.position, message.pose.orientation
        rotation = quaternion_to_matrix((q.x, q.y, q.z, q.w))
        with self.lock:
            self.assistant.set_hand((p.x, p.y, p.z), rotation, rospy.get_time())

    def on_objects(self, message) -> None:
        try:
            states = objects_from_msg(message)
        except (IndexError, ValueError) as error:  # a malformed message: no goals from it
            rospy.logwarn_throttle(5.0, f'xbox_teleop: assistance: objects message ignored ({error})')
            return
        with self.lock:
            self.assistant.set_objects(states, rospy.get_time())

    def on_recognition(self, message) -> None:
        p = message.predicted_end.position
        end = (p.x, p.y, p.z) if message.has_prediction else None
        with self.lock:
            self.assistant.set_recognition(message.label, message.confidence, end, rospy.get_time())

    def apply(self, commands, now: float, dt: float):
        """The teleop core's ``commands`` with the arm command assisted; log lines added."""
        with self.lock:
            if commands.assist_toggle:
                commands.log.extend(self.assistant.toggle())
            step = self.assistant.step(commands.arm, now, dt)
        commands.arm = step.arm
        commands.log.extend(step.log)
        if now >= self.next_markers:
            self.next_markers = now + MARKER_PERIOD
            self._publish_markers(step)
        return commands

    def _publish_markers(self, step) -> None:
        found = goal_markers(step.goals, step.probabilities)
        array = MarkerArray()
        stamp = rospy.Time.now()
        for index, spec in enumerate(found):
            for kind, offset in ((Marker.SPHERE, 0.0), (Marker.TEXT_VIEW_FACING, 0.04)):
                marker = Marker()
                marker.header.frame_id, marker.header.stamp = self.frame, stamp
                marker.ns, marker.id, marker.type = 'assist_goals', 2 * index + (kind != Marker.SPHERE), kind
                marker.action = Marker.ADD
                x, y, z = spec['position']
                marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = x, y, z + offset
                marker.pose.orientation.w = 1.0
                size = spec['diameter'] if kind == Marker.SPHERE else 0.02
                marker.scale.x = marker.scale.y = marker.scale.z = size
                marker.color.r, marker.color.g, marker.color.b, marker.color.a = spec['rgba']
                if kind != Marker.SPHERE:
                    marker.text = spec['text']
                marker.lifetime = rospy.Duration(1.0)
                array.markers.append(marker)
        for stale in range(2 * len(found), self.shown):
            marker = Marker(action=Marker.DELETE, id=stale, ns='assist_goals')
            marker.header.frame_id = self.frame
            array.markers.append(marker)
        self.shown = 2 * len(found)
        self.markers_pub.publish(array)
