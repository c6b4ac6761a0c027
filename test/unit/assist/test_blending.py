"""Policy blending: towards the goal, never faster than the operator, the operator always wins."""

import numpy as np
import pytest

from lfd_actions.assist.blending import BlendSettings, agreement, arbitration, blend, centred_descent
from lfd_actions.assist.policy import Goal, position_error, turn_error
from lfd_actions.study.motion import down_orientation

DOWN = down_orientation(0.0)
GOAL = Goal('grasp block_1', 'grasp', np.array([0.5, 0.1, 0.05]), down_orientation(0.5), item='block_1')
OTHER = Goal('grasp block_2', 'grasp', np.array([0.5, -0.3, 0.05]), DOWN, item='block_2')
HAND = np.array([0.3, 0.1, 0.05])  # 0.2 m behind the goal along x
SURE = {GOAL.name: 0.9, OTHER.name: 0.05, 'free': 0.05}
S = BlendSettings()


def norm(v):
    return float(np.linalg.norm(v))


def test_the_arbitration_curve():
    assert arbitration(0.0, S) == arbitration(S.threshold, S) == 0.0
    assert arbitration((S.threshold + S.full) / 2, S) == pytest.approx(S.most / 2)
    assert arbitration(S.full, S) == arbitration(1.0, S) == S.most
    values = [arbitration(c, S) for c in np.linspace(0, 1, 101)]
    assert values == sorted(values)
    with pytest.raises(ValueError):
        BlendSettings(most=1.0)  # the operator always keeps a share


def test_agreement_is_full_near_the_way_and_nothing_against_it():
    way = np.array([1.0, 0.0, 0.0])
    assert agreement(np.array([1.0, 0.5, 0.0]), way, S) == 1.0  # 27 deg
    assert agreement(np.array([1.0, 1.5, 0.0]), way, S) == 1.0  # 56 deg
    assert 0.0 < agreement(np.array([1.0, 3.0, 0.0]), way, S) < 1.0  # 72 deg
    assert agreement(np.array([0.0, 1.0, 0.0]), way, S) == 0.0
    assert agreement(np.array([-1.0, 0.2, 0.0]), way, S) == 0.0
    assert agreement(way, np.zeros(3), S) == 1.0  # at the goal: nothing to disagree with


def test_a_command_is_bent_towards_a_likely_goal_at_no_more_speed():
    command = (0.08, 0.06, 0.0, 0.0, 0.0, 0.0)  # 37 deg off the way
    out = blend(command, HAND, DOWN, [GOAL, OTHER], SURE)
    assert out.goal is GOAL and out.share[0] == pytest.approx(S.most)
    v = np.array(out.command[:3])
    assert norm(v) == pytest.approx(norm(command[:3]))  # far from the goal: turned, not slowed
    way = GOAL.position - HAND
    assert np.dot(v, way) / (norm(v) * norm(way)) > np.dot(command[:3], way) / (norm(command[:3]) * norm(way))
    w = np.array(out.command[3:])  # no turn asked: the wrist comes round with the hand
    assert np.dot(w, turn_error(GOAL, DOWN)) > 0 and norm(w) <= S.carry_turn + 1e-12


def test_below_the_threshold_the_command_passes_unchanged():
    command = (0.08, 0.06, 0.0, 0.0, 0.0, 0.1)
    unsure = {GOAL.name: 0.45, OTHER.name: 0.35, 'free': 0.2}
    out = blend(command, HAND, DOWN, [GOAL, OTHER], unsure)
    assert out.command == command and out.goal is None and out.share == (0.0, 0.0)


def test_against_the_assisted_direction_the_operator_gets_exactly_their_command():
    for command in [(-0.1, 0.0, 0.0, 0.0, 0.0, 0.0), (0.0, 0.1, 0.0, 0.0, 0.0, 0.0),
                    (0.0, 0.0, 0.0, 0.0, 0.0, -0.3)]:
        out = blend(command, HAND, DOWN, [GOAL, OTHER], SURE)
        assert out.command == command, command


def test_no_input_no_motion():
    out = blend((0.0,) * 6, HAND, DOWN, [GOAL, OTHER], SURE)
    assert out.command == (0.0,) * 6
    out = blend((0.0, 0.0, 0.0, 0.0, 0.0, 0.2), HAND, DOWN, [GOAL, OTHER], SURE)
    assert out.command[:3] == (0.0, 0.0, 0.0)  # turning only: the hand's point stays


