"""The joints' speeds a plan needs on the kinematic model, and a plan slowed to keep them (no ROS)."""
import numpy as np

from lfd_actions.arm import kinematics as kin
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.perform.library import JOINT_SPEED_SHARE, within_joint_speeds
from lfd_actions.perform.primitive import kinematic_check, kinematic_need, learn, plan_from

FINGERS = np.array([1.0, 1.0])


def test_a_plan_needing_the_joints_near_their_speed_limits_is_slowed_along_the_same_path():
    """The model scales the rates down at a joint's speed limit and lags little (it has no dynamics); the
    arm lags more (a sweep the model followed within 3 mm, its joints at 0.9 of their limit there, was
    tracked 5.6-6.2 mm off on the simulator, 1.8 mm slowed to 0.8; docs/perform.md)."""
    tool = kin.tool_transform(kin.HOME_JOINTS)
    position, rotation = tool[:3, 3], tool[:3, :3]
    push = learn(make_demonstration('push', np.random.default_rng(0)))
    fast = plan_from(push, position, rotation, FINGERS)
    problem, _, need = kinematic_need(fast, kin.HOME_JOINTS)
    assert problem == '' and need > JOINT_SPEED_SHARE, (problem, need)  # the check alone lets it through
    slowed = within_joint_speeds(fast, FINGERS, kin.HOME_JOINTS)
    assert slowed.speed < fast.speed and slowed.duration > fast.duration
    assert kinematic_need(slowed, kin.HOME_JOINTS)[2] <= JOINT_SPEED_SHARE
    assert kinematic_check(slowed, kin.HOME_JOINTS) == ''
    assert 'slowed to' in slowed.notes[-1] and 'speed limits' in slowed.notes[-1]
    # the same path, only slower: the same ends, each point of it near the fast plan's
    np.testing.assert_allclose(slowed.positions[0], fast.positions[0], atol=1e-9)
    np.testing.assert_allclose(slowed.positions[-1], fast.positions[-1], atol=1e-3)
    gaps = np.linalg.norm(slowed.positions[:, None] - fast.positions[None], axis=2).min(axis=1)
    assert gaps.max() < 2e-3
    assert slowed.scale == fast.scale and slowed.primitive is push


def test_a_plan_within_the_joints_speeds_is_left_as_it_is():
    tool = kin.tool_transform(kin.HOME_JOINTS)
    position, rotation = tool[:3, 3], tool[:3, :3]
    push = learn(make_demonstration('push', np.random.default_rng(2)))
    plan = plan_from(push, position, rotation, FINGERS)
    assert kinematic_need(plan, kin.HOME_JOINTS)[2] < JOINT_SPEED_SHARE
    assert within_joint_speeds(plan, FINGERS, kin.HOME_JOINTS) is plan
    assert within_joint_speeds(plan, FINGERS, None) is plan  # no joints known: not checked
