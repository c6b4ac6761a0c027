"""The drivers' facts: one table, read by every layer; finger units converted both ways."""
import math
import os
import re

import numpy as np
import pytest

from lfd_actions import drivers
from lfd_actions.arm import driver_profiles, urdf_model
from lfd_actions.dataset import JOINT_NAMES
from lfd_actions.teleop.config import TeleopSettings


def test_each_generation_is_named_once():
    assert drivers.GENERATIONS == tuple(drivers.DRIVERS) == ('jaco', 'kinova')
    for generation, facts in drivers.DRIVERS.items():
        assert facts.generation == generation
        assert drivers.driver_facts(generation) is facts
    with pytest.raises(ValueError, match='convention must be one of jaco, kinova'):
        drivers.driver_facts('gen3', 'convention')


def test_names_follow_the_prefix():
    assert tuple(drivers.JACO.joint_names) == JOINT_NAMES
    assert drivers.KINOVA.joint_names[-2:] == ['m1n6s200_joint_finger_tip_1', 'm1n6s200_joint_finger_tip_2']
    assert drivers.KINOVA.base_frame == 'm1n6s200_link_base'
    assert urdf_model.URDF_FILES == {'jaco': 'mico.urdf', 'kinova': 'm1n6s200.urdf'}


def test_the_layers_read_the_same_facts():
    """The simulator's profiles and the teleop's defaults are the table's, not copies of it."""
    for generation, facts in drivers.DRIVERS.items():
        profile = driver_profiles.profile(generation)
        assert isinstance(profile, drivers.DriverFacts) and profile == driver_profiles.DriverProfile.of(facts)
        assert (profile.node_name, profile.command_rate, profile.finger_closed) == \
            (facts.node_name, facts.command_rate, facts.finger_closed)
    settings = TeleopSettings()
    assert (settings.rate, settings.finger_open, settings.finger_closed) == (40.0, 100.0, 7200.0)


def test_finger_angles_convert_to_the_2016_unit_closed_for_closed():
    assert drivers.JACO.closed_angle == pytest.approx(1.008)
    assert drivers.KINOVA.closed_angle == pytest.approx(math.radians(80.0))
    np.testing.assert_array_equal(drivers.JACO.fingers_to_2016([0.3, 1.0]), [0.3, 1.0])
    assert drivers.KINOVA.fingers_to_2016(drivers.KINOVA.closed_angle) == pytest.approx(drivers.JACO.closed_angle)


@pytest.mark.parametrize('facts', [drivers.JACO, drivers.KINOVA])
def test_finger_goals_in_the_2016_unit_become_each_drivers_counts(facts):
    jaco = drivers.JACO
    counts = facts.counts_from_2016([jaco.open_angle, jaco.closed_angle])
    np.testing.assert_allclose(counts, [facts.finger_open, facts.finger_closed])
    halfway = facts.counts_from_2016([(jaco.open_angle + jaco.closed_angle) / 2])
    np.testing.assert_allclose(halfway, [(facts.finger_open + facts.finger_closed) / 2])
    np.testing.assert_allclose(facts.counts_from_2016([-1.0, 5.0]), [facts.finger_open, facts.finger_closed])
    np.testing.assert_allclose(facts.angle_to_counts(facts.counts_to_angle([1234.0])), [1234.0])


def test_no_module_tells_the_drivers_apart_by_name():
    """A branch on the driver is a fact of the table (raw_arm_angles, velocity_message, ...), never its name."""
    package = os.path.dirname(drivers.__file__)
    by_name = re.compile(r'''[=!]=\s*['"](jaco|kinova)['"]|['"](jaco|kinova)['"]\s*[=!]=''')
    found = []
    for folder, _, files in os.walk(package):
        for name in files:
            if name.endswith('.py'):
                path = os.path.join(folder, name)
                with open(path, encoding='utf-8') as source:
                    found += [f'{os.path.relpath(path, package)}:{number}' for number, line in enumerate(source, 1)
                              if by_name.search(line)]
    assert not found, f'the driver told apart by its name at {", ".join(found)}'
