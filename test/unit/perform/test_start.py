"""Where to start a primitive that does not fit from here: the nearest start that fits, or the current one."""
import os

import numpy as np
import pytest

from lfd_actions import rotations as rot
from lfd_actions.arm import kinematics as kin
from lfd_actions.dataset import read_dataset
from lfd_actions.perform import model
from lfd_actions.perform.library import Library, _within_limits, choose, Limits
from lfd_actions.perform.primitive import Refused, Workspace, kinematic_follow, plan_from
from lfd_actions.perform.start import (MARGIN, Candidates, candidate_starts, find_start, home_move, home_shape,
                                       move_plan, shifted, turn_at)

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', '..'))
FINGERS = np.array([1.0, 1.0])
LIMITS = (0.2, 0.6)  # m/s, rad/s
HOME_POSITION, _Q = kin.forward_kinematics(kin.HOME_JOINTS)
HOME_ROTATION = rot.quaternion_to_matrix(_Q)
OUT = np.array([HOME_POSITION[0], HOME_POSITION[1], 0.0]) / np.hypot(HOME_POSITION[0], HOME_POSITION[1])
HIGH = HOME_POSITION + np.array([0.0, 0.0, 0.30]) + 0.05 * OUT  # no lift fits from here: each leaves the reach


@pytest.fixture(scope='module')
def lifts():
    # the simulator's own demonstrations (what perform.launch plays): the real lifts' heights
    demos = read_dataset(os.path.join(ROOT, 'data', 'default_demonstrations.csv')).demonstrations
    return Library([demo for demo in demos if demo.label == 'lift'][:6]).primitives('lift')


@pytest.fixture(scope='module')
def high_joints():
    """The joints with the tool at HIGH (home's orientation), reached on the kinematic model."""
    problem, joints = kinematic_follow(move_plan(HOME_POSITION, HOME_ROTATION, HIGH, HOME_ROTATION, FINGERS, 'x',
                                                 LIMITS), kin.HOME_JOINTS)
    assert problem == ''
    position, _ = kin.forward_kinematics(joints)
    np.testing.assert_allclose(position, HIGH, atol=0.002)
    return joints


def test_from_where_it_fits_it_starts_where_the_hand_is(lifts):
    plan = choose(lifts, HOME_POSITION, HOME_ROTATION, FINGERS, kin.HOME_JOINTS)
    assert plan.reposition is None
    np.testing.assert_allclose(plan.positions[0], HOME_POSITION, atol=1e-9)
    assert not any('repositioned' in note for note in plan.notes)


def test_where_it_does_not_fit_the_hand_first_moves_to_the_nearest_start_that_fits(lifts, high_joints):
    position, rotation = HIGH, HOME_ROTATION
    assert all(Workspace().violation(plan_from(lift, position, rotation, FINGERS).positions) for lift in lifts)
    plan = choose(lifts, position, rotation, FINGERS, high_joints)
    move = plan.reposition
    assert move is not None and plan.scale == 1.0
    assert plan.notes[0].startswith('repositioned first: the hand moved')
    assert 'beyond the reach' in plan.notes[0]
    np.testing.assert_allclose(move.positions[0], position, atol=1e-9)
    np.testing.assert_allclose(move.positions[-1], plan.positions[0], atol=1e-9)
    distance = np.linalg.norm(plan.positions[0] - position)
    assert 0.02 <= distance <= 0.40 + 1e-9
    # the primitive whole from there, as planned from there, inside the workspace with the margin
    start_rotation = rot.quaternion_to_matrix(plan.quaternions[0])
    again = plan_from(plan.primitive, plan.positions[0], start_rotation, FINGERS, 1.0, None, plan.speed)
    np.testing.assert_allclose(plan.positions, again.positions, atol=1e-9)
    np.testing.assert_allclose(plan.quaternions, again.quaternions, atol=1e-9)
    assert Workspace().shrunk(MARGIN).violation(plan.positions) == ''
    # a plain move: straight, the fingers kept, within the speed limits, at rest at both ends, ending
    # with the hand as the primitive begins
    sideways = np.cross(move.positions - position, plan.positions[0] - position)
    assert np.max(np.linalg.norm(sideways, axis=1)) < 1e-9 and np.all(move.fingers == FINGERS)
    np.testing.assert_allclose(np.abs(move.quaternions[-1] @ plan.quaternions[0]), 1.0, atol=1e-9)
    assert move.peak_speeds()[0] <= 0.12 + 1e-9 and move.peak_speeds()[1] <= 0.3 + 1e-9
    assert np.linalg.norm(move.velocities[0]) < 1e-9 and np.linalg.norm(move.velocities[-1]) < 1e-9
    assert np.linalg.norm(move.angular_velocities[-1]) < 1e-9
    assert move.finger_moves == []
    # the joints follow the move from where they are, then the primitive from where the move left them
    problem, reached = kinematic_follow(move, high_joints)
    assert problem == ''
    assert kinematic_follow(plan, reached)[0] == ''


