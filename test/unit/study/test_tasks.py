"""The tasks' detectors: success when done, never on a near miss (pure states, then the simulator's)."""
import math
import os

import numpy as np
import pytest

from lfd_actions.arm.scene import BOWL_BASE, CUP_HEIGHT, ObjectState, connect, disconnect
from lfd_actions.arm.simulation import MicoSimulation
from lfd_actions.study.tasks import TASK_NAMES, Detector, task

URDF = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'urdf', 'mico.urdf')
UPRIGHT = (0.0, 0.0, 0.0, 1.0)
BOWL = np.array([0.40, 0.16, 0.0])


def still(x, y, z, orientation=UPRIGHT, held=False, speed=0.0):
    return ObjectState(np.array([x, y, z]), np.array(orientation, float), np.array([speed, 0.0, 0.0]),
                       np.zeros(3), held)


def tilted(angle):
    return (math.sin(angle / 2), 0.0, 0.0, math.cos(angle / 2))


def bowl():
    return still(*BOWL)


IN_BOWL_Z = BOWL_BASE + 0.025


def check(name, states):
    chosen = task(name)
    return chosen.check(states, chosen.scene)[0]


def test_unknown_task_names_the_choices():
    with pytest.raises(ValueError, match='unknown task .lift.*choices: place_in_bowl, stack_three, pour'):
        task('lift')
    assert TASK_NAMES == ('place_in_bowl', 'stack_three', 'pour')


@pytest.mark.parametrize('block, expected', [
    (still(0.40, 0.16, IN_BOWL_Z), True),                       # in the middle of the bowl
    (still(0.44, 0.19, IN_BOWL_Z), True),                       # off-centre, still inside
    (still(0.40, 0.06, 0.025), False),                          # beside the bowl, on the table
    (still(0.40, 0.26, 0.025), False),                          # beside it on the other side
    (still(0.475, 0.16, 0.05, tilted(0.6)), False),             # leaning on the rim
    (still(0.40, 0.16, IN_BOWL_Z, tilted(math.pi / 2)), True),  # in the bowl on another face
    (still(0.40, 0.16, IN_BOWL_Z, held=True), False),           # in the bowl but still in the hand
    (still(0.40, 0.16, IN_BOWL_Z, speed=0.1), False),           # dropping in, not at rest
    (still(0.40, 0.16, 0.09), False),                           # above the bowl (held over it)
])
def test_place_in_bowl(block, expected):
    assert check('place_in_bowl', {'block_1': block, 'bowl': bowl()}) is expected


def test_place_in_bowl_needs_the_bowl_upright():
    assert not check('place_in_bowl', {'block_1': still(0.40, 0.16, IN_BOWL_Z),
                                       'bowl': still(*BOWL, orientation=tilted(1.2))})


def tower(*places):
    return {f'block_{i + 1}': still(*place) for i, place in enumerate(places)}


@pytest.mark.parametrize('blocks, expected', [
    (tower((0.4, 0, 0.025), (0.4, 0, 0.075), (0.4, 0, 0.125)), True),
    (tower((0.4, 0, 0.125), (0.4, 0, 0.025), (0.41, 0.01, 0.075)), True),   # any order, a little askew
    (tower((0.4, 0, 0.025), (0.4, 0, 0.075), (0.3, 0.2, 0.025)), False),    # a stack of two
    (tower((0.4, 0, 0.025), (0.45, 0, 0.025), (0.5, 0, 0.025)), False),     # a fallen tower
    (tower((0.4, 0, 0.025), (0.43, 0, 0.075), (0.4, 0, 0.125)), False),     # the middle overhangs
    (tower((0.4, 0, 0.025), (0.4, 0, 0.075), (0.4, 0, 0.16)), False),       # the top one held above
])
def test_stack_three(blocks, expected):
    assert check('stack_three', blocks) is expected


