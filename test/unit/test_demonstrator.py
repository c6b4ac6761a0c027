"""The scripted demonstrator: plans drawn from a seed, and what they do to the simulated arm."""
import math
import os

import numpy as np
import pytest

from lfd_actions.arm import demonstrator as demo
from lfd_actions.arm import kinematics as kin
from lfd_actions.arm.simulation import MicoSimulation, connect, disconnect

from sim_driver import SimDriver

URDF = os.path.join(os.path.dirname(__file__), '..', '..', 'urdf', 'mico.urdf')


def test_envelope_eases_in_and_out():
    assert demo.envelope(0.0, 2.0, 0.2) == 0.0
    assert demo.envelope(0.1, 2.0, 0.2) == pytest.approx(0.5)
    assert demo.envelope(1.0, 2.0, 0.2) == 1.0
    assert demo.envelope(1.9, 2.0, 0.2) == pytest.approx(0.5)
    assert demo.envelope(2.0, 2.0, 0.2) == 0.0


def test_wobble_has_the_asked_spread():
    values = demo.wobble(np.random.default_rng(0), 200.0, 40.0, 0.01)
    assert values.shape == (8001, 3)
    assert np.std(values) == pytest.approx(0.01, rel=0.15)


def plans(seed):
    rng = np.random.default_rng(seed)
    return [demo.plan_primitive(label, rng, demo.HOME_POSITION, demo.HOME_ROTATION, 40.0)
            for label in demo.PRIMITIVES]


def test_the_same_seed_gives_the_same_plans():
    assert [p.parameters for p in plans(3)] == [p.parameters for p in plans(3)]
    assert [p.parameters for p in plans(3)] != [p.parameters for p in plans(4)]


def test_a_plan_takes_one_number_whatever_it_turns_out():
    low = np.array([0.2, -0.2, 0.3])
    high = np.array([0.2, -0.2, 0.8])  # little room to lift: the distance is clipped
    first, second = np.random.default_rng(1), np.random.default_rng(1)
    demo.plan_primitive('lift', first, low, demo.HOME_ROTATION, 40.0)
    demo.plan_primitive('lift', second, high, demo.HOME_ROTATION, 40.0)
    assert first.integers(1000) == second.integers(1000)


def test_plans_keep_to_the_real_ranges():
    rng = np.random.default_rng(5)
    for _ in range(30):
        lift = demo.plan_primitive('lift', rng, demo.HOME_POSITION, demo.HOME_ROTATION, 40.0)
        assert 0.16 <= lift.parameters['distance'] <= 0.40 and 0.075 <= lift.parameters['speed'] <= 0.12
        push = demo.plan_primitive('push', rng, demo.HOME_POSITION, demo.HOME_ROTATION, 40.0)
        hand = demo.approach_axis(demo.HOME_ROTATION)
        assert abs(push.parameters['heading'] - math.atan2(hand[1], hand[0])) < 1.0
        sweep = demo.plan_primitive('sweep', rng, demo.HOME_POSITION, demo.HOME_ROTATION, 40.0)
        assert sweep.parameters['omega'] > 0  # from the right side, across to the left
        assert 1.4 <= sweep.parameters['angle'] <= 2.8
        assert isinstance(sweep.phases[0], demo.Rest) and 0.35 <= sweep.phases[0].duration <= 0.8
    grasp = demo.plan_primitive('grasp', rng, demo.HOME_POSITION, demo.HOME_ROTATION, 40.0)
    fingers = [p.goal for p in grasp.phases if isinstance(p, demo.Fingers)]
    assert fingers == ['open', 'closed']


def test_the_reach_limits_a_lift():
    high = np.array([0.3, 0.0, 0.7])
    lift = demo.plan_primitive('lift', np.random.default_rng(0), high, demo.HOME_ROTATION, 40.0)
    end = high + np.array([0.0, 0.0, lift.parameters['distance']])
    assert np.linalg.norm(end - demo.SHOULDER) <= demo.REACH


def test_start_poses_near_the_real_ones():
    rng = np.random.default_rng(2)
    sides = []
    for _ in range(60):
        position, rotation = demo.plan_start('push', rng)
        radius = math.hypot(position[0], position[1])
        assert 0.28 <= radius <= 0.38 and 0.2 <= position[2] <= 0.55
        assert np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9)
        sides.append(position[1] > 0)
    assert 0.1 < np.mean(sides) < 0.45  # mostly on the right, as in the lab


def test_a_chain_starts_where_each_of_its_primitives_could():
    rng = np.random.default_rng(3)
    for _ in range(30):
        position, _ = demo.plan_start(['grasp', 'lift', 'sweep', 'push'], rng)
        radius = math.hypot(position[0], position[1])
        assert 0.32 <= radius <= 0.38 and 0.2 <= position[2] <= 0.45


