"""A program performed step by step on a kinematic arm: goals where the objects stand now, fingers after the
motion, refusals with nothing moved, a stop at once, no grasp where the hand did not arrive."""
import re

import numpy as np
import pytest

from lfd_actions.rotations import quaternion_to_matrix
from lfd_actions.perform.library import Library
from lfd_actions.perform.primitive import DT, Plan
from lfd_actions.perform.tracking import Arm
from lfd_actions.task.execution import (FINGER_ANGLES, MAX_CORRECTION, ProgramRunner, check, goal_in_scene,
                                        hold_plan, trimmed)
from lfd_actions.task.learning import learn_program
from lfd_actions.task.program import Program, Step, parse_program

from helpers import random_demonstration
from task_demos import DOWN, HANG, HOME, OPEN, PartsOf, place_demonstration


class PointArm(Arm):
    """A tool that moves exactly as commanded (no joints, no limits); ``floor``: lowest it goes."""

    rate = 40.0

    def __init__(self, position=HOME, floor=-1.0):
        self.time, self.floor = 0.0, floor
        self.position = np.array(position, float)
        self.rotation = quaternion_to_matrix(DOWN)
        self.finger_angles = np.full(2, OPEN)
        self.twist = np.zeros(6)
        self.twists, self.finger_goals = [], []

    def now(self):
        return self.time

    def pose(self):
        return self.time, self.position.copy(), self.rotation.copy()

    def fingers(self):
        return self.finger_angles.copy()

    def send_twist(self, twist):
        self.twist = np.asarray(twist, float).copy()
        self.twists.append((self.time, self.twist.copy()))

    def send_fingers(self, angles):
        self.finger_angles = np.asarray(angles, float).copy()
        self.finger_goals.append((self.time, float(np.mean(angles))))

    def wait_until(self, time):
        while self.time < time - 1e-9:
            step = min(0.005, time - self.time)
            self.position = self.position + self.twist[:3] * step
            self.position[2] = max(self.position[2], self.floor)
            angle = float(np.linalg.norm(self.twist[3:])) * step
            if angle > 0:
                axis = self.twist[3:] / np.linalg.norm(self.twist[3:])
                quaternion = np.concatenate([np.sin(angle / 2) * axis, [np.cos(angle / 2)]])
                self.rotation = quaternion_to_matrix(quaternion) @ self.rotation
            self.time += step


class Scene:
    """Objects that stand still, but for the one the closed fingers hold, which hangs under the tool."""

    def __init__(self, arm, block=(0.38, -0.15), bowl=(0.40, 0.16)):
        self.arm = arm
        self.poses = {'block_1': (np.array([block[0], block[1], 0.025]), np.array([0.0, 0, 0, 1])),
                      'bowl': (np.array([bowl[0], bowl[1], 0.0]), np.array([0.0, 0, 0, 1]))}
        self.held = False

    def __call__(self):
        closed = float(np.mean(self.arm.finger_angles)) > 0.5
        near = np.linalg.norm(self.poses['block_1'][0] - self.arm.position) < 0.05
        self.held = closed and (self.held or near)
        if self.held:
            self.poses['block_1'] = (self.arm.position - [0, 0, HANG], self.poses['block_1'][1])
        return {name: (p.copy(), q.copy()) for name, (p, q) in self.poses.items()}


@pytest.fixture(scope='module')
def program():
    demo, segments = place_demonstration()
    return learn_program([demo], None, 'place_in_bowl', segment=PartsOf((demo, segments))).program


@pytest.fixture(scope='module')
def library():
    rng = np.random.default_rng(0)
    return Library([random_demonstration(rng, label=label) for label in ('push', 'grasp', 'lift', 'sweep')])


