"""The simulated arm: velocity control, limits, timeout, homing, fingers, determinism.

Each test runs a PyBullet DIRECT client for a few simulated seconds (well
under a second of CPU).
"""
import math
import os

import numpy as np
import pytest

from lfd_actions import rotations
from lfd_actions.arm import kinematics as kin
from lfd_actions.arm.scene import Scene, connect, disconnect
from lfd_actions.arm.simulation import CommandRejected, MicoSimulation

URDF = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'urdf', 'mico.urdf')


@pytest.fixture
def client():
    client = connect()
    yield client
    disconnect(client)


def make(client, **options):
    return MicoSimulation(client, URDF, **options)


def drive(sim, linear, seconds, angular=(0.0, 0.0, 0.0), every=0.025):
    """Send the twist at 40 Hz for ``seconds``, as the lab's joystick did."""
    steps = max(1, int(round(every / sim.time_step)))
    for _ in range(int(round(seconds / every))):
        sim.command_twist(linear, angular)
        sim.step(steps)
    return sim.state


def test_the_arm_holds_still_without_commands(client):
    sim = make(client)
    start = sim.state.tool_position.copy()
    sim.run(1.0)
    assert np.linalg.norm(sim.state.tool_position - start) < 5e-4


@pytest.mark.parametrize('direction', [(1, 0, 0), (0, -1, 0), (0, 0, 1)])
def test_a_constant_twist_moves_the_tool_at_that_velocity(client, direction):
    sim = make(client)
    velocity = 0.06 * np.array(direction, dtype=float)
    drive(sim, velocity, 0.5)
    before, t0 = sim.state.tool_position.copy(), sim.time
    after = drive(sim, velocity, 1.5)
    measured = (after.tool_position - before) / (sim.time - t0)
    np.testing.assert_allclose(measured, velocity, atol=0.003)
    rotation = rotations.rotation_angle(rotations.quaternion_to_matrix(after.tool_orientation),
                                  kin.tool_transform(kin.HOME_JOINTS)[:3, :3])
    assert rotation < 0.01  # a linear twist keeps the orientation


def test_an_angular_twist_turns_the_tool_about_that_axis(client):
    sim = make(client)
    start = rotations.quaternion_to_matrix(sim.state.tool_orientation)
    position = sim.state.tool_position.copy()
    after = drive(sim, (0.0, 0.0, 0.0), 1.0, angular=(0.0, 0.0, 0.3))
    turned = rotations.rotation_vector(rotations.quaternion_to_matrix(after.tool_orientation) @ start.T)
    np.testing.assert_allclose(turned, [0.0, 0.0, 0.3 * 1.0], atol=0.03)
    assert np.linalg.norm(after.tool_position - position) < 0.005


def test_it_stops_a_quarter_second_after_the_last_command(client):
    sim = make(client)
    drive(sim, (0.06, 0.0, 0.0), 1.0)
    last_command = sim.time - 0.025  # drive() steps 25 ms after each command
    track = []
    while sim.time < last_command + 0.6:
        sim.step()
        track.append((sim.time - last_command, sim.state.tool_position[0]))
    times, xs = np.array(track).T
    speeds = np.diff(xs) / np.diff(times)
    assert np.all(speeds[times[1:] < 0.245] > 0.055)  # still going until the timeout
    settled = times[1:] > 0.3
    assert np.all(np.abs(speeds[settled]) < 0.005)  # and stopped by 0.3 s
    assert abs(xs[-1] - xs[np.argmax(times > 0.3)]) < 0.001