@pytest.mark.parametrize('seed', range(4))
def test_never_faster_than_the_operator_in_either_part(seed):
    rng = np.random.default_rng(seed)
    for _ in range(100):
        command = tuple(rng.normal(0, 0.1, 6) * rng.integers(0, 2, 6))
        hand = rng.uniform([0.2, -0.4, 0.02], [0.6, 0.4, 0.4])
        p = rng.dirichlet([1, 1, 1])
        rotation = down_orientation(rng.uniform(-3, 3))
        out = blend(command, hand, rotation, [GOAL, OTHER], {GOAL.name: p[0], OTHER.name: p[1], 'free': p[2]})
        v, w = np.array(out.command[:3]), np.array(out.command[3:])
        assert norm(v) <= norm(command[:3]) + 1e-12
        if not np.any(command[:3]):
            assert not np.any(v)  # the hand's point is never moved unless the operator moves it
        if np.any(command[3:]) or not np.any(command[:3]):
            assert norm(w) <= norm(command[3:]) + 1e-12
        else:
            # the operator drives the hand alone: the wrist may come round with it, never faster
            # than carry_turn, and only towards the goal assisted towards
            assert norm(w) <= S.carry_turn + 1e-12
            if np.any(w):
                assert np.dot(w, turn_error(out.goal, rotation)) > 0


def test_the_wrist_comes_round_as_the_hand_arrives():
    command = (0.1, 0.0, 0.0, 0.0, 0.0, 0.0)  # straight at the goal, 0.2 m away
    out = blend(command, HAND, DOWN, [GOAL, OTHER], SURE)
    error = turn_error(GOAL, DOWN)
    w = np.array(out.command[3:])
    # the angle left spread over the way left at the hand's speed, times the share
    expected = norm(error) * 0.1 / norm(GOAL.position - HAND) * S.most
    assert norm(w) == pytest.approx(expected) and np.dot(w, error) / (norm(w) * norm(error)) == pytest.approx(1.0)
    assert out.share[1] == pytest.approx(S.most)
    slow = blend((0.05, 0.0, 0.0, 0.0, 0.0, 0.0), HAND, DOWN, [GOAL, OTHER], SURE)
    assert norm(slow.command[3:]) == pytest.approx(expected / 2)  # slower hand, slower wrist
    at = blend(command, GOAL.position - np.array([0.0005, 0, 0]), GOAL.rotation, [GOAL, OTHER], SURE)
    assert at.command[3:] == (0.0, 0.0, 0.0)  # come round already: nothing left to turn
    near = blend(command, GOAL.position - np.array([0.005, 0, 0]), DOWN, [GOAL, OTHER], SURE)
    assert norm(near.command[3:]) <= min(S.carry_turn, S.turn_gain * norm(error)) * S.most + 1e-12


def test_the_wrist_comes_round_only_while_the_operator_heads_for_the_goal():
    away = blend((-0.1, 0.0, 0.0, 0.0, 0.0, 0.0), HAND, DOWN, [GOAL, OTHER], SURE)
    assert away.command == (-0.1, 0.0, 0.0, 0.0, 0.0, 0.0)  # against the way: exactly the operator's
    unsure = blend((0.1, 0.0, 0.0, 0.0, 0.0, 0.0), HAND, DOWN, [GOAL, OTHER],
                   {GOAL.name: 0.3, OTHER.name: 0.3, 'free': 0.4})
    assert unsure.command[3:] == (0.0, 0.0, 0.0)
    off = blend((0.1, 0.0, 0.0, 0.0, 0.0, 0.0), HAND, DOWN, [GOAL, OTHER], SURE, BlendSettings(carry_turn=0.0))
    assert off.command[3:] == (0.0, 0.0, 0.0)  # carry_turn 0: the wrist only as the operator turns it
    own = blend((0.1, 0.0, 0.0, 0.0, 0.0, -0.3), HAND, DOWN, [GOAL, OTHER], SURE)
    assert own.command[5] < 0  # the operator turns it the other way: the operator's turn, no carrying
    with pytest.raises(ValueError):
        BlendSettings(carry_turn=-0.1)


def test_the_wrist_is_turned_towards_the_goals_orientation():
    error = turn_error(GOAL, DOWN)
    command = tuple([0.0, 0.0, 0.0] + list(0.4 * np.sign(error[2]) * np.array([0, 0, 1.0])))
    out = blend(command, GOAL.position, DOWN, [GOAL, OTHER], SURE)
    w = np.array(out.command[3:])
    assert norm(w) <= 0.4 + 1e-12 and np.dot(w, error) > 0
    at_goal = blend(command, GOAL.position, GOAL.rotation, [GOAL, OTHER], SURE)
    # at the goal: only the operator's share moves it
    assert norm(at_goal.command[3:]) == pytest.approx(0.4 * (1 - S.most))