def test_planned_end_follows_each_primitive():
    start = np.array([0.3, -0.1, 0.3])
    rng = np.random.default_rng(5)
    lift = demo.plan_primitive('lift', rng, start, demo.HOME_ROTATION, 40.0)
    end, rotation = demo.planned_end(lift, start, demo.HOME_ROTATION)
    assert end == pytest.approx(start + [0.0, 0.0, lift.parameters['distance']])
    assert rotation is demo.HOME_ROTATION
    sweep = demo.plan_primitive('sweep', rng, start, demo.HOME_ROTATION, 40.0)
    end, rotation = demo.planned_end(sweep, start, demo.HOME_ROTATION)
    turned = math.atan2(end[1], end[0]) - math.atan2(start[1], start[0])
    assert turned == pytest.approx(math.copysign(sweep.parameters['angle'], sweep.parameters['omega']))
    assert math.hypot(end[0], end[1]) == pytest.approx(math.hypot(start[0], start[1])
                                                       - sweep.parameters['inwards'])
    assert rotation == pytest.approx(demo.rot_z(turned) @ demo.HOME_ROTATION)


def test_a_chain_without_room_for_its_lift_is_drawn_again():
    high = (np.array([0.3, -0.1, 0.52]), demo.HOME_ROTATION)  # 3 cm under the chain's ceiling
    assert not demo.chain_has_room(['lift', 'push'], high, [1, 2], True, 40.0)
    low = (np.array([0.3, -0.1, 0.25]), demo.HOME_ROTATION)
    assert demo.chain_has_room(['lift', 'push'], low, [1, 2], True, 40.0)
    rng = np.random.default_rng(11)
    for labels in (['push', 'lift', 'push'], ['lift', 'push', 'lift'], ['sweep', 'push', 'lift']):
        target, seeds = demo.draw_chain(labels, rng, None, False, 40.0)
        assert demo.chain_has_room(labels, target, seeds, False, 40.0)


def test_a_single_primitive_takes_the_first_draw():
    drawn = demo.draw_chain(['lift'], np.random.default_rng(4), True, True, 40.0)
    rng = np.random.default_rng(4)
    assert np.array_equal(drawn[0][0], demo.plan_start(['lift'], rng, True)[0])
    assert drawn[1] == [int(rng.integers(2 ** 63))]


def test_a_lift_in_a_chain_stays_under_the_ceiling():
    start = np.array([0.3, -0.1, 0.45])
    lift = demo.plan_primitive('lift', np.random.default_rng(0), start, demo.HOME_ROTATION, 40.0,
                               ceiling=demo.CHAIN_CEILING)
    assert start[2] + lift.parameters['distance'] <= demo.CHAIN_CEILING + 1e-9


def test_start_sides_follow_the_real_shares():
    plan = demo.schedule(list(demo.PRIMITIVES), 10, False)
    sides = demo.start_sides(plan, np.random.default_rng(2016))
    for label in demo.PRIMITIVES:
        lefts = sum(left for labels, left in zip(plan, sides) if labels[0] == label)
        assert lefts == round(demo.LEFT_SHARE[label] * 10)
    position, _ = demo.plan_start('sweep', np.random.default_rng(0), left=True)
    assert position[1] > 0


def test_approach_swings_about_the_base_first():
    target = demo.rot_z(1.5) @ demo.HOME_POSITION
    twist, done = demo.approach_twist(demo.HOME_POSITION, demo.HOME_ROTATION, target,
                                      demo.rot_z(1.5) @ demo.HOME_ROTATION)
    assert not done and twist[5] > 0 and np.allclose(twist[3:5], 0.0)
    np.testing.assert_allclose(twist[:3], np.cross([0, 0, twist[5]], demo.HOME_POSITION), atol=1e-12)
    _, done = demo.approach_twist(demo.HOME_POSITION, demo.HOME_ROTATION, demo.HOME_POSITION,
                                  demo.HOME_ROTATION)
    assert done


def test_schedule():
    assert demo.schedule(['lift', 'push'], 2, False) == [['lift'], ['push'], ['lift'], ['push']]
    assert demo.schedule(['grasp', 'lift'], 2, True) == [['grasp', 'lift'], ['grasp', 'lift']]
    with pytest.raises(ValueError, match='lift, push, sweep, grasp'):
        demo.schedule(['wave'], 1, False)


@pytest.fixture
def driver():
    client = connect()
    yield SimDriver(MicoSimulation(client, URDF))
    disconnect(client)


