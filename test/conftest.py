"""Shared test fixtures: where the project and the real demonstrations are."""
import os

import pytest

PROJECT_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
REAL_DATA = os.environ.get('LFD_REAL_DATA',
                           os.path.join(PROJECT_ROOT, '..', 'shared', 'data', 'real'))
DEFAULT_DATASET = os.path.join(PROJECT_ROOT, 'data', 'default_demonstrations.csv')


@pytest.fixture(scope='session')
def real_data():
    """Directory of the real MICO demonstrations; skips the test when absent."""
    if not os.path.isfile(os.path.join(REAL_DATA, 'test_set_3.csv')):
        pytest.skip(f'the real demonstrations are not here ({REAL_DATA}); they live beside '
                    'the project in ../shared/data/real or where LFD_REAL_DATA points')
    return REAL_DATA


def _rpy_matrix(roll, pitch, yaw):
    import numpy as np
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _axis_angle_matrix(axis, angle):
    import numpy as np
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * skew @ skew


@pytest.fixture(scope='session')
def urdf_forward_kinematics():
    """``fk(path, {joint: angle}, tip) -> 4x4``: a URDF chain composed from urdf_parser_py's parse.

    Written here from the URDF spec (origin = translation then fixed-axis
    roll-pitch-yaw, then the joint's rotation about its axis), independent of
    lfd_actions' own kinematics, which is what it checks.
    """
    import numpy as np
    from urdf_parser_py.urdf import URDF
    robots = {}

    def forward(path, positions, tip):
        if path not in robots:
            with open(path, encoding='utf-8') as handle:
                robots[path] = URDF.from_xml_string(handle.read())
        robot = robots[path]
        transform = np.eye(4)
        for name in robot.get_chain(robot.get_root(), tip, links=False):
            joint = robot.joint_map[name]
            origin = np.eye(4)
            origin[:3, :3] = _rpy_matrix(*joint.origin.rpy)
            origin[:3, 3] = joint.origin.xyz
            transform = transform @ origin
            if joint.type in ('revolute', 'continuous'):
                turn = np.eye(4)
                turn[:3, :3] = _axis_angle_matrix(joint.axis, positions.get(name, 0.0))
                transform = transform @ turn
        return transform
    return forward