def test_straight_from_above_the_cone_across_from_below_it():
    beside = np.array([0.3, 0.1, 0.1])  # 0.2 m across, 5 cm over the goal: below the 45 deg cone
    way = position_error(GOAL, beside)
    assert way[2] == 0.0 and way[0] > 0  # across, not down onto what stands beside the goal
    above = np.array([0.3, 0.1, 0.3])  # 25 cm over it: inside the cone
    assert position_error(GOAL, above) == pytest.approx(GOAL.position - above)  # straight at it
    over = np.array([0.505, 0.1, 0.06])
    assert position_error(GOAL, over)[2] < 0  # over it: down
    low = np.array([0.3, 0.1, 0.0])
    assert position_error(GOAL, low)[2] > 0  # below its height: up as well
    assert not np.any(position_error(GOAL, GOAL.position + [0.0005, 0.0, 0.0]))  # at the goal


def test_near_the_goal_the_assistance_slows_down():
    command = (0.02, 0.0, 0.0, 0.0, 0.0, 0.0)
    near = blend(command, GOAL.position - [0.004, 0.0, 0.0], GOAL.rotation, [GOAL, OTHER], SURE)
    far = blend(command, HAND, GOAL.rotation, [GOAL, OTHER], SURE)
    assert norm(near.command[:3]) < norm(far.command[:3]) == pytest.approx(0.02)


def test_centring_over_a_goal_is_braked_by_what_is_left_across():
    # High over a goal, 4 mm off across, the operator moving across only: the assistance moves the hand
    # across (up and down are the operator's), so it brakes by the 4 mm left across, not by the 15 cm to
    # the goal below (braked by those, it pushed at the operator's speed and overshot; on the development
    # users it cost stack_three 8 points of input effort, 2026-12-24).
    below = Goal('grasp block_1', 'grasp', np.array([0.5, 0.1, 0.05]), None, item='block_1')
    command = (0.02, 0.0, 0.0, 0.0, 0.0, 0.0)
    high = below.position + [-0.004, 0.0, 0.15]
    out = blend(command, high, DOWN, [below], {below.name: 0.95, 'free': 0.05})
    assert out.share[0] == pytest.approx(S.most)
    braked = (1 - S.most) * 0.02 + S.most * S.position_gain * 0.004
    assert norm(out.command[:3]) == pytest.approx(braked) and out.command[2] == 0.0


def test_a_rise_to_the_clearance_is_not_braked_as_if_the_hand_stopped_there():
    # Holding a block low beside the stack, the operator lifting: the way is up to the clearance, then
    # across. Near the top of the rise the hand still has the whole way across to go: it is braked by
    # that, not by the centimetre left up (braked by that, a lift slowed to a crawl just under the
    # clearance; on the development users it cost stack_three's lifts time, 2026-12-24).
    place = Goal('place block_1 on block_2', 'place', np.array([0.5, 0.1, 0.12]), item='block_1',
                 target='block_2', clearance=0.2)
    lifting = (0.0, 0.0, 0.08, 0.0, 0.0, 0.0)
    low = np.array([0.3, 0.1, 0.19])  # 1 cm under the clearance, 20 cm across from the place
    out = blend(lifting, low, DOWN, [place], {place.name: 0.95, 'free': 0.05})
    assert out.share[0] == pytest.approx(S.most)
    assert out.command[:3] == pytest.approx((0.0, 0.0, 0.08))  # up at the operator's speed
    over = np.array([0.5, 0.1, 0.125])  # over the place, 5 mm above it, lowering: braked by the 5 mm
    down = blend((0.0, 0.0, -0.02, 0.0, 0.0, 0.0), over, DOWN, [place], {place.name: 0.95, 'free': 0.05})
    assert norm(down.command[:3]) == pytest.approx((1 - S.most) * 0.02 + S.most * S.position_gain * 0.005)


def test_goals_in_the_same_direction_add_up_their_confidence():
    behind = Goal('grasp block_3', 'grasp', GOAL.position + [0.1, 0.0, 0.0], DOWN, item='block_3')
    split = {GOAL.name: 0.45, behind.name: 0.45, 'free': 0.1}
    out = blend((0.1, 0.0, 0.0, 0.0, 0.0, 0.0), HAND + [0.0, 0.02, 0.0], DOWN, [GOAL, behind], split)
    assert out.confidence[0] == pytest.approx(0.9) and out.share[0] > 0
    apart = {GOAL.name: 0.45, OTHER.name: 0.45, 'free': 0.1}
    out = blend((0.1, 0.0, 0.0, 0.0, 0.0, 0.0), HAND, DOWN, [GOAL, OTHER], apart)
    assert out.confidence[0] == pytest.approx(0.45) and out.share == (0.0, 0.0)