def test_stack_three_needs_all_at_rest_and_let_go():
    blocks = tower((0.4, 0, 0.025), (0.4, 0, 0.075), (0.4, 0, 0.125))
    blocks['block_3'] = still(0.4, 0, 0.125, held=True)
    assert not check('stack_three', blocks)
    blocks['block_3'] = still(0.4, 0, 0.125, orientation=tilted(0.5))
    assert not check('stack_three', blocks)
    blocks['block_3'] = still(0.4, 0, 0.125, orientation=tilted(math.pi / 2))  # on another face
    assert check('stack_three', blocks)


def spheres(in_bowl, on_table, total=30):
    rng = np.random.default_rng(1)
    states = {}
    for i in range(total):
        if i < in_bowl:
            r, a = rng.uniform(0, 0.06), rng.uniform(0, 2 * math.pi)
            states[f'sphere_{i + 1}'] = still(BOWL[0] + r * math.cos(a), BOWL[1] + r * math.sin(a), 0.012)
        elif i < in_bowl + on_table:
            states[f'sphere_{i + 1}'] = still(rng.uniform(0.3, 0.5), rng.uniform(-0.3, 0.0), 0.006)
        else:
            states[f'sphere_{i + 1}'] = still(0.38, -0.15, 0.012)  # still in the cup
    return states


@pytest.mark.parametrize('in_bowl, on_table, expected', [
    (30, 0, True), (15, 15, True), (14, 16, False), (0, 30, False), (10, 0, False)])
def test_pour(in_bowl, on_table, expected):
    states = spheres(in_bowl, on_table)
    states.update(bowl=bowl(), cup=still(0.38, -0.15, 0.0))
    assert check('pour', states) is expected


def test_pour_does_not_count_spheres_still_in_a_cup_put_in_the_bowl():
    states = {f'sphere_{i + 1}': still(0.40, 0.16, 0.02 + 0.012 * (i % 5)) for i in range(30)}
    states.update(bowl=bowl(), cup=still(0.40, 0.16, BOWL_BASE))
    assert not check('pour', states)
    states['cup'] = still(0.30, -0.2, 0.0)  # the same spheres, with the cup elsewhere
    assert check('pour', states)
    assert CUP_HEIGHT > 0.06  # the spheres above were inside its wall


def test_the_detector_waits_for_one_second_without_a_break():
    detector = Detector(task('place_in_bowl'))
    done = {'block_1': still(0.40, 0.16, IN_BOWL_Z), 'bowl': bowl()}
    moving = {'block_1': still(0.40, 0.16, IN_BOWL_Z, speed=0.1), 'bowl': bowl()}
    assert detector.update(10.0, done) is None
    assert detector.update(10.6, moving) is None
    assert detector.update(10.7, done) is None
    assert detector.update(11.5, done) is None
    assert detector.update(11.7, done) == pytest.approx(10.7)


# --- the same rules on the simulator's objects ----------------------------------------------

@pytest.fixture(scope='module')
def scenes():
    made = {}
    clients = []

    def scene(name):
        if name not in made:
            client = connect()
            clients.append(client)
            made[name] = MicoSimulation(client, URDF, scene=task(name).scene, seed=3)
        return made[name]
    yield scene
    for client in clients:
        disconnect(client)


def settle(sim, name, placements):
    for obj, place in placements.items():
        sim.place_object(obj, place)
    sim.run(1.5)
    chosen = task(name)
    return chosen.check(sim.object_states(), chosen.scene)


def test_nothing_is_done_at_the_start(scenes):
    for name in TASK_NAMES:
        sim = scenes(name)
        sim.run(1.5)
        chosen = task(name)
        assert not chosen.check(sim.object_states(), chosen.scene)[0], name


def test_the_simulated_block_in_the_bowl_and_beside_it(scenes):
    sim = scenes('place_in_bowl')
    bowl_at = sim.object_pose('bowl')[0]
    beside = settle(sim, 'place_in_bowl', {'block_1': bowl_at + [0.0, -0.11, 0.03]})
    assert not beside[0], beside
    inside = settle(sim, 'place_in_bowl', {'block_1': bowl_at + [0.01, 0.0, 0.05]})
    assert inside[0], inside


