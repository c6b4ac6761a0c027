"""The belief over goals: evidence from the operator's commands, the hand's pose and the recogniser."""
import math

import numpy as np
import pytest

from lfd_actions.assist.intent import FREE, Intent, IntentSettings
from lfd_actions.assist.policy import Goal
from lfd_actions.study.motion import down_orientation

DOWN = down_orientation(0.0)
LEFT = Goal('grasp block_1', 'grasp', np.array([0.4, 0.2, 0.05]), DOWN, item='block_1')
RIGHT = Goal('grasp block_2', 'grasp', np.array([0.4, -0.2, 0.05]), DOWN, item='block_2')
HAND = np.array([0.2, 0.0, 0.05])
TICK = 0.025


def towards(goal, position=HAND, speed=0.1):
    way = goal.position - position
    return way / np.linalg.norm(way) * speed


def drive(intent, goals, linear, seconds, position=HAND, angular=(0.0, 0.0, 0.0)):
    for _ in range(int(round(seconds / TICK))):
        intent.update(goals, position, DOWN, linear, angular, TICK)


def test_heading_for_a_goal_makes_it_the_most_likely():
    intent = Intent()
    drive(intent, [LEFT, RIGHT], towards(LEFT), 1.0)
    p = intent.probabilities()
    assert p[LEFT.name] > 0.7 > 0.15 > p[RIGHT.name]
    assert intent.best() == (LEFT, p[LEFT.name])
    assert math.isclose(sum(p.values()), 1.0)


def test_at_start_and_at_rest_nothing_is_favoured():
    intent = Intent()
    intent.update([LEFT, RIGHT], HAND, DOWN, (0, 0, 0), (0, 0, 0), TICK)
    p = intent.probabilities()
    assert p[LEFT.name] == pytest.approx(p[RIGHT.name]) == pytest.approx(p[FREE])


def test_no_goal_ever_becomes_certain():
    settings = IntentSettings()
    intent = Intent(settings)
    drive(intent, [LEFT], towards(LEFT), 60.0)
    p = intent.probabilities()
    assert p[LEFT.name] < 1.0 - settings.floor / 2 and p[FREE] >= settings.floor / 2
    with pytest.raises(ValueError, match='certain'):
        IntentSettings(floor=0.0)


def test_moving_elsewhere_makes_free_the_most_likely():
    intent = Intent()
    drive(intent, [LEFT, RIGHT], (-0.1, 0.0, 0.0), 1.0)  # away from both
    p = intent.probabilities()
    assert p[FREE] > max(p[LEFT.name], p[RIGHT.name])


def test_the_belief_follows_a_change_of_mind_within_a_second():
    intent = Intent()
    drive(intent, [LEFT, RIGHT], towards(LEFT), 3.0)
    assert intent.best()[0] is LEFT
    for tick in range(40):
        intent.update([LEFT, RIGHT], HAND, DOWN, towards(RIGHT), (0, 0, 0), TICK)
        if intent.best()[0] is RIGHT:
            break
    assert intent.best()[0] is RIGHT and tick * TICK < 1.0


def test_the_belief_holds_while_the_pad_rests():
    intent = Intent()
    drive(intent, [LEFT, RIGHT], towards(LEFT), 1.0)
    before = intent.probabilities()
    drive(intent, [LEFT, RIGHT], (0.0, 0.0, 0.0), 5.0)
    assert intent.probabilities() == pytest.approx(before)


def test_turning_the_wrist_towards_a_goal_counts_for_it():
    turned = Goal('grasp block_3', 'grasp', LEFT.position, down_orientation(0.6), item='block_3')
    intent = Intent()
    drive(intent, [LEFT, turned], (0, 0, 0), 1.0, angular=(0.0, 0.0, 0.4))  # yaw towards 0.6
    p = intent.probabilities()
    assert p[turned.name] > p[LEFT.name]


def test_a_goal_the_hand_is_at_is_favoured():
    intent = Intent()
    intent.update([LEFT, RIGHT], LEFT.position + [0.002, 0.0, 0.0], DOWN, (0, 0, 0), (0, 0, 0), TICK)
    p = intent.probabilities()
    assert p[LEFT.name] > p[RIGHT.name] and p[LEFT.name] > p[FREE]


