"""The scripted demonstrator: what its plans do to the simulated arm."""
import math
import os

import numpy as np
import pytest

from lfd_actions import rotations
from lfd_actions.arm import demonstrator as demo
from lfd_actions.arm import plans as planning
from lfd_actions.arm.scene import connect, disconnect
from lfd_actions.arm.simulation import MicoSimulation

from sim_driver import SimDriver

URDF = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'urdf', 'mico.urdf')


def test_approach_swings_about_the_base_first():
    target = rotations.rot_z(1.5) @ planning.HOME_POSITION
    twist, done = demo.approach_twist(planning.HOME_POSITION, planning.HOME_ROTATION, target,
                                      rotations.rot_z(1.5) @ planning.HOME_ROTATION)
    assert not done and twist[5] > 0 and np.allclose(twist[3:5], 0.0)
    np.testing.assert_allclose(twist[:3], np.cross([0, 0, twist[5]], planning.HOME_POSITION), atol=1e-12)
    _, done = demo.approach_twist(planning.HOME_POSITION, planning.HOME_ROTATION, planning.HOME_POSITION,
                                  planning.HOME_ROTATION)
    assert done


@pytest.fixture
def driver():
    client = connect()
    yield SimDriver(MicoSimulation(client, URDF))
    disconnect(client)


@pytest.mark.parametrize('label', planning.PRIMITIVES)
def test_performed_primitives_do_what_they_say(driver, label):
    rng = np.random.default_rng(21)
    position, rotation = driver.pose()
    plan = planning.plan_primitive(label, rng, position, rotation, driver.rate)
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
        turned = rotations.rotation_vector(rotations.quaternion_to_matrix(recorded.tool_orientations[-1]) @
                                     rotations.quaternion_to_matrix(recorded.tool_orientations[0]).T)
        assert turned[2] == pytest.approx(plan.parameters['angle'], rel=0.15)  # the hand turns with the arc
    else:
        fingers = recorded.joint_positions[:, 6]
        assert fingers.min() < 0.05 and fingers[-1] > 0.95
    assert recorded.times[0] == pytest.approx(driver.recorder.segments[0].start_time, abs=0.03)


def test_get_ready_reaches_a_start_pose(driver):
    position, rotation = planning.plan_start('lift', np.random.default_rng(8))
    assert demo.get_ready(driver, position, rotation)
    reached, turned = driver.pose()
    assert np.linalg.norm(reached - position) < 0.01
    assert rotations.rotation_angle(turned, rotation) < 0.05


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


def _lift_made_by(driver_class):
    """One lift demonstrated through ``driver_class`` on an in-process simulation: the driver, the
    recordings and what was logged."""
    client = connect()
    try:
        driver = driver_class(MicoSimulation(client, URDF))
        messages = []
        recordings = list(demo.make_demonstrations(driver, driver.recorder, [['lift']], seed=1,
                                                   log=messages.append))
    finally:
        disconnect(client)
    return driver, recordings, messages


def test_a_demonstration_that_fell_behind_is_made_again():
    _, recordings, messages = _lift_made_by(LaggingDriver)
    assert recordings[0].attempts == 2 and not recordings[0].problem
    assert 'late' in messages[0] and 'doing it again' in messages[0]
    assert 'a lower real_time_factor avoids this' in messages[0]  # it cannot slow this simulation


class SlowingDriver(LaggingDriver):
    """Lags once, and is asked to run slower (as the ROS driver halves mico_sim's pace)."""

    asked = 0

    def slow_down(self):
        self.asked += 1
        return 'the simulator asked to run at 2x real time, not 4x'


def test_the_simulation_is_asked_to_run_slower_before_a_demonstration_is_made_again():
    slowing, recordings, messages = _lift_made_by(SlowingDriver)
    assert recordings[0].attempts == 2 and not recordings[0].problem
    assert slowing.asked == 1
    assert messages[0].endswith('doing it again, the simulator asked to run at 2x real time, not 4x')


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
    monkeypatch.setattr(planning, 'MIN_TRAVEL', {'lift': 5.0})  # no lift goes 5 m: every attempt is cut
    monkeypatch.setattr(demo, 'ATTEMPTS', 2)
    messages = []
    recordings = list(demo.make_demonstrations(driver, driver.recorder, [['grasp', 'lift']], seed=2,
                                               log=messages.append))
    cut = [m for m in messages if 'travelled' in m]
    assert len(cut) == 2 and 'from another start' in cut[0] and 'keeping it anyway' in cut[1]
    assert recordings[0].attempts == 2 and 'lift travelled' in recordings[0].problem
