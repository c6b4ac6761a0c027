"""The simulated hand's grasp: engaged only while both fingers squeeze, released when either lets go."""
import os

import numpy as np
import pytest

from lfd_actions import rotations
from lfd_actions.arm.scene import Scene, connect, disconnect
from lfd_actions.arm.simulation import MicoSimulation
from lfd_actions.study.grasp_trials import CLOSED, OPEN
from lfd_actions.study.motion import GRASP_HEIGHT, down_orientation, reached, twist_towards

URDF = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'urdf', 'mico.urdf')
BLOCK = (0.40, -0.10)


@pytest.fixture(scope='module')
def simulation():
    client = connect()
    yield MicoSimulation(client, URDF, scene=Scene(blocks=(BLOCK,), bowl=()), initial_fingers=OPEN)
    disconnect(client)


@pytest.fixture
def sim(simulation):
    """The open hand around a 5 cm block on the table, ready to close."""
    simulation.grasp.enabled = True
    simulation.command_fingers([OPEN, OPEN])
    simulation.run(1.5)
    simulation.place_object('block_1', (BLOCK[0], BLOCK[1], 0.025))
    target, down = np.array([BLOCK[0], BLOCK[1], GRASP_HEIGHT]), down_orientation(0.0)
    for waypoint in (target + [0.0, 0.0, 0.1], target):
        while not reached(simulation.state.tool_position, _rotation(simulation), waypoint, down):
            simulation.command_twist(*twist_towards(simulation.state.tool_position, _rotation(simulation),
                                                    waypoint, down, min_linear=0.01))
            simulation.step(5)
    simulation.stop()
    simulation.run(0.3)
    simulation.take_events()
    return simulation


def _rotation(sim):
    return rotations.quaternion_to_matrix(sim.state.tool_orientation)


def lift(sim, seconds=1.0):
    for _ in range(int(seconds / 0.025)):
        sim.command_twist((0.0, 0.0, 0.1), (0.0, 0.0, 0.0))
        sim.step(5)


def test_both_fingers_squeezing_grasp_and_lift_the_block(sim):
    sim.command_fingers([CLOSED, CLOSED])
    sim.run(1.5)
    assert sim.held_object == 'block_1'
    assert [event.split(': ')[1] for event in sim.take_events()] == ['grasped block_1']
    lift(sim)
    assert sim.object_states()['block_1'].position[2] > 0.1
    assert sim.object_states()['block_1'].held


def test_one_finger_alone_grasps_nothing(sim):
    sim.command_fingers([CLOSED, OPEN])
    sim.run(1.5)
    assert sim.held_object is None
    lift(sim)
    assert sim.object_states()['block_1'].position[2] < 0.03


@pytest.mark.parametrize('opening', [[CLOSED, OPEN], [OPEN, CLOSED], [OPEN, OPEN]])
def test_either_finger_opening_lets_go(sim, opening):
    sim.command_fingers([CLOSED, CLOSED])
    sim.run(1.5)
    lift(sim, 0.5)
    assert sim.held_object == 'block_1'
    sim.command_fingers(opening)
    sim.step()
    assert sim.held_object is None
    sim.run(1.0)
    block = sim.object_states()['block_1']
    assert block.position[2] < 0.03 and not block.held  # fell back onto the table


def test_without_the_constraint_the_fingers_only_touch(sim):
    sim.grasp.enabled = False
    sim.command_fingers([CLOSED, CLOSED])
    sim.run(1.5)
    assert sim.held_object is None
    assert np.all(sim.state.finger_angles < CLOSED - 0.1)  # stopped by the block
