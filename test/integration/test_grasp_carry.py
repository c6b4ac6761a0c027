"""Pick, lift, carry at full speed and place: a few of the benchmark's twenty seeded trials."""
import math
import os

import numpy as np
import pytest

from lfd_actions.arm.scene import connect, disconnect
from lfd_actions.arm.simulation import MicoSimulation
from lfd_actions.study.grasp_trials import CLOSED, OPEN, _Hand, draw_trial, grasp_scene, run_grasp_trial
from lfd_actions.study.motion import GRASP_HEIGHT, SAFE_HEIGHT, down_orientation, grasp_yaw, heading

URDF = os.path.join(os.path.dirname(__file__), '..', '..', 'urdf', 'mico.urdf')


def test_trials_are_drawn_from_the_seed_within_reach():
    assert draw_trial(4) == draw_trial(4)
    trials = [draw_trial(seed) for seed in range(20)]
    assert min(t.size for t in trials) >= 0.04 and max(t.size for t in trials) <= 0.06
    for trial in trials:
        assert 0.32 <= math.hypot(*trial.start) <= 0.45
        assert math.dist(trial.start, trial.place) >= 0.15


# The smallest and the largest block of the twenty, and one in between.
@pytest.mark.parametrize('seed', [3, 4, 6])
def test_the_hand_holds_carries_and_places_the_block(seed):
    trial = draw_trial(seed)
    client = connect()
    try:
        sim = MicoSimulation(client, URDF, scene=grasp_scene(trial), seed=seed)
        outcome = run_grasp_trial(sim, trial)
    finally:
        disconnect(client)
    assert outcome.success, outcome.notes
    assert outcome.slip < 0.01 and outcome.miss < 0.02


def test_fingers_stopped_on_the_block_keep_holding_it_and_opening_lets_go():
    """The driver's action stops the fingers where they are when a goal is cancelled or
    replaced; a hand stopped on a block holds it (while lifting too) until a goal opens."""
    trial = draw_trial(4)
    client = connect()
    try:
        sim = MicoSimulation(client, URDF, scene=grasp_scene(trial), seed=4)
        hand = _Hand(sim)
        sim.place_object('block_1', (*trial.start, sim.scene.table_height + trial.size / 2))
        sim.run(0.2)
        block = sim.object_states()['block_1']
        down = down_orientation(grasp_yaw(hand.pose()[1], heading(block.orientation)))
        assert hand.go(np.array([*block.position[:2], SAFE_HEIGHT]), down, timeout=30.0)
        assert hand.fingers(OPEN, lambda: abs(sim.state.finger_angles - OPEN).max() < 0.01)
        assert hand.go(np.array([*block.position[:2], sim.scene.table_height + GRASP_HEIGHT]), down)
        assert hand.fingers(CLOSED, lambda: sim.held_object == 'block_1')
        for _ in range(5):  # stopped, then squeezing again, as goal after goal replaces the last
            sim.command_fingers(sim.state.finger_angles)
            sim.run(0.1)
            assert sim.held_object == 'block_1'
            sim.command_fingers([CLOSED, CLOSED])
            sim.run(0.1)
        sim.command_fingers(sim.state.finger_angles)
        lifted = hand.pose()[0] + np.array([0.0, 0.0, 0.1])
        assert hand.go(lifted, down)
        assert sim.held_object == 'block_1' and sim.grasp.grasps == 1
        assert sim.object_pose('block_1')[0][2] > sim.scene.table_height + trial.size / 2 + 0.08
        sim.command_fingers(sim.state.finger_angles - 0.05)  # a little open: let go
        sim.run(0.05)
        assert sim.held_object is None
    finally:
        disconnect(client)
