"""learn_task's logic: steps from the parts and the fingers, each step's frame, several demonstrations aligned."""
import numpy as np
import pytest

from lfd_actions.task.frames import BASE
from lfd_actions.task.learning import LearningError, finger_events, learn_program
from lfd_actions.task.program import POSITION_TOLERANCE

from task_demos import CLOSED, PartsOf, place_demonstration


def learn(*pairs, frames='choose'):
    return learn_program([demo for demo, _ in pairs], None, 'place_in_bowl', frames=frames,
                         segment=PartsOf(*pairs)).program


def summary(program):
    return [(s.label, s.frame, s.fingers, s.carries) for s in program.steps]


def test_the_fingers_close_on_the_block_and_open_over_the_bowl():
    demo, _ = place_demonstration()
    events = finger_events(demo)
    assert [(e.kind, e.item) for e in events] == [('close', 'block_1'), ('open', 'block_1')]
    assert demo.joint_positions[events[0].index, 6] < 0.1 and demo.joint_positions[events[0].end, 6] > 0.6
    # fingers that ease off what they squeeze, quickly but by 0.03 rad, make no event
    demo.samples[events[0].end + 5:events[1].index, [19, 22]] = CLOSED - 0.03
    assert [(e.kind, e.item) for e in finger_events(demo)] == [('close', 'block_1'), ('open', 'block_1')]


def test_one_demonstration_becomes_steps_in_the_frames_of_what_each_ends_over_or_carries():
    program = learn(place_demonstration())
    assert summary(program) == [('push', 'block_1', 'none', ''), ('grasp', 'block_1', 'close', ''),
                                ('lift', 'block_1', 'none', 'block_1'), ('sweep', 'bowl', 'none', 'block_1'),
                                ('grasp', 'bowl', 'open', 'block_1'), ('grasp', 'bowl', 'none', '')]
    approach, grasp, lift, carry, lower, _ = program.steps
    np.testing.assert_allclose(approach.position, (0, 0, 0.125), atol=1e-6)  # over the block's centre
    # where the fingers began to close (the speed's window sees them 75 ms early: 0.1 mm up)
    np.testing.assert_allclose(grasp.position, (0, 0, 0.025), atol=2e-4)
    np.testing.assert_allclose(lift.position, (0, 0, 0.125), atol=1e-6)  # over where it was when grasped
    np.testing.assert_allclose(carry.held_at, (0, 0, 0.025), atol=1e-6)  # the block under the tool point
    np.testing.assert_allclose(lower.position, (0, 0, 0.10), atol=2e-4)
    assert grasp.tolerance == POSITION_TOLERANCE and approach.tolerance > POSITION_TOLERANCE
    assert all(s.path is not None and s.duration == pytest.approx(s.path[-1, 0]) for s in program.steps)
    np.testing.assert_allclose(grasp.path[-1, 1:4], (0.38, -0.15, 0.05), atol=2e-4)
    assert program.learned_from == ['synthetic:1'] and program.objects == ['block_1', 'bowl']
    assert grasp.sources[0].startswith('synthetic:1 [')


def test_the_baseline_keeps_every_goal_where_the_hand_was_in_the_base_frame():
    program = learn(place_demonstration(), frames='base')
    assert {s.frame for s in program.steps} == {BASE}
    np.testing.assert_allclose(program.steps[1].position, (0.38, -0.15, 0.05), atol=2e-4)
    assert all(s.held_at is None for s in program.steps)


def test_several_demonstrations_agree_on_the_frames_and_their_goals_are_averaged():
    layouts = [((0.38, -0.15), (0.40, 0.16)), ((0.33, -0.20), (0.45, 0.10)), ((0.42, -0.10), (0.36, 0.20))]
    pairs = [place_demonstration(block, bowl, f'synthetic:{k}') for k, (block, bowl) in enumerate(layouts, 1)]
    program = learn(*pairs)
    assert summary(program) == summary(learn(pairs[0]))
    np.testing.assert_allclose(program.steps[1].position, (0, 0, 0.025), atol=2e-4)
    assert len(program.steps[1].sources) == 3 and program.learned_from == ['synthetic:1', 'synthetic:2', 'synthetic:3']


def test_with_several_demonstrations_consistency_finds_the_frame_the_rule_misses():
    # the hand first stops 8 cm beside the block: over nothing, so one demonstration keeps it in the
    # base frame; three at different layouts show it is always the same place beside the block
    layouts = [(0.38, -0.15), (0.33, -0.20), (0.42, -0.10)]
    pairs = [place_demonstration(block, (0.40, 0.16), f'synthetic:{k}', hover=(0.08, 0.0))
             for k, block in enumerate(layouts, 1)]
    assert learn(pairs[0]).steps[0].frame == BASE
    program = learn(*pairs)
    assert program.steps[0].frame == 'block_1'
    np.testing.assert_allclose(program.steps[0].position, (0.08, 0.0, 0.125), atol=1e-6)


def test_an_extra_waypoint_in_one_demonstration_is_left_out_of_the_alignment():
    pairs = [place_demonstration((0.38, -0.15), (0.40, 0.16), 'synthetic:1'),
             place_demonstration((0.33, -0.20), (0.45, 0.10), 'synthetic:2', extra=(0.40, 0.0, 0.2)),
             place_demonstration((0.42, -0.10), (0.36, 0.20), 'synthetic:3')]
    program = learn(*pairs)
    assert summary(program) == summary(learn(pairs[0]))
    assert [len(s.sources) for s in program.steps] == [3] * 6


def test_demonstrations_of_different_things_are_refused():
    pairs = [place_demonstration(source='synthetic:1'), place_demonstration(source='synthetic:2', release=False)]
    with pytest.raises(LearningError, match='synthetic:2 does not show what synthetic:1 shows: the hand closes '
                                            'on block_1 there, closes on block_1, lets go of block_1 in the first'):
        learn(*pairs)


def test_a_demonstration_without_objects_or_none_at_all_is_refused():
    demo, segments = place_demonstration(source='demos.csv:4')
    demo.objects = {}
    with pytest.raises(LearningError, match='demos.csv:4: the demonstration watched no objects'):
        learn((demo, segments))
    with pytest.raises(LearningError, match="no demonstrations of 'place_in_bowl'"):
        learn_program([], None, 'place_in_bowl')
    with pytest.raises(ValueError, match='frames must be one of choose, base'):
        learn_program([demo], None, 'place_in_bowl', frames='table')