def test_without_goals_commands_pass():
    command = (0.1, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert blend(command, HAND, DOWN, [], {}).command == command


def test_a_place_goal_leaves_the_wrist_alone():
    place = Goal('place block_1 in bowl', 'place', np.array([0.5, 0.1, 0.12]), item='block_1', target='bowl')
    command = (0.1, 0.0, 0.0, 0.0, 0.0, 0.3)
    out = blend(command, HAND, DOWN, [place], {place.name: 0.95, 'free': 0.05})
    assert out.command[3:] == command[3:] and out.share[1] == 0.0
    assert norm(out.command[:3]) <= 0.1 + 1e-12 and out.command[2] == 0.0  # up and down are the operator's


def test_up_and_down_are_the_operators():
    below = Goal('grasp block_1', 'grasp', np.array([0.5, 0.1, 0.05]), None, item='block_1')
    high = np.array([0.49, 0.1, 0.2])  # over it (1 cm across), 15 cm up: the way is down
    across = blend((0.0, 0.05, 0.0, 0, 0, 0), high, DOWN, [below], {below.name: 0.95, 'free': 0.05})
    assert across.command[2] == 0.0  # moving across: not lowered
    down = blend((0.0, 0.0, -0.05, 0, 0, 0), high, DOWN, [below], {below.name: 0.95, 'free': 0.05})
    assert down.command[2] < 0 and down.command[0] > 0  # moving down: down, and over it
    up = blend((0.0, 0.0, 0.05, 0, 0, 0), high, DOWN, [below], {below.name: 0.95, 'free': 0.05})
    assert up.command == (0.0, 0.0, 0.05, 0.0, 0.0, 0.0)  # against the way: the operator's own
    straight_below = np.array([0.5, 0.1, 0.2])
    sideways = blend((0.05, 0.0, 0.0, 0, 0, 0), straight_below, DOWN, [below], {below.name: 0.95, 'free': 0.05})
    assert sideways.command == (0.05, 0.0, 0.0, 0.0, 0.0, 0.0) and sideways.share == (0.0, 0.0)


def _descend(settings, seconds=2.0, dt=0.02):
    """The operator pushes straight down at 5 cm/s from 20 cm over a goal and 3 cm off it across."""
    below = Goal('grasp block_1', 'grasp', np.array([0.5, 0.1, 0.05]), None, item='block_1')
    hand = below.position + [0.03, 0.0, 0.2]
    for _ in range(int(seconds / dt)):
        out = blend((0.0, 0.0, -0.05, 0, 0, 0), hand, DOWN, [below], {below.name: 0.95, 'free': 0.05}, settings)
        v = np.array(out.command[:3])
        assert norm(v) <= 0.05 + 1e-12  # never faster than the operator
        assert v[2] < 0 and v[0] <= 0  # down, and across only towards the goal's centre
        hand = hand + v * dt
    return hand - below.position


def test_going_down_the_hand_is_centred_over_the_goal_on_the_way():
    # Straight at the goal, a hand stopped 10 cm over it is still off-centre by half of where it started
    # (slow strokes across, at the user's fine speed, then do the rest); centred, it is over the goal.
    centred, straight = _descend(S), _descend(BlendSettings(centre_gain=0.0))
    assert centred[2] == pytest.approx(straight[2], abs=0.02) and 0.05 < centred[2] < 0.15
    assert abs(centred[0]) < 0.002 < 0.01 < abs(straight[0])


def test_the_way_down_leans_at_most_45_degrees_and_is_braked_near_the_goal():
    far_off = centred_descent(np.array([-0.015, 0.0, -0.1]), 0.05, S)  # 1.5 cm off: as far as the lean goes
    assert -far_off[0] == pytest.approx(0.05 * np.sqrt(0.5)) == pytest.approx(-far_off[2])
    assert norm(far_off) == pytest.approx(0.05)
    near = centred_descent(np.array([-0.001, 0.0, -0.004]), 0.05, S)  # 4 mm over it, 1 mm off
    assert -near[2] == pytest.approx(S.position_gain * 0.004) and -near[0] == pytest.approx(S.centre_gain * 0.001)
    over = centred_descent(np.array([0.0, 0.0, -0.1]), 0.05, S)  # over its centre: straight down
    assert over == pytest.approx([0.0, 0.0, -0.05])
    with pytest.raises(ValueError):
        BlendSettings(centre_gain=-1.0)
