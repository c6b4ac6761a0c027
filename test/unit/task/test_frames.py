"""Poses in an object's frame and back: the frame stands on the object, turned by its heading up to its symmetry."""
import math

import numpy as np
import pytest

from lfd_actions.rotations import matrix_to_quaternion
from lfd_actions.task.frames import BASE_FRAME, frame_yaw, object_frame, symmetry, turn_between

DOWN = matrix_to_quaternion(np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]]))  # the hand pointing down


def about_z(angle):
    return np.array([0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2)])


def test_a_pose_goes_into_a_frame_and_back_unchanged():
    rng = np.random.default_rng(1)
    for _ in range(20):
        frame = object_frame('thing', rng.uniform(-0.5, 0.5, 3), about_z(rng.uniform(-3, 3)))
        position, quaternion = rng.uniform(-0.5, 0.5, 3), rng.normal(size=4)
        quaternion /= np.linalg.norm(quaternion)
        local = frame.to_local(position, quaternion)
        back = frame.to_base(*local)
        np.testing.assert_allclose(back[0], position, atol=1e-12)
        assert turn_between(back[1], quaternion) < 1e-6


def test_a_grasp_over_a_block_follows_the_block_and_turns_the_least_with_it():
    grasp = (np.array([0.40, -0.10, 0.05]), DOWN)
    local = object_frame('block_1', (0.40, -0.10, 0.025), about_z(0.1)).to_local(*grasp)
    # the same block 6 cm further and turned a quarter turn and 0.2 rad more: the same faces
    moved = object_frame('block_1', (0.43, -0.05, 0.025), about_z(0.3 + math.pi / 2))
    position, quaternion = moved.to_base(*local)
    np.testing.assert_allclose(position, (0.43, -0.05, 0.05), atol=1e-12)
    assert turn_between(quaternion, DOWN) == pytest.approx(0.2, abs=1e-6)


@pytest.mark.parametrize('name, folds', [('block_1', 4), ('bowl', 0), ('cup', 0), ('sphere_3', 0), ('box', 1)])
def test_symmetry(name, folds):
    assert symmetry(name) == folds


def test_a_frames_heading_is_reduced_by_the_objects_symmetry():
    assert frame_yaw('block_2', about_z(math.pi / 2 + 0.1)) == pytest.approx(0.1)
    assert frame_yaw('block_2', about_z(-1.0)) == pytest.approx(-1.0 + math.pi / 2)
    assert frame_yaw('block_2', about_z(-0.7)) == pytest.approx(-0.7)
    assert frame_yaw('bowl', about_z(1.0)) == 0.0
    assert frame_yaw('box', about_z(2.5)) == pytest.approx(2.5)
    assert np.all(BASE_FRAME.origin == 0) and BASE_FRAME.yaw == 0.0
