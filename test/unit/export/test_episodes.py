"""lfd_actions.export.episodes: frames by sample and hold, the state, both action sources, subtasks."""
import numpy as np
import pytest

from export_reference import command_action, expected_episode
from lfd_actions.classify.synthetic import make_demonstration
from lfd_actions.dataset import Demonstration
from lfd_actions.export.episodes import (NO_SUBTASK, Commands, ImageStream, Recording, build_episode,
                                         subtask_labels)


def demo(seed=0, label='lift', stale=False, jitter=0.0):
    d = make_demonstration(label, np.random.default_rng(seed))
    samples = d.samples.copy()
    if jitter:
        samples[1:, 0] += np.random.default_rng(seed).uniform(0, jitter, len(samples) - 1)
        samples[:, 0] = np.maximum.accumulate(samples[:, 0] + np.arange(len(samples)) * 1e-7)
    if stale:
        samples[0, 0] -= 12.0
        samples[0, 25] += 0.3
    return Demonstration(samples, label, 'test:1')


@pytest.mark.parametrize('fps', [10, 40, 97])
def test_each_frame_holds_the_newest_sample_and_its_values(fps):
    d = demo(jitter=0.02)
    episode = build_episode(Recording(d), fps, 'state', 'lift')
    held, state, action = expected_episode(d.samples, fps)
    assert episode.sample_index.tolist() == held.tolist()
    assert np.array_equal(episode.state, state)  # copies of the sample's values, not interpolations
    np.testing.assert_allclose(episode.action, action, rtol=1e-7, atol=1e-9)
    assert np.allclose(episode.timestamps, np.arange(len(held)) / fps)
    assert episode.task == 'lift' and episode.source == 'test:1'


def test_a_stale_first_sample_starts_no_episode():
    d = demo(stale=True)
    episode = build_episode(Recording(d), 40, 'state', 'lift')
    assert episode.sample_index[0] == 1
    held, _, _ = expected_episode(d.samples, 40)
    assert episode.sample_index.tolist() == held.tolist()


def test_state_differences_are_the_tool_velocity_and_the_next_fingers():
    """A tool moving at 0.1 m/s along x and turning at 0.5 rad/s about z: the action says so."""
    n, dt = 50, 0.025
    t = np.arange(n) * dt
    samples = np.zeros((n, 32))
    samples[:, 0] = 1000 + t
    samples[:, 25] = 0.3 + 0.1 * t
    samples[:, 28:32] = np.stack([np.zeros(n), np.zeros(n), np.sin(0.25 * t), np.cos(0.25 * t)], axis=1)
    samples[:, 19] = np.linspace(0.0, 1.0, n)  # finger 1 closing
    episode = build_episode(Recording(Demonstration(samples, 'push')), 40, 'state', 'push')
    np.testing.assert_allclose(episode.action[:-1, 0], 0.1, rtol=1e-9)
    np.testing.assert_allclose(episode.action[:-1, 5], 0.5, rtol=1e-6)
    np.testing.assert_allclose(episode.action[:-1, 6], samples[episode.sample_index[:-1] + 1, 19])
    assert np.all(episode.action[-1, :6] == 0) and episode.action[-1, 6] == samples[-1, 19]


def test_commands_hold_for_the_drivers_timeout_and_finger_goals_until_the_next():
    d = demo()
    t0 = d.times[0]
    twist_times = t0 + np.array([0.1, 0.2, 1.0])
    twists = np.array([[0.1, 0, 0, 0, 0, 0], [0, 0.2, 0, 0, 0, 0.3], [0, 0, -0.1, 0, 0, 0]])
    finger_times, goals = t0 + np.array([0.5]), np.array([[1.0, 1.1]])
    commands = Commands(twist_times, twists, finger_times, goals, hold=0.25)
    episode = build_episode(Recording(d, commands), 40, 'commands', 'lift')
    at = t0 + np.arange(len(episode)) / 40
    for k, t in enumerate(at):
        expected = command_action(t, episode.state[k, 6:8], twist_times, twists, 0.25, finger_times, goals)
        assert np.array_equal(episode.action[k], expected), k
    assert np.all(episode.action[at > t0 + 1.26, :6] == 0)  # the driver stopped 0.25 s after the last
    assert np.all(episode.action[(at > t0 + 0.2) & (at < t0 + 0.45), 1] == 0.2)
    assert np.all(episode.action[at < t0 + 0.5, 6:] == episode.state[at < t0 + 0.5, 6:8])


def test_with_cameras_the_episode_starts_at_the_first_image():
    d = demo()
    times = d.times[0] + 0.3 + np.arange(30) / 15.0
    stream = ImageStream(times, (4, 6, 3), lambda: iter([]))
    episode = build_episode(Recording(d, images={'cam': stream}), 40, 'state', 'lift')
    assert episode.image_index['cam'][0] == 0
    held = d.times[episode.sample_index]
    assert held[0] <= times[0] < d.times[episode.sample_index[0] + 1]
    shown = times[episode.image_index['cam']]
    frame_times = times[0] + np.arange(len(episode)) / 40
    assert np.all(shown <= frame_times + 1e-9)
    later = np.minimum(episode.image_index['cam'] + 1, len(times) - 1)
    assert np.all((times[later] > frame_times) | (episode.image_index['cam'] == len(times) - 1))


def test_subtasks_name_the_part_each_frame_lies_in():
    labels = subtask_labels([(2, 5, 'grasp'), (7, 9, 'lift')], np.arange(11))
    assert labels == [NO_SUBTASK] * 2 + ['grasp'] * 3 + [NO_SUBTASK] * 2 + ['lift'] * 2 + [NO_SUBTASK] * 2
    episode = build_episode(Recording(demo()), 40, 'state', 'lift', [(0, 30, 'grasp'), (30, 10 ** 6, 'lift')])
    assert set(episode.subtasks) == {'grasp', 'lift'}
    assert [s == 'grasp' for s in episode.subtasks] == list(episode.sample_index < 30)


@pytest.mark.parametrize('change, message', [
    (lambda s: s[:1], 'an episode needs 2 or more'),
    (lambda s: np.concatenate([s[:5], s[3:4], s[5:]]), 'do not increase at sample 5'),
    (lambda s: np.stack([s[0], s[0] + 0.001 * np.eye(32)[0]]), 'make 1 frame'),
])
def test_what_cannot_be_an_episode_is_refused_with_the_source(change, message):
    d = demo()
    bad = Demonstration(change(d.samples), 'lift', 'file.csv:7')
    with pytest.raises(ValueError, match=message) as raised:
        build_episode(Recording(bad), 40, 'state', 'lift')
    assert 'file.csv:7' in str(raised.value)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match='fps'):
        build_episode(Recording(demo()), 0, 'state', 'lift')
    with pytest.raises(ValueError, match='action source'):
        build_episode(Recording(demo()), 40, 'guess', 'lift')
    with pytest.raises(ValueError, match='no driver commands'):
        build_episode(Recording(demo()), 40, 'commands', 'lift')
    with pytest.raises(ValueError, match='time order'):
        Commands([2.0, 1.0], np.zeros((2, 6)), [], np.zeros((0, 2)), 0.25)