def test_a_program_is_performed_where_the_objects_stand_now(program, library):
    arm = PointArm()
    scene = Scene(arm, block=(0.33, -0.20), bowl=(0.44, 0.12))  # not where they were demonstrated
    outcomes = ProgramRunner(library).perform(program, arm, scene)
    assert all(o.success for o in outcomes), [o.message for o in outcomes]
    closes = [t for t, angle in arm.finger_goals if angle == FINGER_ANGLES['close']]
    opens = [t for t, angle in arm.finger_goals if angle == FINGER_ANGLES['open']]
    assert len(closes) == 1 and len(opens) == 1 and closes[0] < opens[0]
    # the fingers closed at the new block's grasp pose and opened over the new bowl
    np.testing.assert_allclose(outcomes[1].goal[0], (0.33, -0.20, 0.05), atol=5e-4)
    assert outcomes[1].end >= closes[0] >= outcomes[1].start
    np.testing.assert_allclose(outcomes[4].goal[0][:2], (0.44, 0.12), atol=5e-4)
    block, _ = scene.poses['block_1']
    np.testing.assert_allclose(block[:2], (0.44, 0.12), atol=0.005)
    assert np.all(arm.twists[-1][1] == 0.0)
    assert max(np.linalg.norm(t[:3]) for _, t in arm.twists) <= 0.2 + 1e-9


def test_an_object_missing_from_the_scene_is_refused_and_nothing_moves(program, library):
    arm = PointArm()
    outcomes = ProgramRunner(library).perform(program, arm, lambda: {k: v for k, v in Scene(arm)().items()
                                                                      if k != 'bowl'})
    assert outcomes[0].message == ('refused: bowl is not in the scene (the program needs block_1, bowl; '
                                   'seen: block_1)')
    assert all(o.message == 'not performed: the program was refused' for o in outcomes[1:])
    assert not arm.twists and not arm.finger_goals and np.allclose(arm.position, HOME)


def test_a_goal_out_of_reach_is_refused_and_nothing_moves(program, library):
    arm = PointArm()
    outcomes = ProgramRunner(library).perform(program, arm, Scene(arm, bowl=(0.95, 0.3)))
    assert outcomes[0].message.startswith('refused: step 4 (sweep to bowl) is out of reach: its goal is ')
    assert 'beyond the reach' in outcomes[0].message
    assert not arm.twists and not arm.finger_goals


def test_a_label_the_library_does_not_know_is_refused_with_its_line(program, library):
    text = ('task: t\nsteps:\n- label: wave\n  frame: base\n'
            '  goal: {position: [0.3, 0, 0.3], orientation: [1, 0, 0, 0]}\n')
    arm = PointArm()
    outcomes = ProgramRunner(library).perform(parse_program(text, 'hand.yaml'), arm, Scene(arm))
    assert outcomes[0].message == ("refused: hand.yaml:3: step 1: no primitive 'wave' is known "
                                   '(labels: grasp, lift, push, sweep)')
    assert not arm.twists


def test_a_stop_sends_a_zero_at_once_and_the_rest_is_not_performed(program, library):
    arm = PointArm()
    outcomes = ProgramRunner(library).perform(program, arm, Scene(arm),
                                              should_stop=lambda: 'cancelled' if arm.now() > 4.0 else '')
    stopped = [o for o in outcomes if o.message == 'stopped: cancelled']
    assert len(stopped) == 1
    later = outcomes[stopped[0].index + 1:]
    assert later and all(o.message == 'not performed: cancelled' for o in later)
    moment, last = arm.twists[-1]
    assert np.all(last == 0.0) and moment == pytest.approx(4.0, abs=0.03)
    assert all(t <= 4.0 + 0.03 for t, _ in arm.finger_goals)


def test_a_step_that_ends_off_its_goal_ends_the_program_before_the_fingers_close(program, library):
    arm = PointArm(floor=0.08)  # something under the hand: it cannot go down to the block
    outcomes = ProgramRunner(library).perform(program, arm, Scene(arm))
    assert outcomes[0].success and not outcomes[1].success
    assert re.match(r'ended (29|30)\.\d mm and 0\.000 rad from its goal \(tolerance 4\.0 mm', outcomes[1].message)
    assert not arm.finger_goals
    assert all(o.message == f'not performed: step 2: {outcomes[1].message}' for o in outcomes[2:])