def test_the_simulated_tower(scenes):
    sim = scenes('stack_three')
    base = sim.object_pose('block_1')[0]
    two = settle(sim, 'stack_three', {'block_2': base + [0, 0, 0.052]})
    assert not two[0], two
    three = settle(sim, 'stack_three', {'block_3': base + [0, 0, 0.104]})
    assert three[0], three
    fallen = settle(sim, 'stack_three', {'block_2': base + [0.08, 0.0, 0.0],
                                         'block_3': base + [0.16, 0.0, 0.0]})
    assert not fallen[0], fallen


def test_the_simulated_spheres_spilled_and_poured(scenes):
    sim = scenes('pour')
    bowl_at = sim.object_pose('bowl')[0]
    spilled = {f'sphere_{i + 1}': bowl_at + [0.05 * (i % 6) - 0.12, -0.15 - 0.02 * (i // 6), 0.01]
               for i in range(30)}
    verdict = settle(sim, 'pour', spilled)
    assert not verdict[0], verdict
    poured = {f'sphere_{i + 1}': bowl_at + [0.02 * (i % 5) - 0.04, 0.02 * ((i // 5) % 3) - 0.02,
                                            0.015 + 0.013 * (i // 15)] for i in range(16)}
    verdict = settle(sim, 'pour', poured)
    assert verdict[0], verdict


# --- layouts at a spread -------------------------------------------------------------

from dataclasses import replace as _replace  # noqa: E402

from lfd_actions.arm.scene import Scene  # noqa: E402
from lfd_actions.study.tasks import MIN_APART, REACH_RADII, spread_scene  # noqa: E402


def _places(scene):
    return list(scene.blocks) + [p for p in (scene.bowl, scene.cup) if p]


@pytest.mark.parametrize('name', TASK_NAMES)
def test_a_spread_layout_keeps_each_object_near_its_place_apart_and_within_reach(name):
    chosen = task(name)
    nominal = _places(chosen.scene)
    for seed in range(30):
        scene = spread_scene(chosen, 0.08, seed)
        places = _places(scene)
        assert len(places) == len(nominal) and scene.object_jitter == 0.0
        assert all(math.dist(a, b) <= 0.08 + 1e-12 for a, b in zip(places, nominal))
        assert all(math.dist(a, b) >= MIN_APART for i, a in enumerate(places) for b in places[i + 1:])
        assert all(REACH_RADII[0] <= math.hypot(*p) <= REACH_RADII[1] for p in places)
        assert scene.spheres == chosen.scene.spheres


def test_the_seed_decides_the_layout_and_spread_zero_is_the_tasks_own_scene():
    chosen = task('stack_three')
    assert spread_scene(chosen, 0.06, 4) == spread_scene(chosen, 0.06, 4)
    assert spread_scene(chosen, 0.06, 4).blocks != spread_scene(chosen, 0.06, 5).blocks
    assert spread_scene(chosen, 0.0, 4) is chosen.scene
    # the layouts spread out: over many seeds some object moves most of the way to the spread
    moved = max(math.dist(a, b) for seed in range(40)
                for a, b in zip(spread_scene(chosen, 0.06, seed).blocks, chosen.scene.blocks))
    assert moved > 0.05


@pytest.mark.parametrize('spread', [-0.01, float('nan'), 'far', None])
def test_a_spread_that_is_not_a_distance_is_refused(spread):
    with pytest.raises(ValueError, match='spread must be a distance'):
        spread_scene(task('place_in_bowl'), spread, 0)


def test_a_spread_no_layout_fits_is_refused_with_the_rule():
    crowded = _replace(task('stack_three'), scene=Scene(blocks=((0.35, 0.0), (0.36, 0.0)), bowl=()))
    with pytest.raises(ValueError, match='no layout of stack_three within 0.01 m.*0.12 m apart'):
        spread_scene(crowded, 0.01, 0)
