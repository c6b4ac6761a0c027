"""Choosing what to perform: known labels, the nearest demonstration that fits, scaled or refused."""
import numpy as np
import pytest

from lfd_actions import rotations
from lfd_actions.arm import kinematics as kin
from lfd_actions.arm.plans import HOME_ROTATION
from lfd_actions.classify.synthetic import make_dataset
from lfd_actions.dataset import Demonstration
from lfd_actions.perform.library import Library, Limits, choose
from lfd_actions.perform.primitive import Refused, Workspace

FINGERS = np.array([1.0, 1.0])


@pytest.fixture(scope='module')
def library():
    return Library(make_dataset(3, seed=4), 'synthetic')


def test_unknown_label_names_the_known_ones(library):
    with pytest.raises(Refused, match="no stored demonstrations of 'juggle' in synthetic .labels: grasp, lift"):
        library.primitives('juggle')


def test_a_label_whose_demonstrations_are_all_broken_is_refused():
    broken = Demonstration(np.full((10, 32), np.nan), 'wave', 'x:1')
    with pytest.raises(Refused, match="none of the 1 stored demonstrations of 'wave'"):
        Library([broken]).primitives('wave')


def test_group_recordings_are_not_primitives():
    group = make_dataset(1, seed=1)[0]
    group.label = 'lift|push'
    assert Library([group]).labels == []


def test_the_nearest_fitting_demonstration_is_performed_whole(library):
    position = np.array([0.3, -0.2, 0.25])
    plan = choose(library.primitives('lift'), position, HOME_ROTATION, FINGERS, None)
    assert plan.scale == 1.0
    assert plan.positions[-1][2] > position[2] + 0.1


def test_near_the_top_of_the_reach_a_lift_is_scaled_down_then_refused_when_it_may_not_move_first(library):
    workspace = Workspace(reach=0.62)
    lifts = library.primitives('lift')
    low = min(lift.displacement[2] for lift in lifts)
    top = 0.2755 + 0.62
    position = np.array([0.0, -0.3, 0.0])
    position[2] = 0.2755 + np.sqrt(0.62 ** 2 - 0.3 ** 2) - 0.7 * low
    plan = choose(lifts, position, HOME_ROTATION, FINGERS, None, workspace, max_reposition=0.0)
    assert 0.5 <= plan.scale < 1.0
    assert any('scaled' in note for note in plan.notes)
    assert plan.positions[:, 2].max() < top
    position[2] = 0.2755 + np.sqrt(0.62 ** 2 - 0.3 ** 2) - 0.2 * low
    with pytest.raises(Refused, match='beyond the reach of 0.62 m even at 0.5'):
        choose(lifts, position, HOME_ROTATION, FINGERS, None, workspace, max_reposition=0.0)
    moved = choose(lifts, position, HOME_ROTATION, FINGERS, None, workspace)  # the first choice: move, then whole
    assert moved.scale == 1.0 and moved.reposition is not None and moved.positions[0][2] < position[2]


def test_a_goal_pose_out_of_reach_is_refused(library):
    goal = (np.array([1.5, 0.0, 0.3]), rotations.matrix_to_quaternion(HOME_ROTATION))
    with pytest.raises(Refused, match='goal pose out of reach'):
        choose(library.primitives('push'), np.array([0.3, -0.2, 0.3]), HOME_ROTATION, FINGERS, None, goal=goal)


def test_a_goal_pose_in_reach_is_where_the_plan_ends(library):
    start = np.array([0.3, -0.2, 0.3])
    goal = (start + np.array([0.1, 0.05, 0.0]), rotations.matrix_to_quaternion(HOME_ROTATION))
    plan = choose(library.primitives('push'), start, HOME_ROTATION, FINGERS, None, goal=goal)
    np.testing.assert_allclose(plan.positions[-1], goal[0], atol=0.003)


def test_plans_are_slowed_to_the_speed_limit(library):
    plan = choose(library.primitives('sweep'), np.array([0.35, -0.25, 0.3]), HOME_ROTATION, FINGERS, None,
                  speed=3.0, limits=Limits(linear=0.1, angular=0.6))
    assert plan.peak_speeds()[0] <= 0.1
    assert plan.speed < 3.0 and any('slowed' in note for note in plan.notes)


def test_all_averages_the_label(library):
    plan = choose(library.primitives('lift'), np.array([0.3, -0.2, 0.25]), HOME_ROTATION, FINGERS, None,
                  mode='all')
    assert plan.source == 'the mean of 3 demonstrations'
    assert plan.positions[-1][2] > 0.35


def test_when_the_joints_cannot_follow_a_plan_the_next_nearest_is_tried_at_the_same_scale(monkeypatch):
    from lfd_actions.perform import library as library_module
    workspace = Workspace(reach=0.62)
    demos = [demo for demo in make_dataset(3, seed=4) if demo.label == 'lift']
    twins = [Demonstration(demo.samples.copy(), 'lift', 'twin') for demo in demos]  # each lift twice
    for number, demo in enumerate(demos):
        demo.source = f'synthetic:{number}'
    lifts = Library(demos + twins).primitives('lift')
    position = np.array([0.0, -0.3, 0.0])
    position[2] = 0.2755 + np.sqrt(0.62 ** 2 - 0.3 ** 2) - 0.7 * min(lift.displacement[2] for lift in lifts)
    tried = []

    def check(plan, joints):  # the first plan tried is one the joints cannot follow
        tried.append((plan.source, plan.scale))
        return 'the arm cannot follow it' if len(tried) == 1 else ''

    monkeypatch.setattr(library_module, 'kinematic_check', check)
    plan = choose(lifts, position, HOME_ROTATION, FINGERS, kin.HOME_JOINTS, workspace, max_reposition=0.0)
    assert 0.5 <= tried[0][1] < 1.0, 'only scaled lifts fit up here'
    assert len(tried) == 2 and tried[1][1] == tried[0][1] and tried[1][0] != tried[0][0]
    assert (plan.source, plan.scale) == tried[1]
    monkeypatch.setattr(library_module, 'kinematic_check', lambda plan, joints: 'the arm cannot follow it')
    with pytest.raises(Refused, match='the arm cannot follow it'):
        choose(lifts, position, HOME_ROTATION, FINGERS, kin.HOME_JOINTS, workspace, max_reposition=0.0)