def test_a_carried_object_that_sits_otherwise_in_the_hand_moves_the_goal_by_as_much():
    step = Step('sweep', 'bowl', np.array([0.0, 0.0, 0.15]), DOWN, carries='block_1',
                held_at=np.array([0.0, 0.0, 0.025]))
    bowl = (np.array([0.4, 0.16, 0.0]), np.array([0.0, 0, 0, 1]))
    tool = (np.array([0.3, 0.0, 0.2]), quaternion_to_matrix(DOWN))
    sitting = {'bowl': bowl, 'block_1': (tool[0] + [0.01, 0.0, -0.025], np.array([0.0, 0, 0, 1]))}
    position, _ = goal_in_scene(step, sitting, tool)
    np.testing.assert_allclose(position, (0.39, 0.16, 0.15), atol=1e-9)  # the block, not the hand, over the bowl
    slipped = {'bowl': bowl, 'block_1': (tool[0] + [0.2, 0.0, -0.025], np.array([0.0, 0, 0, 1]))}
    position, _ = goal_in_scene(step, slipped, tool)
    assert np.linalg.norm(position - (0.4, 0.16, 0.15)) == pytest.approx(MAX_CORRECTION)
    assert np.allclose(goal_in_scene(step, sitting)[0], (0.4, 0.16, 0.15))  # without the tool: no correction


def test_only_goals_of_objects_not_yet_carried_are_checked_before_the_start():
    far = Step('grasp', 'block_1', np.array([0.0, 0.0, 0.9]), DOWN)
    program = Program('t', [Step('lift', 'block_1', np.array([0.0, 0.0, 0.1]), DOWN, carries='block_1'), far])
    scene = {'block_1': (np.array([0.38, -0.15, 0.025]), np.array([0.0, 0, 0, 1]))}
    assert check(program, scene) == ''
    assert 'step 1 (grasp to block_1) is out of reach' in check(Program('t', [far]), scene)


def test_the_runner_refuses_a_speed_out_of_range(library):
    with pytest.raises(ValueError, match='speed must be in'):
        ProgramRunner(library, speed=5.0)


def test_a_plans_creeping_end_is_cut_and_a_hold_keeps_the_pose():
    n = 300
    times = np.arange(n) * DT
    positions = np.zeros((n, 3))
    positions[:, 0] = np.minimum(times, 1.0) * 0.2 + np.where(times > 1.0, 0.0005 * np.sin(times * 3), 0.0)
    quaternions = np.tile([0.0, 0, 0, 1], (n, 1))
    plan = Plan('x', 'test', times, positions, np.zeros((n, 3)), quaternions, np.zeros((n, 3)), np.zeros((n, 2)), [])
    cut = trimmed(plan)
    assert cut.duration == pytest.approx(0.99, abs=0.02) and len(cut.positions) == len(cut.times)
    going = Plan('x', 'test', times, np.outer(times, [0.1, 0, 0]), np.zeros((n, 3)), quaternions, np.zeros((n, 3)),
                 np.zeros((n, 2)), [])
    assert trimmed(going) is going
    hold = hold_plan(np.array([0.3, 0, 0.2]), DOWN, np.full(2, OPEN), 0.1, np.full(2, 0.7))
    assert hold.duration == pytest.approx(0.1) and np.ptp(hold.positions, axis=0).max() == 0.0
    assert hold.finger_moves[0][0] == 0.0 and np.all(hold.finger_moves[0][1] == 0.7)


def test_the_fingers_are_first_set_as_they_were_when_the_demonstration_began(program, library):
    assert program.fingers_at_start == 'open'
    arm = PointArm()
    arm.finger_angles = np.full(2, FINGER_ANGLES['close'])  # the simulator starts with them closed
    outcomes = ProgramRunner(library).perform(program, arm, Scene(arm))
    assert all(o.success for o in outcomes)
    assert arm.finger_goals[0] == (0.0, FINGER_ANGLES['open'])
    assert [angle for _, angle in arm.finger_goals] == [FINGER_ANGLES[a] for a in ('open', 'close', 'open')]
    already = PointArm()
    ProgramRunner(library).perform(program, already, Scene(already))
    assert [angle for _, angle in already.finger_goals] == [FINGER_ANGLES[a] for a in ('close', 'open')]
