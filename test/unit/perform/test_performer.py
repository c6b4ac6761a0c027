"""Requests performed on the simulated arm in-process: one that does not fit from here is performed after a
repositioning, kept apart from the primitive; a stop during the move stops the arm at once."""
import os

import numpy as np
import pytest

from lfd_actions.arm import demonstrator
from lfd_actions import rotations as rot
from lfd_actions.arm import kinematics as kin
from lfd_actions.arm.scene import connect, disconnect
from lfd_actions.dataset import TOOL_POSITION, read_dataset
from lfd_actions.perform import library as library_module
from lfd_actions.perform.library import Library
from lfd_actions.perform.performer import Performer, Request, joined, stretches
from lfd_actions.perform.primitive import Refused, Workspace, plan_from
from lfd_actions.perform.tracking import Tracking
from lfd_actions.perform.simulated import DemonstratorView
from watched_arm import watched_arm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', '..'))
HOME_POSITION, _Q = kin.forward_kinematics(kin.HOME_JOINTS)
HOME_ROTATION = rot.quaternion_to_matrix(_Q)
OUT = np.array([HOME_POSITION[0], HOME_POSITION[1], 0.0]) / np.hypot(HOME_POSITION[0], HOME_POSITION[1])
HIGH = HOME_POSITION + np.array([0.0, 0.0, 0.30]) + 0.05 * OUT  # no lift fits from here: each leaves the reach


@pytest.fixture()
def arm():
    client = connect()
    arm = watched_arm(client)
    assert demonstrator.approach(DemonstratorView(arm), HIGH, HOME_ROTATION)
    arm.sent.clear()
    yield arm
    disconnect(client)


@pytest.fixture(scope='module')
def library():
    demos = read_dataset(os.path.join(ROOT, 'data', 'default_demonstrations.csv')).demonstrations
    return Library([demo for demo in demos if demo.label in ('lift', 'grasp')][:12], 'the default dataset')


def test_a_lift_that_does_not_fit_is_performed_after_a_repositioning_kept_apart(arm, library):
    _, position, rotation = arm.pose()
    assert all(Workspace().violation(plan_from(lift, position, rotation, arm.fingers()).positions)
               for lift in library.primitives('lift')), 'no lift fits from here'
    arm.recorder.start()
    seen, starts = [], []
    outcome = Performer(library).perform(
        arm, [Request('lift')], feedback=lambda index, progress, error, moving: seen.append((arm.now(), moving)),
        on_start=lambda index, label, time: starts.append(time))[0]
    arm.wait_until(arm.now() + 0.1)
    recording = arm.recorder.finish('lift')
    assert outcome.success, outcome.message
    assert outcome.message.startswith('performed; repositioned first: the hand moved')
    moved = outcome.reposition
    assert moved is not None and not moved.stopped and moved.max < 0.005
    assert 0.02 <= outcome.reposition_distance <= 0.40
    # the move comes first and is reported as such; the primitive starts when it has ended
    assert seen[0][1] and not seen[-1][1]
    assert max(t for t, moving in seen if moving) <= moved.end <= starts[0] <= outcome.start
    # the primitive's own samples begin where the move left the hand, its plan from there
    times = recording.times
    part = recording.samples[np.searchsorted(times, outcome.start):np.searchsorted(times, outcome.end, 'right')]
    first = part[0, TOOL_POSITION]
    assert np.linalg.norm(first - outcome.plan.positions[0]) < 0.005
    assert np.linalg.norm(first - position) > 0.015
    assert outcome.plan.reposition is None  # planned again from where the move ended
    assert outcome.tracking_error_max < 0.005
    assert part[-1, TOOL_POSITION][2] - first[2] > 0.1, 'a lift rises'
    speeds = [np.linalg.norm(twist[:3]) for _, twist in arm.sent]
    assert max(speeds) <= 0.2 + 1e-9


