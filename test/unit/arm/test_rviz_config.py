"""The RViz configurations: one per driver generation, written from one table."""
import os

import pytest

from lfd_actions.arm import driver_profiles
from lfd_actions.drivers import GENERATIONS
from lfd_actions.arm.rviz_config import displayed_topics, main, rviz_config

CONFIG = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'config', 'rviz')


@pytest.mark.parametrize('generation', GENERATIONS)
def test_the_committed_configuration_is_the_generators(generation, tmp_path):
    main(['--output-dir', str(tmp_path)])
    with open(os.path.join(CONFIG, f'{generation}.rviz')) as committed:
        assert committed.read() == (tmp_path / f'{generation}.rviz').read_text() == rviz_config(generation)


@pytest.mark.parametrize('generation', GENERATIONS)
def test_each_configuration_names_its_drivers_frame_and_topics(generation):
    profile = driver_profiles.profile(generation)
    text = rviz_config(generation)
    assert f'Fixed Frame: {profile.base_frame}\n' in text
    topics = dict(displayed_topics(generation)).values()
    assert f'/{profile.node_name}/{profile.tool_pose_topic}' in topics
    assert f'/{profile.node_name}/markers' in topics and '/recognize_live/markers' in topics
    for topic in topics:
        assert f'Topic: {topic}\n' in text
    other = driver_profiles.profile('kinova' if generation == 'jaco' else 'jaco')
    assert other.node_name not in text and other.base_frame not in text
