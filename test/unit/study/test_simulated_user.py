"""The simulated user: an unpractised person at the pad, its profile drawn from its seed."""
import dataclasses

import numpy as np
import pytest

from lfd_actions.arm.scene import ObjectState
from lfd_actions.study.motion import down_orientation
from lfd_actions.study.operator import Observation
from lfd_actions.study.simulated_user import POSITION_UNIT, SimulatedUser, draw_profile
from lfd_actions.study.tasks import task
from lfd_actions.teleop.joy_layout import load_layout
from pads import WIRED

UPRIGHT = np.array([0.0, 0.0, 0.0, 1.0])


def still(x, y, z):
    return ObjectState(np.array([x, y, z]), UPRIGHT, np.zeros(3), np.zeros(3))


SCENE = {'block_1': still(0.4, -0.15, 0.025), 'bowl': still(0.4, 0.16, 0.0)}


def seen(t, position, rotation=None, objects=SCENE):
    rotation = down_orientation(0.0) if rotation is None else rotation
    return Observation(t, np.asarray(position, float), rotation, 100.0, objects)


def user(number=3, **kwargs):
    return SimulatedUser(task('place_in_bowl'), load_layout(WIRED), number, **kwargs)


def test_each_user_is_drawn_from_its_seed_within_the_documented_ranges():
    assert draw_profile(7) == draw_profile(7) != draw_profile(8)
    ranges = {'reaction': (0.25, 0.45), 'decide_every': (0.1, 0.2), 'aim_noise': (0.15, 0.35),
              'perception': (0.001, 0.003), 'axes': (1, 2), 'speed': (0.06, 0.12), 'turn_speed': (0.3, 0.5),
              'fine_radius': (0.03, 0.05), 'fine_speed': (0.01, 0.025), 'fine_turn': (0.1, 0.2),
              'pause': (0.3, 0.6), 'tolerance': (0.004, 0.007), 'turn_tolerance': (0.04, 0.08),
              'change_of_mind': (0.1, 0.3)}
    assert set(ranges) == {f.name for f in dataclasses.fields(draw_profile(0))}
    profiles = [draw_profile(n) for n in range(60)]
    for name, (low, high) in ranges.items():
        values = [getattr(p, name) for p in profiles]
        assert low <= min(values) and max(values) <= high, name
        assert len(set(values)) > 1, name
    assert {p.axes for p in profiles} == {1, 2}
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match='user'):
            draw_profile(bad)


def test_it_acts_a_reaction_time_late():
    player = user()
    player.state.phase = 'approach'
    rest = player.player.rest()
    far = [0.2, -0.15, 0.3]
    moved_at = None
    for tick in range(40):
        if player.observe(seen(tick * 0.05, far)) != rest:
            moved_at = tick * 0.05
            break
    assert moved_at is not None and player.profile.reaction <= moved_at < player.profile.reaction + 0.06


def test_the_same_user_seeing_the_same_plays_the_same():
    # The model sees the hand and the objects, nothing else: whatever the arm does with its
    # commands (assistance or not) reaches it only through what it sees.
    track = [seen(t * 0.05, [0.2 + 0.002 * t, -0.15, 0.3 - 0.001 * t]) for t in range(200)]
    first, second = user(5), user(5)
    assert [first.observe(s) for s in track] == [second.observe(s) for s in track]
    other, again = user(6), user(5)
    assert [other.observe(s) for s in track] != [again.observe(s) for s in track]


def test_one_or_two_axes_at_a_time():
    for number in range(12):
        player = user(number)
        player._now = 0.0
        errors = np.array([0.12, -0.08, 0.05, 0.3, -0.2, 0.1])
        chosen = player._chosen(errors, player.profile.axes)
        assert np.count_nonzero(chosen) == player.profile.axes
        weighed = np.abs(errors) / np.array([POSITION_UNIT] * 3 + [0.3] * 3)
        assert set(np.flatnonzero(chosen)) == set(np.argsort(-weighed)[:player.profile.axes])


def test_near_a_target_it_moves_in_strokes_and_looks_between_them():
    player = user(4)
    player.state.phase, player.state.yaw = 'approach', 0.0
    target_height = player._carry_height(SCENE)
    near = [0.4 - 0.02, -0.15, target_height]
    readings = [player.observe(seen(t * 0.05, near)) for t in range(120)]
    rest = player.player.rest()
    moving = [r != rest for r in readings[20:]]
    assert any(moving) and not all(moving)
    changes = sum(1 for a, b in zip(moving, moving[1:]) if a != b)
    assert changes >= 4  # stroke, look, stroke, look...


def test_a_forced_change_of_mind_heads_for_the_other_object_first():
    player = user(2, decoy=(0, 'approach', 'bowl'))
    player.state.phase, player.state.yaw = 'approach', 0.0
    hand = np.array([0.3, 0.0, player._carry_height(SCENE)])
    start, fractions = hand.copy(), []
    for tick in range(160):  # the hand goes where the sticks say (0.6 m/s at full deflection)
        observation = seen(tick * 0.05, hand)
        player._now = observation.time
        f = player._drive(observation, np.array([0.4, -0.15, hand[2]]), down_orientation(0.0))
        fractions.append(f)
        hand = hand + 0.05 * 0.6 * np.array([f.get('linear_x', 0.0), f.get('linear_y', 0.0), 0.0])
        if tick * 0.05 < 2.0:
            assert player.turned_at is None

    def heading(f, x, y):  # the stick's push across the table, along the way to (x, y)
        return f.get('linear_x', 0.0) * (x - start[0]) + f.get('linear_y', 0.0) * (y - start[1])

    assert player.turned_at is not None and 2.0 <= player.turned_at <= 3.05
    turned = int(round(player.turned_at / 0.05))
    before = [f for f in fractions[:turned] if 'linear_x' in f or 'linear_y' in f]
    bowl = [heading(f, 0.4, 0.16) > heading(f, 0.4, -0.15) for f in before]
    assert before and sum(bowl) >= 0.8 * len(bowl)  # the bowl (the thumb's aim is noisy)
    assert np.linalg.norm(hand[:2] - [0.4, -0.15]) < 0.05  # and then the block
