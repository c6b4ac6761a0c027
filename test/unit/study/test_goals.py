"""The scene's objects as assistance's goals: grasps over free blocks, places for the held one."""
import numpy as np
import pytest

from lfd_actions.arm.scene import BOWL_BASE, ObjectState
from lfd_actions.study.goals import BOWL_DROP, STACK_DROP, goals_from_objects
from lfd_actions.study.motion import GRASP_HEIGHT, down_orientation

UPRIGHT = np.array([0.0, 0.0, 0.0, 1.0])
HAND = np.array([0.3, 0.0, 0.2])
DOWN = down_orientation(0.1)


def state(x, y, z, held=False, orientation=UPRIGHT):
    return ObjectState(np.array([x, y, z]), np.asarray(orientation, float), np.zeros(3), np.zeros(3), held)


def test_nothing_held_a_grasp_over_each_free_block_pointing_down():
    objects = {'block_1': state(0.4, -0.2, 0.025), 'block_2': state(0.4, 0.0, 0.025),
               'bowl': state(0.4, 0.2, 0.0)}
    goals, problems = goals_from_objects(objects, HAND, DOWN)
    assert problems == [] and [g.name for g in goals] == ['grasp block_1', 'grasp block_2']
    first = goals[0]
    assert first.kind == 'grasp' and first.item == 'block_1'
    assert first.position == pytest.approx([0.4, -0.2, GRASP_HEIGHT])
    assert first.rotation[:, 2] == pytest.approx([0.0, 0.0, -1.0])  # pointing down
    # the fingers close across two faces, the way nearest the hand's (block at yaw 0: yaw 0)
    assert first.rotation == pytest.approx(down_orientation(0.0))


def test_a_block_with_another_on_it_is_no_grasp_and_no_place():
    objects = {'block_1': state(0.4, 0.0, 0.025), 'block_2': state(0.402, 0.0, 0.075),
               'block_3': state(0.3, -0.2, 0.025, held=True)}
    goals, _ = goals_from_objects(objects, np.array([0.3, -0.2, 0.06]), DOWN)
    assert [g.name for g in goals] == ['place block_3 on block_2']
    objects['block_3'] = state(0.3, -0.2, 0.025)
    goals, _ = goals_from_objects(objects, HAND, DOWN)
    assert [g.name for g in goals] == ['grasp block_2', 'grasp block_3']


def test_a_held_block_is_placed_on_the_others_and_in_the_bowl_as_it_hangs():
    hand = np.array([0.3, -0.2, 0.2])
    objects = {'block_1': state(0.301, -0.2, 0.2 - 0.012, held=True), 'block_2': state(0.45, 0.0, 0.025),
               'bowl': state(0.4, 0.2, 0.0)}
    goals, _ = goals_from_objects(objects, hand, DOWN)
    assert [g.name for g in goals] == ['place block_1 on block_2', 'place block_1 in bowl']
    on, into = goals
    assert on.kind == 'place' and on.target == 'block_2' and on.rotation is None
    offset = objects['block_1'].position - hand
    # where the held block's bottom is let go: over the top of block_2, over the bowl's floor
    assert on.position + offset - [0, 0, 0.025] == pytest.approx([0.45, 0.0, 0.05 + STACK_DROP])
    assert into.position + offset - [0, 0, 0.025] == pytest.approx([0.4, 0.2, BOWL_BASE + BOWL_DROP])


def test_a_scene_without_objects_offers_no_goals():
    assert goals_from_objects({}, HAND, DOWN) == ([], [])
    assert goals_from_objects({'bowl': state(0.4, 0.2, 0.0)}, HAND, DOWN) == ([], [])


def test_an_object_without_a_valid_pose_gives_no_goal_and_a_problem():
    objects = {'block_1': state(np.nan, 0.0, 0.025), 'block_2': state(0.4, 0.0, 0.025),
               'block_3': state(0.4, 0.1, 0.025, orientation=[0, 0, 0, 0])}
    goals, problems = goals_from_objects(objects, HAND, DOWN)
    assert [g.name for g in goals] == ['grasp block_2']
    assert problems == ['block_1 has no valid pose: no goal from it', 'block_3 has no valid pose: no goal from it']


def test_the_cup_is_grasped_pointing_down_and_a_held_cup_offers_no_place():
    cup = {'cup': state(0.38, -0.15, 0.0), 'bowl': state(0.4, 0.16, 0.0)}
    goals, _ = goals_from_objects(cup, HAND, DOWN)
    assert [g.name for g in goals] == ['grasp cup'] and goals[0].rotation[:, 2] == pytest.approx([0, 0, -1])
    cup['cup'] = state(0.38, -0.15, 0.1, held=True)
    assert goals_from_objects(cup, HAND, DOWN)[0] == []