def test_a_stop_during_the_repositioning_stops_the_arm_at_once(arm, library):
    moving_ticks, starts = [], []

    def stop_during_the_move():
        return 'cancelled' if len(moving_ticks) > 20 else ''

    outcomes = Performer(library).perform(
        arm, [Request('lift'), Request('grasp')], should_stop=stop_during_the_move,
        feedback=lambda index, progress, error, moving: moving_ticks.append(progress) if moving else None,
        on_start=lambda index, label, time: starts.append(label))
    assert outcomes[0].message == 'stopped while repositioning: cancelled'
    assert not outcomes[0].success and outcomes[0].reposition.stopped == 'cancelled'
    assert outcomes[1].message == 'not performed: cancelled'
    assert starts == [], 'no primitive began'
    assert 0 < moving_ticks[-1] < 1, 'stopped part way'
    moment = arm.sent[-1][0]
    assert np.all(arm.sent[-1][1] == 0.0) and all(t <= moment for t, _ in arm.sent)
    arm.wait_until(arm.now() + 0.3)
    settled = arm.pose()[1].copy()
    arm.wait_until(arm.now() + 0.5)
    assert np.linalg.norm(arm.pose()[1] - settled) < 0.002


def test_parts_are_segmented_in_runs_unbroken_by_a_repositioning():
    assert stretches([]) == []
    assert stretches([False, False]) == [[0, 1]]
    assert stretches([False, True, False]) == [[0], [1, 2]]
    assert stretches([True, True]) == [[0], [1]]


class _Still:
    """An arm at rest (what ``Performer._again`` reads of it: the pose, fingers and joints)."""

    def __init__(self, joints):
        tool = kin.tool_transform(joints)
        self._pose, self._joints = (0.0, tool[:3, 3].copy(), tool[:3, :3].copy()), np.asarray(joints, float)

    def pose(self):
        return self._pose

    def fingers(self):
        return np.array([1.0, 1.0])

    def joints(self):
        return self._joints


def test_a_primitive_that_no_longer_fits_where_the_move_ended_may_move_once_more(library, monkeypatch):
    """The arm ends a move within the tracking's 2 mm of its end, and a start found just within the model's
    4 mm may then be just outside: chosen afresh from there, with one more move (not refused)."""
    arm = _Still(kin.HOME_JOINTS)
    _, here, rotation = arm.pose()

    def check(plan, joints):  # as if from exactly where the move ended the joints could follow nothing
        return 'the arm cannot follow it' if np.linalg.norm(plan.positions[0] - here) < 0.005 else ''
    monkeypatch.setattr(library_module, 'kinematic_check', check)
    lifts = library.primitives('lift')
    moved_there = plan_from(lifts[0], here, rotation, arm.fingers())
    moved_there.notes = ['repositioned first: the hand moved 3 cm to a start from which it fits']
    performer = Performer(library)
    again = performer._again(arm, moved_there, lifts, 1.0, True)
    assert again.reposition is not None, 'a second move'
    assert np.linalg.norm(again.reposition.positions[-1] - here) >= 0.015
    assert np.linalg.norm(again.positions[0] - again.reposition.positions[-1]) < 1e-6
    assert again.notes[0].startswith('repositioned first: the hand moved 3 cm') and 'chosen again' in again.notes[0]
    with pytest.raises(Refused):
        performer._again(arm, moved_there, lifts, 1.0, False)


def test_two_moves_are_one_repositioning():
    first = Tracking(1.0, 2.0, [0.0, 0.5], [0.001, 0.002], [0.0, 0.0])
    second = Tracking(2.5, 3.0, [0.0], [0.003], [0.1])
    both = joined(first, second)
    assert (both.start, both.end, both.times, both.max) == (1.0, 3.0, [0.0, 0.5, 1.5], 0.003)
    assert both.errors == [0.001, 0.002, 0.003]
    assert both.angle_errors == [0.0, 0.0, 0.1] and both.stopped == ''