@pytest.mark.parametrize('label', demo.PRIMITIVES)
def test_performed_primitives_do_what_they_say(driver, label):
    rng = np.random.default_rng(21)
    position, rotation = driver.pose()
    plan = demo.plan_primitive(label, rng, position, rotation, driver.rate)
    driver.recorder.start()
    demo.perform(plan, driver, on_start=lambda t: driver.recorder.mark(label, t))
    recorded = driver.recorder.finish(label)
    travel = recorded.tool_positions[-1] - recorded.tool_positions[0]
    if label == 'lift':
        assert travel[2] == pytest.approx(plan.parameters['distance'], rel=0.1)
    elif label == 'push':
        heading = plan.parameters['heading']
        along = travel[:2] @ [math.cos(heading), math.sin(heading)]
        assert along == pytest.approx(plan.parameters['distance'], rel=0.15)
    elif label == 'sweep':
        azimuths = np.unwrap(np.arctan2(recorded.tool_positions[:, 1], recorded.tool_positions[:, 0]))
        assert azimuths[-1] - azimuths[0] == pytest.approx(plan.parameters['angle'], rel=0.15)
        turned = kin.rotation_vector(kin.quaternion_to_matrix(recorded.tool_orientations[-1]) @
                                     kin.quaternion_to_matrix(recorded.tool_orientations[0]).T)
        assert turned[2] == pytest.approx(plan.parameters['angle'], rel=0.15)  # the hand turns with the arc
    else:
        fingers = recorded.joint_positions[:, 6]
        assert fingers.min() < 0.05 and fingers[-1] > 0.95
    assert recorded.times[0] == pytest.approx(driver.recorder.segments[0].start_time, abs=0.03)


def test_get_ready_reaches_a_start_pose(driver):
    position, rotation = demo.plan_start('lift', np.random.default_rng(8))
    assert demo.get_ready(driver, position, rotation)
    reached, turned = driver.pose()
    assert np.linalg.norm(reached - position) < 0.01
    assert kin.rotation_angle(turned, rotation) < 0.05


def test_make_demonstrations_records_singles_and_chains(driver):
    plan = [['lift'], ['grasp', 'push']]
    recordings = list(demo.make_demonstrations(driver, driver.recorder, plan, seed=4, log=lambda m: None))
    assert [r.demonstration.label for r in recordings] == ['lift', 'grasp|push']
    assert all(not r.problem and r.attempts == 1 for r in recordings)
    chain = recordings[1]
    assert [s['label'] for s in chain.segments] == ['grasp', 'push']
    assert chain.segments[0]['start'] == 0 and chain.segments[1]['stop'] == len(chain.demonstration)
    assert chain.segments[0]['stop'] == chain.segments[1]['start']


class LaggingDriver(SimDriver):
    """Falls behind the simulation once, in the middle of the first move."""

    lagged = False

    def send_twist(self, twist):
        super().send_twist(twist)
        if self.recorder.recording and not self.lagged and np.linalg.norm(twist[:3]) > 0.05:
            self.lagged = True
            self.wait_until(self.now() + 0.4)  # the simulation runs on without commands


def test_a_demonstration_that_fell_behind_is_made_again():
    client = connect()
    try:
        lagging = LaggingDriver(MicoSimulation(client, URDF))
        messages = []
        recordings = list(demo.make_demonstrations(lagging, lagging.recorder, [['lift']], seed=1,
                                                   log=messages.append))
    finally:
        disconnect(client)
    assert recordings[0].attempts == 2 and not recordings[0].problem
    assert 'late' in messages[0] and 'doing it again' in messages[0]


def _recording(label_travels, samples_per_part=10):
    """A Recording whose parts move the tool straight up by the given distances."""
    from lfd_actions.dataset import Demonstration
    rows, segments, height = [], [], 0.3
    for label, travel in label_travels:
        start = len(rows)
        for i in range(samples_per_part):
            row = np.zeros(32)
            row[0] = 0.025 * len(rows)
            row[25:28] = [0.3, 0.0, height + travel * i / (samples_per_part - 1)]
            row[31] = 1.0
            rows.append(row)
        height += travel
        segments.append({'label': label, 'start': start, 'stop': len(rows)})
    demonstration = Demonstration(np.array(rows), '|'.join(label for label, _ in label_travels))
    return demo.Recording(demonstration, [], segments)


def test_cut_short_names_the_lift_or_push_the_reach_stopped():
    assert demo.cut_short(_recording([('grasp', 0.0), ('lift', 0.2), ('push', 0.12)])) == ''
    message = demo.cut_short(_recording([('push', 0.2), ('lift', 0.03)]))
    assert 'lift travelled 0.030 m' in message and '0.1 m' in message


def test_a_chain_cut_short_is_made_again_from_another_start(driver, monkeypatch):
    monkeypatch.setattr(demo, 'MIN_TRAVEL', {'lift': 5.0})  # no lift goes 5 m: every attempt is cut
    monkeypatch.setattr(demo, 'ATTEMPTS', 2)
    messages = []
    recordings = list(demo.make_demonstrations(driver, driver.recorder, [['grasp', 'lift']], seed=2,
                                               log=messages.append))
    cut = [m for m in messages if 'travelled' in m]
    assert len(cut) == 2 and 'from another start' in cut[0] and 'keeping it anyway' in cut[1]
    assert recordings[0].attempts == 2 and 'lift travelled' in recordings[0].problem
