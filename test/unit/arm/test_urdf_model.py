"""The committed URDFs are the generator's, and their chain is the DH chain."""
import os

import numpy as np
import pytest

from lfd_actions.arm import kinematics as kin
from lfd_actions.arm import urdf_model
from lfd_actions.drivers import GENERATIONS

URDF_DIR = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'urdf')


@pytest.mark.parametrize('generation', GENERATIONS)
def test_committed_urdf_is_generated(generation):
    with open(os.path.join(URDF_DIR, urdf_model.URDF_FILES[generation]), encoding='utf-8') as handle:
        committed = handle.read()
    assert committed == urdf_model.generate_urdf(generation), \
        'regenerate with: python -m lfd_actions.arm.urdf_model --output-dir urdf'


def test_jaco_urdf_chain_is_the_dh_chain(urdf_forward_kinematics):
    path = os.path.join(URDF_DIR, 'mico.urdf')
    rng = np.random.default_rng(7)
    for _ in range(10):
        joints = rng.uniform(-3.0, 3.0, 6)
        positions = {f'mico_joint_{i + 1}': joints[i] for i in range(6)}
        transform = urdf_forward_kinematics(path, positions, 'mico_end_effector')
        np.testing.assert_allclose(transform, kin.tool_transform(joints), atol=1e-7)


def test_kinova_urdf_takes_raw_angles(urdf_forward_kinematics):
    path = os.path.join(URDF_DIR, 'm1n6s200.urdf')
    rng = np.random.default_rng(8)
    for _ in range(10):
        raw = rng.uniform(0.5, 5.5, 6)
        positions = {f'm1n6s200_joint_{i + 1}': raw[i] for i in range(6)}
        transform = urdf_forward_kinematics(path, positions, 'm1n6s200_end_effector')
        np.testing.assert_allclose(transform, kin.raw_frames(raw)[-1], atol=1e-7)


@pytest.mark.parametrize('generation', GENERATIONS)
def test_names_limits_and_inertias(generation):
    from urdf_parser_py.urdf import URDF
    robot = URDF.from_xml_string(urdf_model.generate_urdf(generation))
    prefix = 'mico_' if generation == 'jaco' else 'm1n6s200_'
    assert robot.get_root() == prefix + 'link_base'
    joints = robot.joint_map
    for i in range(1, 7):
        joint = joints[f'{prefix}joint_{i}']
        assert joint.limit.velocity == pytest.approx(kin.MAX_JOINT_SPEED[i - 1], rel=1e-6)
        assert joint.limit.effort == pytest.approx(kin.MAX_JOINT_TORQUE[i - 1])
        assert joint.type == ('revolute' if i in (2, 3) else 'continuous')
    for i in (1, 2):
        finger = joints[f'{prefix}joint_finger_{i}']
        assert (finger.limit.lower, finger.limit.upper) == (kin.FINGER_LOWER, kin.FINGER_UPPER)
    if generation == 'jaco':
        assert (joints['mico_joint_2'].limit.lower, joints['mico_joint_2'].limit.upper) == pytest.approx(
            (np.radians(-220), np.radians(40)), abs=1e-6)
    for link in robot.links:
        inertia = link.inertial.inertia
        tensor = np.array([[inertia.ixx, inertia.ixy, inertia.ixz], [inertia.ixy, inertia.iyy, inertia.iyz],
                           [inertia.ixz, inertia.iyz, inertia.izz]])
        moments = np.linalg.eigvalsh(tensor)
        assert np.all(moments > 0), link.name
        # principal moments of a real body obey the triangle inequality
        assert moments[2] <= moments[0] + moments[1] + 1e-12, link.name
    total = sum(link.inertial.mass for link in robot.links)
    assert 4.0 < total < 5.0  # the MICO weighs 4.6 kg


def test_unknown_generation_is_refused():
    with pytest.raises(ValueError, match='jaco, kinova'):
        urdf_model.generate_urdf('gen3')
