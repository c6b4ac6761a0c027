"""The scripted demonstrator's plans: drawn from a seed, within the real recordings' ranges."""
import math

import numpy as np
import pytest

from lfd_actions import rotations
from lfd_actions.arm import kinematics as kin
from lfd_actions.arm import plans as planning


def test_envelope_eases_in_and_out():
    assert planning.envelope(0.0, 2.0, 0.2) == 0.0
    assert planning.envelope(0.1, 2.0, 0.2) == pytest.approx(0.5)
    assert planning.envelope(1.0, 2.0, 0.2) == 1.0
    assert planning.envelope(1.9, 2.0, 0.2) == pytest.approx(0.5)
    assert planning.envelope(2.0, 2.0, 0.2) == 0.0


def test_wobble_has_the_asked_spread():
    values = planning.wobble(np.random.default_rng(0), 200.0, 40.0, 0.01)
    assert values.shape == (8001, 3)
    assert np.std(values) == pytest.approx(0.01, rel=0.15)


def plans(seed):
    rng = np.random.default_rng(seed)
    return [planning.plan_primitive(label, rng, planning.HOME_POSITION, planning.HOME_ROTATION, 40.0)
            for label in planning.PRIMITIVES]


def test_the_same_seed_gives_the_same_plans():
    assert [p.parameters for p in plans(3)] == [p.parameters for p in plans(3)]
    assert [p.parameters for p in plans(3)] != [p.parameters for p in plans(4)]


def test_a_plan_takes_one_number_whatever_it_turns_out():
    low = np.array([0.2, -0.2, 0.3])
    high = np.array([0.2, -0.2, 0.8])  # little room to lift: the distance is clipped
    first, second = np.random.default_rng(1), np.random.default_rng(1)
    planning.plan_primitive('lift', first, low, planning.HOME_ROTATION, 40.0)
    planning.plan_primitive('lift', second, high, planning.HOME_ROTATION, 40.0)
    assert first.integers(1000) == second.integers(1000)


def test_plans_keep_to_the_real_ranges():
    rng = np.random.default_rng(5)
    for _ in range(30):
        lift = planning.plan_primitive('lift', rng, planning.HOME_POSITION, planning.HOME_ROTATION, 40.0)
        assert 0.16 <= lift.parameters['distance'] <= 0.40 and 0.075 <= lift.parameters['speed'] <= 0.12
        push = planning.plan_primitive('push', rng, planning.HOME_POSITION, planning.HOME_ROTATION, 40.0)
        hand = kin.approach_axis(planning.HOME_ROTATION)
        assert abs(push.parameters['heading'] - math.atan2(hand[1], hand[0])) < 1.0
        sweep = planning.plan_primitive('sweep', rng, planning.HOME_POSITION, planning.HOME_ROTATION, 40.0)
        assert sweep.parameters['omega'] > 0  # from the right side, across to the left
        assert 1.4 <= sweep.parameters['angle'] <= 2.8
        assert isinstance(sweep.phases[0], planning.Rest) and 0.35 <= sweep.phases[0].duration <= 0.8
    grasp = planning.plan_primitive('grasp', rng, planning.HOME_POSITION, planning.HOME_ROTATION, 40.0)
    fingers = [p.goal for p in grasp.phases if isinstance(p, planning.Fingers)]
    assert fingers == ['open', 'closed']


def test_the_reach_limits_a_lift():
    high = np.array([0.3, 0.0, 0.7])
    lift = planning.plan_primitive('lift', np.random.default_rng(0), high, planning.HOME_ROTATION, 40.0)
    end = high + np.array([0.0, 0.0, lift.parameters['distance']])
    assert np.linalg.norm(end - kin.SHOULDER) <= planning.REACH


def test_start_poses_near_the_real_ones():
    rng = np.random.default_rng(2)
    sides = []
    for _ in range(60):
        position, rotation = planning.plan_start('push', rng)
        radius = math.hypot(position[0], position[1])
        assert 0.28 <= radius <= 0.38 and 0.2 <= position[2] <= 0.55
        assert np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9)
        sides.append(position[1] > 0)
    assert 0.1 < np.mean(sides) < 0.45  # mostly on the right, as in the lab


