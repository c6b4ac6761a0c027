"""bench_perform.py's grasps: a block at the hand, then ``grasp`` and ``lift`` in one goal (no ROS here)."""
from __future__ import annotations

import os

import numpy as np


def grasps(count: int, first_seed: int, root: str) -> dict:
    """A block at the hand (pointing down, open, over it as the grasp trials put it), then ``grasp``
    and ``lift`` in one goal: held when the block is in the hand at the end, risen with it."""
    from lfd_actions.arm.scene import connect, disconnect
    from lfd_actions.arm.simulation import MicoSimulation
    from lfd_actions.dataset import read_dataset
    from lfd_actions.perform.library import Library
    from lfd_actions.perform.performer import Performer, Request
    from lfd_actions.perform.simulated import SimulatedArm
    from lfd_actions.study import grasp_trials as trials
    from lfd_actions.study.motion import GRASP_HEIGHT, SAFE_HEIGHT, down_orientation, grasp_yaw, heading
    source = os.path.join(root, 'data', 'default_demonstrations.csv')
    performer = Performer(Library(read_dataset(source).demonstrations, source))
    rows, sim_seconds = [], 0.0
    for seed in range(first_seed, first_seed + count):
        trial = trials.draw_trial(seed)
        client = connect()
        try:
            sim = MicoSimulation(client, os.path.join(root, 'urdf', 'mico.urdf'), scene=trials.grasp_scene(trial),
                                 seed=seed)
            hand = trials._Hand(sim)
            sim.place_object('block_1', (trial.start[0], trial.start[1], sim.scene.table_height + trial.size / 2),
                             (0.0, 0.0, np.sin(trial.turn / 2), np.cos(trial.turn / 2)))
            sim.run(0.2)
            block = sim.object_states()['block_1']
            down = down_orientation(grasp_yaw(hand.pose()[1], heading(block.orientation)))
            over = np.array([block.position[0], block.position[1], SAFE_HEIGHT])
            hand.go(over, down, timeout=30.0)
            hand.fingers(trials.OPEN, lambda: abs(sim.state.finger_angles - trials.OPEN).max() < 0.01)
            hand.go(over - np.array([0.0, 0.0, SAFE_HEIGHT - sim.scene.table_height - GRASP_HEIGHT]), down)
            arm = SimulatedArm(sim)
            start_z, tool_z = sim.object_pose('block_1')[0][2], hand.pose()[0][2]
            outcomes = performer.perform(arm, [Request('grasp'), Request('lift')])
            position = hand.pose()[0]
            rose = float(sim.object_pose('block_1')[0][2] - start_z)
            rows.append({'seed': seed, 'performed': [o.success for o in outcomes],
                         'messages': [o.message for o in outcomes], 'held': sim.held_object == 'block_1',
                         'block_rose_m': rose, 'tool_rose_m': float(position[2] - tool_z)})
            sim_seconds += sim.time
        finally:
            disconnect(client)
    return {'rows': rows, 'sim_seconds_own': sim_seconds}
