"""perform_action's second server, ``perform_task`` (lfd_actions/PerformTask): a task's program performed.

Each goal carries a program (``lfd_actions.task.program``, as ``learn_task``
writes it). The objects it needs are read from TF in the driver's base
frame before each step (``~object_timeout``: an older transform is not
where the object is now), and the steps performed by
``lfd_actions.task.execution.ProgramRunner`` through perform_action's arm:
the same speed limits, workspace and gains as the primitives, a cancel
halting the arm at once, an operator's command on the driver's topic
ending the goal. A program that does not parse, names a label the library
does not know, or needs an object missing from TF or out of reach is
refused before anything moves. One goal at a time, of either server.
"""
from __future__ import annotations

import actionlib
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import Pose

from lfd_actions.msg import PerformTaskAction, PerformTaskFeedback, PerformTaskResult, TaskStep
from lfd_actions.task.execution import MIN_SPEED, ProgramRunner
from lfd_actions.task.program import ProgramError, parse_program


class TaskServer:
    """Serves ``perform_task`` beside ``node``'s ``perform_action`` (a PerformActionNode)."""

    def __init__(self, node):
        self.node = node
        self.tf = tf2_ros.Buffer()
        self.listener = tf2_ros.TransformListener(self.tf)
        self.server = actionlib.SimpleActionServer('perform_task', PerformTaskAction, self.execute, auto_start=False)
        self.server.register_preempt_callback(node.arm.halt)
        self.server.start()

    def active(self) -> bool:
        return self.server.is_active()

    def read_objects(self, names):
        """The pose of each of ``names`` that TF knows, fresh, in the arm's base frame."""
        found, now = {}, rospy.get_time()
        for name in names:
            try:
                transform = self.tf.lookup_transform(self.node.profile.base_frame, name, rospy.Time(0))
            except (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException):
                continue
            stamp = transform.header.stamp.to_sec() or now  # a chain of static transforms has no time
            if now - stamp > self.node.params['object_timeout']:
                rospy.logwarn_throttle(5, f'perform_task: the TF of {name} is {now - stamp:.1f} s old: not used')
                continue
            t, q = transform.transform.translation, transform.transform.rotation
            found[name] = (np.array([t.x, t.y, t.z]), np.array([q.x, q.y, q.z, q.w]))
        return found

    def check(self, goal):
        """The goal's program, and why it cannot be performed ('' if it can be tried)."""
        try:
            program = parse_program(goal.program, goal.source or 'the program')
        except ProgramError as error:
            return None, str(error)
        speed = goal.speed_scale or 1.0
        if not MIN_SPEED <= speed <= 3.0:
            return program, f'speed_scale must be in [{MIN_SPEED:g}, 3], got {goal.speed_scale:g}'
        if self.node.arm.pose_stale():
            return program, f'no driver: no fresh tool pose on {self.node.profile.tool_pose_topic} of the arm'
        return program, ''

    def should_stop(self) -> str:
        return self.node.should_stop(self.server)

    def execute(self, goal) -> None:
        result = PerformTaskResult()
        if not self.node.busy.acquire(blocking=False):
            result.success, result.message = False, 'refused: another goal is being performed'
            self.server.set_aborted(result, result.message)
            return
        try:
            self.node.operator = ''
            self.node.arm.resume()
            program, problem = self.check(goal)
            if problem:
                self.node.arm.send_twist(np.zeros(6))
                result.success, result.message = False, f'refused: {problem}'
                self.server.set_aborted(result, result.message)
                return
            runner = ProgramRunner(self.node.library, self.node.performer.options, goal.speed_scale or 1.0)
            outcomes = runner.perform(
                program, self.node.arm, lambda: self.read_objects(program.objects), self.should_stop,
                lambda index, progress, error: self.server.publish_feedback(PerformTaskFeedback(
                    index, program.steps[index].label, program.steps[index].frame, progress, error)))
        finally:
            self.node.busy.release()
        for outcome in outcomes:
            pose = Pose()
            if outcome.goal is not None:
                (pose.position.x, pose.position.y, pose.position.z) = outcome.goal[0].tolist()
                (pose.orientation.x, pose.orientation.y, pose.orientation.z,
                 pose.orientation.w) = outcome.goal[1].tolist()
            else:
                pose.orientation.w = 1.0
            result.steps.append(TaskStep(outcome.label, outcome.frame, outcome.success, outcome.message,
                                         outcome.seconds, outcome.error, pose))
        failed = [(i, o) for i, o in enumerate(outcomes) if not o.success]
        result.success = not failed
        result.message = f'performed {program.task} ({len(outcomes)} steps)' if not failed else \
            f'step {failed[0][0] + 1} ({failed[0][1].label} to {failed[0][1].frame}): {failed[0][1].message}'
        self.node.end_goal(self.server, result)
