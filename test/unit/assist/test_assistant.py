"""The assistant on the command chain: off does nothing, on blends; the toggle, stale and missing inputs."""
import numpy as np
import pytest

from lfd_actions.arm.scene import ObjectState
from lfd_actions.assist.assistant import AssistSettings, Assistant, goal_markers
from lfd_actions.study.goals import goals_from_objects
from lfd_actions.study.motion import down_orientation

DOWN = down_orientation(0.0)
HAND = np.array([0.2, -0.15, 0.15])  # above the clearance (the block's top, the fingers, a margin)
BLOCK = ObjectState(np.array([0.45, -0.1, 0.025]), np.array([0, 0, 0, 1.0]), np.zeros(3), np.zeros(3))
TICK = 0.025
TOWARDS = (0.1, 0.0, 0.0, 0.0, 0.0, 0.0)  # +x: the block is ahead, a little to the left


def assistant(mode='blend', **settings):
    helper = Assistant(AssistSettings(mode=mode, **settings), goals_from_objects)
    helper.set_hand(HAND, DOWN, 0.0)
    helper.set_objects({'block_1': BLOCK}, 0.0)
    return helper


def run(helper, command, seconds, start=0.0, objects=True):
    steps, now = [], start
    for _ in range(int(round(seconds / TICK))):
        helper.set_hand(HAND, DOWN, now)
        if objects:
            helper.set_objects({'block_1': BLOCK}, now)
        steps.append(helper.step(command, now, TICK))
        now += TICK
    return steps


def test_mode_none_passes_everything_untouched_and_computes_nothing():
    helper = assistant('none')
    for step in run(helper, TOWARDS, 2.0):
        assert step.arm == TOWARDS and step.blended is None and step.goals == () and step.log == []
    assert helper.step(None, 2.0, TICK).arm is None
    assert helper.toggle() == [] and not helper.enabled


def test_blend_bends_the_command_once_the_belief_is_sure():
    steps = run(assistant(), TOWARDS, 2.0)
    shares = [step.blended.share[0] for step in steps]
    assert shares[0] < 0.1 * max(shares)  # hardly sure yet: hardly changed
    last = steps[-1]
    assert last.blended.share[0] == pytest.approx(helper_most())
    assert last.blended.goal.name == 'grasp block_1' and last.arm[1] > 0  # bent towards the block
    assert np.linalg.norm(last.arm[:3]) <= 0.1 + 1e-12
    assert last.probabilities['grasp block_1'] > 0.8


def helper_most():
    return AssistSettings().blend.most


def test_nobody_at_the_pad_no_motion():
    helper = assistant()
    run(helper, TOWARDS, 2.0)  # the belief is sure now
    assert helper.step(None, 2.0, TICK).arm is None
    assert helper.step((0.0,) * 6, 2.025, TICK).arm == (0.0,) * 6


def test_the_button_turns_it_off_and_on():
    helper = assistant()
    run(helper, TOWARDS, 2.0)
    assert 'off' in helper.toggle()[0][1]
    step = run(helper, TOWARDS, 0.1, start=2.0)[-1]
    assert step.arm == TOWARDS and step.probabilities['grasp block_1'] > 0.8  # the belief is still kept
    assert 'on' in helper.toggle()[0][1]
    assert run(helper, TOWARDS, 0.1, start=2.1)[-1].arm != TOWARDS


def test_a_scene_without_objects_says_so_once_and_passes_commands():
    helper = Assistant(AssistSettings(mode='blend'), goals_from_objects)
    logs = []
    for tick in range(80):
        helper.set_hand(HAND, DOWN, tick * TICK)
        helper.set_objects({}, tick * TICK)
        step = helper.step(TOWARDS, tick * TICK, TICK)
        assert step.arm == TOWARDS and step.goals == ()
        logs += step.log
    assert len(logs) == 1 and 'no goals' in logs[0][1] and 'unchanged' in logs[0][1]


def test_stale_or_missing_object_poses_give_no_assistance_said_once():
    helper = Assistant(AssistSettings(mode='blend', objects_timeout=1.0), goals_from_objects)
    logs = []
    for step in run(helper, TOWARDS, 1.0, objects=False):
        assert step.arm == TOWARDS
        logs += step.log
    assert [text for _, text in logs] == ['assistance: no object poses yet: no assistance from them']
    helper.set_objects({'block_1': BLOCK}, 1.0)
    steps = run(helper, TOWARDS, 3.0, start=1.0, objects=False)  # they stop coming
    logs = [line for step in steps for line in step.log]
    assert logs[0] == ('info', 'assistance: 1 goal(s) again')
    assert len(logs) == 2 and 'over 1 s old' in logs[1][1]
    assert steps[-1].arm == TOWARDS and steps[-1].goals == ()
    back = run(helper, TOWARDS, 2.0, start=4.0)
    assert back[0].log == [('info', 'assistance: 1 goal(s) again')] and back[-1].arm != TOWARDS