def test_a_zero_twist_stops_at_once(client):
    sim = make(client)
    drive(sim, (0.0, 0.1, 0.0), 1.0)
    sim.command_twist((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    sim.run(0.05)
    y = sim.state.tool_position[1]
    sim.run(0.5)
    assert abs(sim.state.tool_position[1] - y) < 0.001


def test_a_zero_twist_at_full_speed_brakes_forward_and_stays(client):
    # The teleop's full stick (0.6 m/s, capped at 0.2 m/s) then the zero of a release: the
    # arm brakes along its line and stays where it came to rest, never pulled back.
    sim = make(client)
    drive(sim, (0.6, 0.0, 0.0), 1.5)
    assert sim.state.joint_velocities[:6].any()
    sim.command_twist((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    xs = []
    for _ in range(int(round(0.6 / sim.time_step))):
        xs.append(sim.step().tool_position[0])
    xs = np.array(xs)
    assert np.all(np.diff(xs) > -1e-5)              # no step backwards
    assert xs[-1] - xs[int(round(0.1 / sim.time_step))] < 0.0005  # at rest after 0.1 s of braking


@pytest.mark.parametrize('linear, angular, reason', [
    ((math.nan, 0.0, 0.0), (0.0, 0.0, 0.0), 'NaN'),
    ((0.0, 0.0, 0.0), (0.0, math.inf, 0.0), 'NaN or infinity'),
    ((50.0, 0.0, 0.0), (0.0, 0.0, 0.0), 'beyond'),
    ((0.0, 0.0, 0.0), (0.0, 0.0, 1e4), 'beyond'),
])
def test_nonsense_velocities_are_refused_and_the_arm_holds(client, linear, angular, reason):
    sim = make(client)
    drive(sim, (0.1, 0.0, 0.0), 0.3)
    with pytest.raises(CommandRejected, match=reason):
        sim.command_twist(linear, angular)
    sim.run(0.2)  # braking
    position = sim.state.tool_position.copy()
    sim.run(0.5)
    assert np.linalg.norm(sim.state.tool_position - position) < 0.002


def test_fast_commands_are_scaled_to_the_arms_limit(client):
    sim = make(client, max_linear_speed=0.05)
    drive(sim, (0.0, 0.0, 0.6), 0.5)  # the lab's joystick at full deflection
    before, t0 = sim.state.tool_position.copy(), sim.time
    after = drive(sim, (0.0, 0.0, 0.6), 0.5)
    velocity = (after.tool_position - before) / (sim.time - t0)
    np.testing.assert_allclose(velocity, [0.0, 0.0, 0.05], atol=0.0025)


def test_joint_speed_limits_hold(client):
    sim = make(client)
    for _ in range(80):
        sim.command_twist((0.0, 0.0, 0.0), (0.0, 0.0, 0.9))  # turning the hand fast
        sim.step(5)
        assert np.all(np.abs(sim.state.joint_velocities[:6]) <= kin.MAX_JOINT_SPEED * 1.05)


def test_the_shoulder_stops_at_its_limit(client):
    sim = make(client)
    for _ in range(400):  # straight up, far beyond the reach
        sim.command_twist((0.0, 0.0, 0.2), (0.0, 0.0, 0.0))
        sim.step(5)
        positions = sim.state.joint_positions[:6]
        assert np.all(positions[1:3] <= kin.JOINT_UPPER[1:3] + 0.01)
        assert np.all(positions[1:3] >= kin.JOINT_LOWER[1:3] - 0.01)
        assert np.all(np.isfinite(positions))


def test_homing_moves_every_joint_together_at_home_speed(client):
    start = kin.HOME_JOINTS + np.array([0.4, 0.2, -0.3, 0.5, 0.1, -0.6])
    sim = make(client, initial_joints=start, home_speed=math.radians(20))
    sim.request_home()
    sim.step()
    t0 = sim.time
    while sim.homing:
        sim.step()
        assert np.all(np.abs(sim.state.joint_velocities[:6]) <= math.radians(20) * 1.1)
        assert sim.time - t0 < 10
    expected = 0.6 / math.radians(20)  # the farthest joint sets the pace
    assert sim.time - t0 == pytest.approx(expected, abs=0.05)
    sim.run(0.5)
    np.testing.assert_allclose(sim.state.joint_positions[:6], kin.HOME_JOINTS, atol=0.003)
    sim.run(1.5)  # then the fingers open, as the driver re-initialises them
    np.testing.assert_allclose(sim.state.finger_angles, sim.home_fingers, atol=0.01)


def test_fingers_move_at_finger_speed_and_clamp(client):
    sim = make(client, initial_fingers=0.0, finger_speed=0.85)
    goal = sim.command_fingers([1.0, 5.0])
    np.testing.assert_allclose(goal, [1.0, kin.FINGER_UPPER])
    sim.run(0.5)
    assert sim.state.finger_angles[0] == pytest.approx(0.85 * 0.5, abs=0.03)
    sim.run(2.0)
    np.testing.assert_allclose(sim.state.finger_angles, [1.0, kin.FINGER_UPPER], atol=0.01)
    with pytest.raises(CommandRejected, match='NaN'):
        sim.command_fingers([math.nan, 0.0])


def run_scripted(client, seed, jitter):
    sim = make(client, seed=seed, scene=Scene(object_jitter=jitter), joint_noise=1e-4)
    drive(sim, (0.05, 0.05, -0.05), 0.5)
    drive(sim, (0.0, -0.05, 0.0), 0.5, angular=(0.1, 0.0, 0.0))
    return sim.state.joint_positions.copy(), sim.object_pose('block_1')[0]


def test_same_seed_same_run(client):
    first = run_scripted(client, 5, 0.01)
    again = run_scripted(client, 5, 0.01)
    other = run_scripted(client, 6, 0.01)
    np.testing.assert_array_equal(first[0], again[0])
    np.testing.assert_array_equal(first[1], again[1])
    assert not np.array_equal(first[1], other[1])


def test_reset_puts_everything_back(client):
    sim = make(client)
    start = sim.state.joint_positions.copy()
    drive(sim, (0.1, 0.0, 0.0), 0.5)
    sim.request_reset()
    sim.step()
    np.testing.assert_allclose(sim.state.joint_positions, start, atol=1e-3)
    assert sim.time < 0.01


def test_the_tool_pose_is_the_urdf_tool_frame(client):
    sim = make(client)
    drive(sim, (0.05, 0.0, 0.05), 0.5)
    position, quaternion = sim.urdf_tool_pose()
    np.testing.assert_allclose(position, sim.state.tool_position, atol=1e-6)
    assert rotations.rotation_angle(rotations.quaternion_to_matrix(quaternion),
                              rotations.quaternion_to_matrix(sim.state.tool_orientation)) < 1e-5


def test_the_scene_holds_table_blocks_and_bowl(client):
    sim = make(client, scene=Scene(blocks=((0.4, 0.1),), bowl=(0.5, -0.2), table_height=-0.05))
    sim.run(0.5)
    block, _ = sim.object_pose('block_1')
    np.testing.assert_allclose(block, [0.4, 0.1, -0.05 + 0.025], atol=0.002)  # resting on the table
    bowl, _ = sim.object_pose('bowl')
    np.testing.assert_allclose(bowl[:2], [0.5, -0.2], atol=0.002)
    assert 'table' in sim.objects


def test_an_object_put_in_the_air_falls_though_it_slept(client):
    # Objects at rest sleep (Bullet: after 2 s below its motion threshold);
    # putting one somewhere wakes it, so that it does not stay in the air.
    sim = make(client)
    sim.run(3.0)
    position, _ = sim.object_pose('block_1')
    sim.place_object('block_1', (position[0], position[1], 0.3))
    sim.run(1.0)
    np.testing.assert_allclose(sim.object_pose('block_1')[0], position, atol=0.003)


@pytest.mark.parametrize('options, match', [
    ({'scene': None, 'blocks': ((0.1,),)}, 'block 0'),
    ({'scene': None, 'bowl': (0.1, 0.2, 0.3)}, 'bowl'),
    ({'scene': None, 'blocks': (('a', 0.2),)}, 'block 0'),
    ({'scene': None, 'bowl': (None, 0.2)}, 'bowl'),
])
def test_bad_scenes_are_refused(options, match):
    options.pop('scene')
    with pytest.raises(ValueError, match=match):
        Scene(**options)


def test_bad_initial_joints_are_refused(client):
    with pytest.raises(ValueError, match='initial_joints'):
        make(client, initial_joints=[0.0] * 5)


def test_down_from_home_the_hand_stops_on_its_line_at_the_elbows_limit(client):
    """Joint 3 reaches its limit after about 9 cm down from home; the hand stops there,
    on its line, through the 0.25 s the driver carries on after the last command."""
    sim = make(client)
    start = sim.state.tool_position.copy()
    drive(sim, (0.0, 0.0, -0.1), 1.0)
    at_last_command = sim.state.tool_position.copy()
    sim.run(0.3)
    end = sim.state.tool_position

    def sideways(p):
        return np.linalg.norm((p - start)[:2])

    assert sideways(at_last_command) < 0.001
    assert sideways(end) < 0.001, f'{1000 * sideways(end):.1f} mm sideways after the last command'
    assert start[2] - end[2] > 0.08


def test_along_minus_x_from_home_the_hand_keeps_up_with_the_other_directions(client):
    """Holding the orientation along x from home needs joints 1 and 5 at 53 and 62 deg/s
    per 0.1 m/s: within what the real arm's joints reached, so nearly as far as +x; and
    on its line through the 0.25 s after the last command, near the wrist's singular pose."""
    travels = {}
    for sign in (1.0, -1.0):
        sim = make(client)
        start = sim.state.tool_position.copy()
        drive(sim, (sign * 0.1, 0.0, 0.0), 1.0)
        travels[sign] = sign * (sim.state.tool_position - start)[0]
        at_last_command = sim.state.tool_position.copy()
        sim.run(0.3)  # near the wrist's singular pose: damped, and still on the line
        assert np.linalg.norm((sim.state.tool_position - at_last_command)[1:]) < 0.001
    assert travels[1.0] > 0.09
    assert travels[-1.0] > 0.07, travels
