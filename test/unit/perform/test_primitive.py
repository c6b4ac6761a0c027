"""Primitives learned and planned: the frame turns with the hand, the workspace is kept, fingers become goals."""
import math
import os

import numpy as np
import pytest

from lfd_actions import rotations
from lfd_actions.arm.plans import HOME_ROTATION
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration, read_dataset
from lfd_actions.perform.primitive import (Refused, Workspace, finger_moves, heading_change, learn,
                                           plan_from)


def demo(label, seed=0):
    return make_demonstration(label, np.random.default_rng(seed))


def test_learning_refuses_empty_short_and_nan_demonstrations():
    with pytest.raises(Refused, match='samples'):
        learn(Demonstration(np.zeros((2, 32)), 'lift', 'x:1'))
    broken = demo('lift')
    broken.samples[5, 26] = np.nan
    with pytest.raises(Refused, match='NaN'):
        learn(broken)


def test_a_lift_planned_from_elsewhere_still_rises_by_the_demonstrated_height():
    lift = learn(demo('lift'))
    position, rotation = np.array([0.1, -0.35, 0.3]), rotations.rot_z(-0.9) @ HOME_ROTATION
    plan = plan_from(lift, position, rotation, np.array([1.0, 1.0]))
    np.testing.assert_allclose(plan.positions[0], position, atol=1e-9)
    rise = plan.positions[-1] - position
    demonstrated = lift.path[1][-1]
    assert rise[2] == pytest.approx(demonstrated[2], abs=0.005)
    assert np.linalg.norm(rise) == pytest.approx(np.linalg.norm(demonstrated), abs=0.005)


def test_a_push_goes_where_the_hand_now_points():
    push = learn(demo('push'))
    turn = 0.8
    rotation = rotations.rot_z(turn) @ push.start_rotation
    plan = plan_from(push, push.start_position, rotation, np.array([1.0, 1.0]))
    travel = plan.positions[-1] - plan.positions[0]
    expected = rotations.rot_z(turn) @ push.path[1][-1]
    np.testing.assert_allclose(travel, expected, atol=0.005)
    assert heading_change(push.start_position, push.start_rotation, push.start_position, rotation) == \
        pytest.approx(turn)


def test_the_orientation_is_relative_to_the_hand():
    sweep = learn(demo('sweep'))
    rotation = rotations.rot_z(0.3) @ sweep.start_rotation
    plan = plan_from(sweep, sweep.start_position, rotation, np.array([1.0, 1.0]))
    np.testing.assert_allclose(np.abs(plan.quaternions[0] @ rotations.matrix_to_quaternion(rotation)), 1.0, atol=1e-9)


def test_the_workspace_names_what_is_wrong():
    workspace = Workspace()
    assert workspace.violation(np.array([[0.3, 0.0, 0.3]])) == ''
    assert 'reach' in workspace.violation(np.array([[0.9, 0.0, 0.3]]))
    assert 'table' in workspace.violation(np.array([[0.3, 0.0, -0.05]]))
    assert "base's axis" in workspace.violation(np.array([[0.05, 0.0, 0.3]]))


def test_fingers_opening_then_closing_become_two_goals():
    times = np.arange(200) * 0.01
    mean = np.concatenate([np.full(40, 1.0), np.linspace(1.0, 0.02, 40), np.full(40, 0.02),
                           np.linspace(0.02, 1.0, 40), np.full(40, 1.0)])
    moves = finger_moves(times, np.column_stack([mean, mean]))
    assert [round(t, 2) for t, _ in moves] == [0.4, 1.2]
    np.testing.assert_allclose(moves[0][1], [0.02, 0.02])
    np.testing.assert_allclose(moves[1][1], [1.0, 1.0])
    assert finger_moves(times, np.ones((200, 2))) == []


def test_plans_hold_the_last_pose_after_their_end():
    plan = plan_from(learn(demo('lift')), np.array([0.3, -0.2, 0.3]), HOME_ROTATION, np.ones(2))
    position, velocity, _, omega = plan.at(plan.duration + 5.0)
    np.testing.assert_allclose(position, plan.positions[-1])
    assert not velocity.any() and not omega.any()
    assert math.isclose(plan.at(0.0)[0][2], 0.3)


def test_a_grasp_opens_then_closes_once_and_a_lift_keeps_the_fingers_where_they_were():
    # The fingers' DMP rings after the hand's quick close; goals taken from it reopened the hand on
    # what it held. The goals come from the recorded fingers: open, then close, never back.
    path = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'data', 'default_demonstrations.csv')
    demos = read_dataset(path).demonstrations
    position = np.array([0.35, 0.0, 0.05])
    for grasp in [d for d in demos if d.label == 'grasp'][:3]:
        primitive = learn(grasp)
        for fingers in ([0.05, 0.05], [0.75, 0.9], [1.0, 1.0]):
            plan = plan_from(primitive, position, HOME_ROTATION, np.array(fingers))
            means = [float(np.mean(goal)) for _, goal in plan.finger_moves]
            assert len(means) == 2 and means[0] < 0.1 and means[1] > 0.95, means
            times = [t for t, _ in plan.finger_moves]
            assert 0.0 <= times[0] < times[1] <= plan.duration
    lift = learn(next(d for d in demos if d.label == 'lift'))  # demonstrated with closed fingers
    for fingers in ([0.75, 0.9], [1.0, 1.0], [0.05, 0.05]):   # on a block, closed, open: left so
        assert plan_from(lift, position, HOME_ROTATION, np.array(fingers)).finger_moves == []