def test_a_bad_object_pose_is_left_out_and_said_once():
    helper = assistant()
    bad = ObjectState(np.array([np.nan, 0, 0]), np.array([0, 0, 0, 1.0]), np.zeros(3), np.zeros(3))
    logs = []
    for tick in range(10):
        helper.set_objects({'block_1': BLOCK, 'block_2': bad}, tick * TICK)
        logs += helper.step(TOWARDS, tick * TICK, TICK).log
    assert logs == [('warn', 'assistance: block_2 has no valid pose: no goal from it')]


def test_no_hand_pose_no_assistance():
    helper = Assistant(AssistSettings(mode='blend', pose_timeout=0.5), goals_from_objects)
    helper.set_objects({'block_1': BLOCK}, 0.0)
    step = helper.step(TOWARDS, 0.0, TICK)
    assert step.arm == TOWARDS and 'no hand pose' in step.log[0][1]
    helper.set_hand([np.nan, 0, 0], DOWN, 0.1)  # a bad pose is not taken
    assert helper.step(TOWARDS, 0.1, TICK).arm == TOWARDS


def test_against_the_assistance_the_operator_wins_on_the_very_tick():
    helper = assistant()
    run(helper, TOWARDS, 2.0)
    away = (-0.1, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert helper.step(away, 2.0, TICK).arm == away


def test_a_recognisers_state_is_evidence_while_fresh():
    helper = Assistant(AssistSettings(mode='blend', recognition_timeout=0.5), goals_from_objects)
    block_2 = ObjectState(np.array([0.45, -0.3, 0.025]), np.array([0, 0, 0, 1.0]), np.zeros(3), np.zeros(3))
    helper.set_recognition('push', 1.0, [0.45, -0.3, 0.05], 0.0)
    for tick in range(10):
        helper.set_hand(HAND, DOWN, tick * TICK)
        helper.set_objects({'block_1': BLOCK, 'block_2': block_2}, tick * TICK)
        step = helper.step(None, tick * TICK, TICK)
    assert step.probabilities['grasp block_2'] > step.probabilities['grasp block_1']
    stale = step.probabilities
    for tick in range(40, 60):
        helper.set_hand(HAND, DOWN, tick * TICK)
        helper.set_objects({'block_1': BLOCK, 'block_2': block_2}, tick * TICK)
        step = helper.step(None, tick * TICK, TICK)
    assert step.probabilities == pytest.approx(stale)  # older than 0.5 s: nothing more


def test_markers_are_coloured_by_probability():
    helper = assistant()
    step = run(helper, TOWARDS, 2.0)[-1]
    markers = goal_markers(step.goals, step.probabilities)
    assert [m['name'] for m in markers] == ['grasp block_1']
    likely = markers[0]
    unlikely = goal_markers(step.goals, {'grasp block_1': 0.0})[0]
    assert likely['rgba'][0] > unlikely['rgba'][0] and likely['rgba'][2] < unlikely['rgba'][2]
    assert likely['diameter'] > unlikely['diameter'] and likely['position'] == tuple(step.goals[0].position)
    assert likely['text'].startswith('grasp block_1 0.')


def test_settings_are_checked():
    with pytest.raises(ValueError, match='none, blend'):
        AssistSettings(mode='shared')
    with pytest.raises(ValueError, match='objects_timeout'):
        AssistSettings(objects_timeout=0.0)


def test_the_objects_say_what_the_hand_let_go_of():
    helper = assistant()
    held = ObjectState(BLOCK.position, BLOCK.orientation, np.zeros(3), np.zeros(3), held=True)
    assert helper.intent.let_go_of is None
    helper.set_objects({'block_1': held}, 0.1)
    assert helper.intent.let_go_of is None  # held, not let go of
    helper.set_objects({'block_1': BLOCK}, 0.2)
    assert helper.intent.let_go_of == 'block_1'
    helper.set_objects({'block_1': BLOCK}, 0.3)
    assert helper.intent.let_go_of == 'block_1'  # until something is held again
    helper.set_objects({'block_1': held}, 0.4)
    assert helper.intent.let_go_of is None