def test_a_chain_starts_where_each_of_its_primitives_could():
    rng = np.random.default_rng(3)
    for _ in range(30):
        position, _ = planning.plan_start(['grasp', 'lift', 'sweep', 'push'], rng)
        radius = math.hypot(position[0], position[1])
        assert 0.32 <= radius <= 0.38 and 0.2 <= position[2] <= 0.45


def test_planned_end_follows_each_primitive():
    start = np.array([0.3, -0.1, 0.3])
    rng = np.random.default_rng(5)
    lift = planning.plan_primitive('lift', rng, start, planning.HOME_ROTATION, 40.0)
    end, rotation = planning.planned_end(lift, start, planning.HOME_ROTATION)
    assert end == pytest.approx(start + [0.0, 0.0, lift.parameters['distance']])
    assert rotation is planning.HOME_ROTATION
    sweep = planning.plan_primitive('sweep', rng, start, planning.HOME_ROTATION, 40.0)
    end, rotation = planning.planned_end(sweep, start, planning.HOME_ROTATION)
    turned = math.atan2(end[1], end[0]) - math.atan2(start[1], start[0])
    assert turned == pytest.approx(math.copysign(sweep.parameters['angle'], sweep.parameters['omega']))
    assert math.hypot(end[0], end[1]) == pytest.approx(math.hypot(start[0], start[1])
                                                       - sweep.parameters['inwards'])
    assert rotation == pytest.approx(rotations.rot_z(turned) @ planning.HOME_ROTATION)


def test_a_chain_without_room_for_its_lift_is_drawn_again():
    high = (np.array([0.3, -0.1, 0.52]), planning.HOME_ROTATION)  # 3 cm under the chain's ceiling
    assert not planning.chain_has_room(['lift', 'push'], high, [1, 2], True, 40.0)
    low = (np.array([0.3, -0.1, 0.25]), planning.HOME_ROTATION)
    assert planning.chain_has_room(['lift', 'push'], low, [1, 2], True, 40.0)
    rng = np.random.default_rng(11)
    for labels in (['push', 'lift', 'push'], ['lift', 'push', 'lift'], ['sweep', 'push', 'lift']):
        target, seeds = planning.draw_chain(labels, rng, None, False, 40.0)
        assert planning.chain_has_room(labels, target, seeds, False, 40.0)


def test_a_single_primitive_takes_the_first_draw():
    drawn = planning.draw_chain(['lift'], np.random.default_rng(4), True, True, 40.0)
    rng = np.random.default_rng(4)
    assert np.array_equal(drawn[0][0], planning.plan_start(['lift'], rng, True)[0])
    assert drawn[1] == [int(rng.integers(2 ** 63))]


def test_a_lift_in_a_chain_stays_under_the_ceiling():
    start = np.array([0.3, -0.1, 0.45])
    lift = planning.plan_primitive('lift', np.random.default_rng(0), start, planning.HOME_ROTATION, 40.0,
                               ceiling=planning.CHAIN_CEILING)
    assert start[2] + lift.parameters['distance'] <= planning.CHAIN_CEILING + 1e-9


def test_start_sides_follow_the_real_shares():
    plan = planning.schedule(list(planning.PRIMITIVES), 10, False)
    sides = planning.start_sides(plan, np.random.default_rng(2016))
    for label in planning.PRIMITIVES:
        lefts = sum(left for labels, left in zip(plan, sides) if labels[0] == label)
        assert lefts == round(planning.LEFT_SHARE[label] * 10)
    position, _ = planning.plan_start('sweep', np.random.default_rng(0), left=True)
    assert position[1] > 0


def test_schedule():
    assert planning.schedule(['lift', 'push'], 2, False) == [['lift'], ['push'], ['lift'], ['push']]
    assert planning.schedule(['grasp', 'lift'], 2, True) == [['grasp', 'lift'], ['grasp', 'lift']]
    with pytest.raises(ValueError, match='lift, push, sweep, grasp'):
        planning.schedule(['wave'], 1, False)