def test_no_start_nearer_than_the_chosen_one_keeps_the_primitive_inside(lifts):
    """Workspace only (no joints): every candidate nearer than the chosen start leaves the workspace."""
    lift = sorted(lifts, key=lambda p: np.linalg.norm(p.start_position - HIGH))[0]
    base = _within_limits(lift, HIGH, HOME_ROTATION, FINGERS, 1.0, 1.0, Limits())
    plan = find_start([lift], HIGH, HOME_ROTATION, FINGERS, None, Workspace(), lambda primitive: base, LIMITS)
    distance = np.linalg.norm(plan.positions[0] - HIGH)
    starts, rotations, costs = candidate_starts(HIGH, HOME_ROTATION, base.positions[-1] - HIGH, 0.40)
    nearer = costs < distance - 1e-9
    assert nearer.sum() >= 10
    turns = turn_at(lift, starts, rotations) - turn_at(lift, HIGH[None], HOME_ROTATION[None])[0]
    for start, rotation, turn in zip(starts[nearer], rotations[nearer], turns[nearer]):
        moved = shifted(base, HIGH, HOME_ROTATION, start, rotation, turn)
        assert Workspace().shrunk(MARGIN).violation(moved.positions)
        if rot.rotation_angle(rotation, HOME_ROTATION) > 0.05:  # planned from there as it would be
            again = plan_from(lift, start, rotation, FINGERS)
            np.testing.assert_allclose(moved.positions, again.positions, atol=1e-9)
            np.testing.assert_allclose(np.abs(np.sum(moved.quaternions * again.quaternions, axis=1)), 1.0, atol=1e-9)


def test_when_no_start_within_reach_fits_it_is_scaled_down_then_refused(lifts, high_joints):
    """The workspace alone here (no joints): the kinematic model's part is the tests' above."""
    with pytest.raises(Refused, match='no start within 0.02 m'):
        find_start(lifts, HIGH, HOME_ROTATION, FINGERS, None, Workspace(),
                   lambda primitive: plan_from(primitive, HIGH, HOME_ROTATION, FINGERS), LIMITS, max_distance=0.02)
    plan = choose(lifts, HIGH, HOME_ROTATION, FINGERS, None, max_reposition=0.02)
    assert plan.reposition is None and 0.5 <= plan.scale < 1.0
    assert any('scaled' in note for note in plan.notes)
    # nothing fits anywhere in a workspace too small for a lift: refused, with both reasons
    with pytest.raises(Refused, match=r'even at 0.5 of its size .*; no start within 0.10 m'):
        choose(lifts, HIGH, HOME_ROTATION, FINGERS, None, Workspace(reach=0.6), max_reposition=0.1)
    with pytest.raises(Refused, match='repositioning is off'):
        find_start(lifts, HIGH, HOME_ROTATION, FINGERS, high_joints, Workspace(), None, LIMITS, max_distance=0.0)


def test_the_kinematic_model_follows_many_candidates_as_it_follows_each(lifts):
    lift = lifts[0]
    base = _within_limits(lift, HOME_POSITION, HOME_ROTATION, FINGERS, 1.0, 1.0, Limits())
    starts, rotations, _ = candidate_starts(HOME_POSITION, HOME_ROTATION, base.positions[-1] - HOME_POSITION, 0.40,
                                            step=0.03)
    starts, rotations = starts[::13], rotations[::13]
    turns = turn_at(lift, starts, rotations) - turn_at(lift, HOME_POSITION[None], HOME_ROTATION[None])[0]
    group = Candidates(base, HOME_POSITION, HOME_ROTATION, starts, rotations, turns, LIMITS)
    rows = np.arange(len(starts))
    failed_at, _, _, _, _ = model.follow(group.reference(rows), np.repeat(kin.HOME_JOINTS[None], len(rows), 0),
                                      group.steps(rows))
    verdicts = []
    for start, rotation, turn in zip(starts, rotations, turns):
        move = move_plan(HOME_POSITION, HOME_ROTATION, start, rotation, FINGERS, 'x', LIMITS)
        problem, reached = kinematic_follow(move, kin.HOME_JOINTS)
        moved = shifted(base, HOME_POSITION, HOME_ROTATION, start, rotation, turn)
        verdicts.append(problem == '' and kinematic_follow(moved, reached)[0] == '')
    assert list(failed_at < 0) == verdicts
    assert 0 < sum(verdicts) < len(verdicts), 'some followed, some not'
    assert any(rot.rotation_angle(rotation, HOME_ROTATION) > 0.05 for rotation in rotations), 'turned ones too'