def test_the_recognisers_predicted_end_and_label_are_evidence():
    intent = Intent()
    intent.update([LEFT, RIGHT], HAND, DOWN, (0, 0, 0), (0, 0, 0), TICK)
    for _ in range(40):
        intent.observe_recognition('push', 0.9, RIGHT.position + [0.01, 0.0, 0.0], TICK)
    p = intent.probabilities()
    assert p[RIGHT.name] > p[LEFT.name] and p[RIGHT.name] > p[FREE]
    place = Goal('place block_1 in bowl', 'place', np.array([0.4, 0.0, 0.12]), item='block_1', target='bowl')
    intent = Intent()
    intent.update([LEFT, place], HAND, DOWN, (0, 0, 0), (0, 0, 0), TICK)
    for _ in range(40):
        intent.observe_recognition('lift', 1.0, None, TICK)
    p = intent.probabilities()
    assert p[place.name] > p[LEFT.name]
    before = dict(p)
    intent.observe_recognition('lift', float('nan'), None, TICK)  # a bad state is no evidence
    assert intent.probabilities() == pytest.approx(before)


def test_goals_that_stay_keep_their_scores_and_new_ones_start_even():
    intent = Intent()
    drive(intent, [LEFT, RIGHT], towards(LEFT), 1.0)
    left = intent.scores[LEFT.name]
    newcomer = Goal('grasp block_3', 'grasp', np.array([0.6, 0.0, 0.05]), DOWN)
    intent.update([LEFT, newcomer], HAND, DOWN, (0, 0, 0), (0, 0, 0), TICK)
    assert intent.scores[LEFT.name] == left and intent.scores[newcomer.name] == 0.0
    assert RIGHT.name not in intent.scores
    intent.update([], HAND, DOWN, (0, 0, 0), (0, 0, 0), TICK)
    assert intent.best() == (None, 0.0)


def test_lifting_a_held_block_beside_a_place_is_heading_for_it():
    # Holding a block low beside the stack, a little over the place (so the straight line to it leads
    # across and down) but under the height at which the block clears the scene: lifting is the way
    # there (up first, then across), and is evidence for the place, not against it.
    place = Goal('place block_3 on block_1', 'place', np.array([0.5, 0.1, 0.12]), item='block_3',
                 target='block_1', clearance=0.2)
    intent = Intent()
    drive(intent, [place], (0.0, 0.0, 0.05), 1.0, position=np.array([0.3, 0.1, 0.15]))
    lifted = intent.probabilities()
    assert lifted[place.name] > 0.6 > lifted[FREE]
    # Lowering there leads down, the way never does: it is no more than the straight line says.
    intent = Intent()
    drive(intent, [place], (0.0, 0.0, -0.05), 1.0, position=np.array([0.3, 0.1, 0.15]))
    assert intent.probabilities()[place.name] < lifted[place.name] - 0.2


def test_the_object_just_let_go_of_is_not_the_next_grasp():
    # Over block_1 just stacked, a little lower than a moment ago (a correction down): without the
    # let-go evidence its grasp is the most likely; with it, the other block's is, until the hand holds
    # something again.
    over = LEFT.position + [0.0, 0.0, 0.08]

    def correction_down(intent):
        drive(intent, [LEFT, RIGHT], (0.0, 0.0, -0.02), 0.5, position=over)
        drive(intent, [LEFT, RIGHT], (0.0, -0.05, 0.0), 0.2, position=over)  # turning for the other block
        return intent.probabilities()

    unaware = correction_down(Intent(IntentSettings(let_go=0.0)))
    assert unaware[LEFT.name] > unaware[RIGHT.name]
    intent = Intent()
    intent.held(['block_1'], [])  # it let go of block_1
    assert intent.let_go_of == 'block_1'
    aware = correction_down(intent)
    assert aware[RIGHT.name] > aware[LEFT.name]
    assert aware[LEFT.name] < unaware[LEFT.name] / 4
    intent.held([], [])  # nothing held before or now: it is still the one let go of
    assert intent.let_go_of == 'block_1'
    intent.held([], ['block_2'])  # holding something again: the prior is over
    assert intent.let_go_of is None
    twin = Intent(IntentSettings(let_go=0.0))
    twin.goals, twin.scores, twin._position = intent.goals, dict(intent.scores), intent._position
    assert intent.probabilities() == pytest.approx(twin.probabilities())
    intent.held(['block_2'], [])
    intent.reset()  # a new trial: nothing let go of yet
    assert intent.let_go_of is None
    with pytest.raises(ValueError):
        IntentSettings(let_go=-1.0)
