"""A primitive performed on the simulated arm in-process: tracked closely, stopped at once when asked."""
import os

import numpy as np
import pytest

from lfd_actions.arm.scene import connect, disconnect
from lfd_actions.dataset import read_dataset
from lfd_actions.perform.library import Library
from lfd_actions.perform.performer import Performer, Request
from lfd_actions.perform.primitive import Plan
from lfd_actions.perform.tracking import FINGER_TIMEOUT, Arm, track
from watched_arm import watched_arm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', '..'))


@pytest.fixture()
def arm():
    client = connect()
    yield watched_arm(client)
    disconnect(client)


@pytest.fixture(scope='module')
def library():
    # The simulator's own demonstrations: the synthetic ones are not poses a MICO can follow.
    demos = read_dataset(os.path.join(ROOT, 'data', 'default_demonstrations.csv')).demonstrations
    return Library(demos[:16], 'the default dataset')


def test_a_lift_is_performed_and_tracked(arm, library):
    arm.recorder.start()
    before = arm.pose()[1].copy()
    outcome = Performer(library).perform(arm, [Request('lift')])[0]
    assert outcome.success, outcome.message
    assert outcome.tracking_error_max < 0.02
    assert np.median(outcome.tracking.errors) < 0.005
    assert arm.pose()[1][2] - before[2] > 0.1
    assert np.all(arm.sent[-1][1] == 0.0)  # it lets go with a zero
    speeds = [np.linalg.norm(twist[:3]) for _, twist in arm.sent]
    assert max(speeds) <= 0.2 + 1e-9


def test_a_stop_sends_one_zero_and_the_rest_is_not_performed(arm, library):
    calls = {'n': 0}

    def stop_after_a_second():
        calls['n'] += 1
        return 'cancelled' if arm.now() > 1.5 else ''

    outcomes = Performer(library).perform(arm, [Request('sweep'), Request('lift')],
                                          should_stop=stop_after_a_second)
    assert outcomes[0].message == 'stopped: cancelled'
    assert outcomes[1].message == 'not performed: cancelled'
    moment = arm.sent[-1][0]
    assert np.all(arm.sent[-1][1] == 0.0)
    assert all(t <= moment for t, _ in arm.sent)
    position = arm.pose()[1].copy()
    arm.wait_until(arm.now() + 0.3)
    settled = arm.pose()[1].copy()
    arm.wait_until(arm.now() + 0.5)
    assert np.linalg.norm(arm.pose()[1] - settled) < 0.002
    assert np.linalg.norm(settled - position) < 0.02


class Squeezing(Arm):
    """No physics: the tool stays put; the fingers close to 0.7 rad on an object, then jitter against it,
    and their action never ends (as a fingers action that does not call the jitter a stall)."""

    rate = 40.0

    def __init__(self):
        self.time, self.goal, self.angle = 0.0, None, 0.0

    def now(self):
        return self.time

    def pose(self):
        return self.time, np.array([0.3, 0.0, 0.3]), np.eye(3)

    def fingers(self):
        jitter = 0.01 * np.sin(40.0 * self.time)
        return np.array([self.angle + jitter, self.angle - jitter])

    def send_twist(self, twist):
        pass

    def send_fingers(self, angles):
        self.goal = np.asarray(angles, dtype=float)

    def fingers_busy(self):
        return True

    def wait_until(self, time):
        self.time = max(self.time, time)
        if self.goal is not None:
            self.angle = min(0.7, self.angle + 0.05)


def test_fingers_squeezing_an_object_end_the_primitive_without_failing():
    n = 21
    times = np.arange(n) * 0.01
    still = np.zeros((n, 3))
    plan = Plan('grasp', 'test', times, np.tile([0.3, 0.0, 0.3], (n, 1)), still,
                np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), still, np.zeros((n, 2)), [(0.0, np.array([1.0, 1.0]))])
    arm = Squeezing()
    tracking = track(plan, arm)
    assert tracking.stopped == ''
    assert arm.goal is not None and arm.angle == pytest.approx(0.7)
    assert tracking.end < FINGER_TIMEOUT  # it did not wait out the fingers' timeout


def test_a_primitive_without_finger_moves_does_not_wait_for_fingers_still_squeezing():
    """After a grasp, the fingers' action may still be squeezing the object: a lift is not held up."""
    n = 21
    times = np.arange(n) * 0.01
    still = np.zeros((n, 3))

    def plan(label, moves):
        return Plan(label, 'test', times, np.tile([0.3, 0.0, 0.3], (n, 1)), still,
                    np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), still, np.zeros((n, 2)), moves)

    arm = Squeezing()
    assert track(plan('grasp', [(0.0, np.array([1.0, 1.0]))]), arm).stopped == ''
    assert arm.fingers_busy()        # the action squeezes on
    lift = track(plan('lift', []), arm)
    assert lift.stopped == ''
    assert lift.end - lift.start < 1.0   # the plan's 0.2 s and a settle, not the fingers' 6 s
