"""Pick, lift, carry at full speed and place: a few of the benchmark's twenty seeded trials."""
import math
import os

import pytest

from lfd_actions.arm.scene import connect, disconnect
from lfd_actions.arm.simulation import MicoSimulation
from lfd_actions.study.grasp_trials import draw_trial, grasp_scene, run_grasp_trial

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