def test_many_poses_at_once_are_the_poses_one_at_a_time():
    rng = np.random.default_rng(3)
    joints = kin.HOME_JOINTS + rng.normal(0.0, 1.0, (20, 6))
    joints[4, 1] = kin.JOINT_UPPER[1] - 0.001  # one at a limit: resolved alone, the joint locked
    twists = rng.normal(0.0, 0.3, (20, 6))
    twists[4] = kin.jacobian(joints[4])[:, 1] * 0.5
    tools, jacobians = kin.jacobians(joints)
    rates, smallest, peaks = kin.resolve_twists(joints, twists, 0.04)
    vectors = rng.normal(0.0, 1.0, (20, 3))
    rotations = np.array([rot.rotation_matrix(v) for v in vectors])
    np.testing.assert_allclose(rot.rotation_matrices(vectors), rotations, atol=1e-12)
    rotations[0] = rot.rotation_matrix(np.array([np.pi, 0.0, 0.0]))
    for k in range(20):
        np.testing.assert_allclose(tools[k], kin.tool_transform(joints[k]), atol=1e-12)
        np.testing.assert_allclose(jacobians[k], kin.jacobian(joints[k]), atol=1e-12)
        alone, scale = kin.resolve_twist(joints[k], twists[k], 0.04)
        np.testing.assert_allclose(rates[k], alone, atol=1e-9)
        need = 1.0 / scale if scale < 1.0 else np.max(np.abs(alone) / kin.MAX_JOINT_SPEED)
        np.testing.assert_allclose(peaks[k], need, rtol=1e-9)
        np.testing.assert_allclose(smallest[k], kin.manipulability_floor(joints[k]), atol=1e-12)
        np.testing.assert_allclose(rot.rotation_vectors(rotations)[k], rot.rotation_vector(rotations[k]), atol=1e-9)
    assert rates[4][1] <= 0.0


def test_the_way_home_ends_in_home_shape_turned_to_the_hand_within_the_joints_speed():
    joints = kin.HOME_JOINTS + np.radians([30.0, 10.0, -15.0, 40.0, 20.0, -30.0])
    position, _ = kin.forward_kinematics(joints)
    move = home_move(joints, position, FINGERS, 'x', LIMITS)
    target = home_shape(joints, position)
    np.testing.assert_allclose(move.positions[-1], kin.forward_kinematics(target)[0], atol=1e-9)
    np.testing.assert_allclose(move.positions[0], position, atol=1e-9)
    np.testing.assert_allclose(np.arctan2(move.positions[-1][1], move.positions[-1][0]),
                               np.arctan2(position[1], position[0]), atol=1e-9)  # joint 1 turned to the hand
    assert np.max(np.abs(target - joints) - np.pi) < 0, 'each joint the nearest way round'
    assert 1.875 * np.max(np.abs(target - joints) / kin.MAX_JOINT_SPEED) / move.duration <= 0.5 + 1e-9
    assert move.peak_speeds()[0] <= 0.12 + 1e-9 and move.peak_speeds()[1] <= 0.3 + 1e-9
    stepped = np.diff(move.positions, axis=0) / np.diff(move.times)[:, None]
    np.testing.assert_allclose(stepped, (move.velocities[1:] + move.velocities[:-1]) / 2, atol=2e-4)
    assert kinematic_follow(move, joints)[0] == ''


def test_a_path_through_a_singularity_is_refused_before_the_arm_gets_there():
    joints = kin.HOME_JOINTS.copy()
    joints[4] -= np.radians(170.0)  # home's wrist is singular 89 degrees along the way back
    position, _ = kin.forward_kinematics(joints)
    move = home_move(joints, position, FINGERS, 'x', LIMITS)
    problem, _ = kinematic_follow(move, joints)
    assert 'singularity' in problem, problem
    times = np.arange(0.0, move.duration + 0.04, 0.04)
    positions, velocities, rotations, omegas = move.sample(times)

    def reference(step, rows):
        return (positions[step][None], velocities[step][None], rotations[step][None], omegas[step][None],
                np.ones(1, bool))

    with_floor = model.follow(reference, joints[None], len(times))
    without = model.follow(reference, joints[None], len(times), floor=0.0)
    assert with_floor[3][0] and not without[3][0]
    assert without[0][0] == -1 and without[1][0] < model.TOLERANCE, 'without the floor the model lets it through'
    assert with_floor[0][0] > 0, 'refused as it nears the singularity'
    assert with_floor[1][0] < 0.002
